// The README's "A diagram in C++" example, compiled and run, so the README stays true to the
// code: the LWR plant under the hands-on controller over a fixed cloud read from a file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/analysis/simulator_config.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/constraints/point_cloud_source.h"
#include "dac/systems/control/hands_on_controller.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/multibody_plant.h"
#include "dac/systems/primitives/constant_vector_source.h"
#include "dac/systems/primitives/zero_order_hold.h"

namespace {

using namespace dac;  // as in the README

TEST(ReadmeExample, HandsOnDiagramBuildsAndSimulates) {
  const std::filesystem::path dir = std::filesystem::path(DAC_BINARY_DIR) / "test_outputs/readme";
  std::filesystem::create_directories(dir);
  const std::string surface_file = (dir / "phantom.xyz").string();
  {
    std::ofstream xyz(surface_file);  // a 10 cm patch, 5 mm spacing, 0.3 m below the start
    for (int i = -10; i <= 10; ++i) {
      for (int j = -10; j <= 10; ++j) xyz << -0.56 + 0.005 * i << " " << 0.005 * j << " 0.15\n";
    }
  }
  const std::string urdf = std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/lwr4plus.urdf";

  // ---- the README's code, from here ----
  auto model = multibody::RobotModel::FromUrdfFile(urdf);
  systems::DiagramBuilder b;
  auto* robot = b.AddNamedSystem<multibody::MultibodyPlant>("robot", model);
  auto* surface = b.AddNamedSystem<constraints::PointCloudSource>("surface", surface_file);
  constraints::ImplicitFieldOptions field_options;  // R = radius, r_min: T = ψ(r_min), eq. (3)
  field_options.radius = 0.02;
  field_options.r_min = 0.01;
  auto* field = b.AddNamedSystem<constraints::MetaballField>("field", field_options);
  auto* controller = b.AddNamedSystem<control::HandsOnController>(
      "controller", 7, control::HandsOnControllerOptions{});
  auto* hold = b.AddNamedSystem<systems::ZeroOrderHold>("torque_hold", 1e-3, 7);  // 1 kHz
  auto* no_hand =
      b.AddNamedSystem<systems::ConstantVectorSource>("no_hand", Eigen::Vector3d::Zero());
  b.Connect(surface->get_cloud_output_port(), field->get_cloud_input_port());
  b.Connect(robot->get_dynamics_output_port(), controller->get_dynamics_input_port());
  b.Connect(robot->get_robot_state_output_port(), controller->get_robot_state_input_port());
  b.Connect(field->get_field_output_port(), controller->get_field_input_port());
  b.Connect(controller->get_torque_output_port(), hold->get_input_port());
  b.Connect(hold->get_output_port(), robot->get_torque_input_port());
  b.Connect(no_hand->get_output_port(), robot->get_tool_force_input_port());
  auto diagram = b.Build("hands_on");  // checks types, sizes, unconnected inputs, algebraic loops

  systems::Simulator simulator(*diagram, nullptr, systems::NonStiffConfig());  // CVODE Adams
  simulator.AdvanceTo(1.0);
  std::ofstream(dir / "hands_on.dot") << diagram->GetGraphvizString();
  // ---- to here ----

  // Free mode far from the patch: gravity compensated and posture damped, the arm stays put.
  const auto& context = robot->GetMyContextFromRoot(simulator.get_context());
  EXPECT_LT(robot->GetVelocities(context).norm(), 1e-3);
  EXPECT_EQ(controller->get_mode_output_port().Eval(
                controller->GetMyContextFromRoot(simulator.get_context()))[0],
            0.0);
  EXPECT_GT(std::filesystem::file_size(dir / "hands_on.dot"), 100u);
}

}  // namespace
