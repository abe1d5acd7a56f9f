// SimulatedRobot, the base of both simulated robots: the same contract for MultibodyPlant and
// (where the build has Simbody) simbody::SimbodyPlant —
//  - the initial state and the damping default come from the options (empty: zero, the model's);
//  - the context helpers round-trip through a root context, and "state", "q", "v", "robot_state"
//    copy x exactly at any state (property);
//  - bad vectors and a model without a movable joint are rejected naming the block and the thing.
#include "dac/systems/multibody/simulated_robot.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/multibody_plant.h"
#include "dac/systems/primitives/constant_vector_source.h"
#if DAC_TEST_WITH_SIMBODY
#include "dac/systems/multibody/simbody/simbody_plant.h"
#endif

namespace dac::multibody {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

const std::string kModels = std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/";

RobotModel Planar3() { return RobotModel::FromUrdfFile(kModels + "planar3.urdf"); }

struct Options {
  Eigen::VectorXd joint_damping, initial_positions, initial_velocities;
};

// One robot of each kind, made from the same options; `name` is what its errors start with.
struct Kind {
  std::string name;
  std::function<std::unique_ptr<SimulatedRobot>(RobotModel, const Options&)> make;
};

std::vector<Kind> Kinds() {
  std::vector<Kind> kinds;
  kinds.push_back({"MultibodyPlant", [](RobotModel m, const Options& o) {
                     MultibodyPlantOptions options;
                     options.joint_damping = o.joint_damping;
                     options.initial_positions = o.initial_positions;
                     options.initial_velocities = o.initial_velocities;
                     return std::make_unique<MultibodyPlant>(std::move(m), options);
                   }});
#if DAC_TEST_WITH_SIMBODY
  kinds.push_back({"SimbodyPlant", [](RobotModel m, const Options& o) {
                     simbody::SimbodyPlantOptions options;
                     options.joint_damping = o.joint_damping;
                     options.initial_positions = o.initial_positions;
                     options.initial_velocities = o.initial_velocities;
                     return std::make_unique<simbody::SimbodyPlant>(std::move(m), options);
                   }});
#endif
  return kinds;
}

TEST(SimulatedRobot, InitialStateAndDampingComeFromTheOptions) {
  for (const Kind& kind : Kinds()) {
    SCOPED_TRACE(kind.name);
    const RobotModel model = Planar3();
    const auto plain = kind.make(model, {});
    const auto context = plain->CreateDefaultContext();
    EXPECT_EQ(plain->GetPositions(*context), Eigen::VectorXd::Zero(3));
    EXPECT_EQ(plain->GetVelocities(*context), Eigen::VectorXd::Zero(3));
    EXPECT_EQ(plain->GetJointDamping(*context), model.joint_damping());

    Options o;
    o.joint_damping = Eigen::Vector3d(0.1, 0.2, 0.3);
    o.initial_positions = Eigen::Vector3d(0.4, -0.5, 0.6);
    o.initial_velocities = Eigen::Vector3d(-1, 2, -3);
    const auto set = kind.make(model, o);
    const auto c2 = set->CreateDefaultContext();
    EXPECT_EQ(set->GetPositions(*c2), o.initial_positions);
    EXPECT_EQ(set->GetVelocities(*c2), o.initial_velocities);
    EXPECT_EQ(set->GetJointDamping(*c2), o.joint_damping);
    EXPECT_EQ(c2->num_numeric_parameters(), 1);
  }
}

// In a diagram, through the root context: what the helpers set is what every state output reads.
RC_GTEST_PROP(SimulatedRobot, HelpersRoundTripAndTheStateOutputsCopyX, ()) {
  const auto kinds = Kinds();
  const Kind& kind = *rc::gen::elementOf(kinds);
  const auto q = *rc::gen::container<std::vector<double>>(3, rc::gen::inRange(-300, 300));
  const auto v = *rc::gen::container<std::vector<double>>(3, rc::gen::inRange(-300, 300));
  Eigen::Vector3d qe, ve;
  for (int k = 0; k < 3; ++k) {
    qe[k] = q[static_cast<std::size_t>(k)] / 100.0;
    ve[k] = v[static_cast<std::size_t>(k)] / 100.0;
  }
  systems::DiagramBuilder builder;
  auto* robot = builder.AddSystem(kind.make(Planar3(), {}));
  auto* torque = builder.AddSystem<systems::ConstantVectorSource>(Eigen::Vector3d::Zero());
  auto* force = builder.AddSystem<systems::ConstantVectorSource>(Eigen::Vector3d::Zero());
  builder.Connect(torque->get_output_port(), robot->get_torque_input_port());
  builder.Connect(force->get_output_port(), robot->get_tool_force_input_port());
  const auto diagram = builder.Build("rig");
  const auto root = diagram->CreateDefaultContext();
  robot->SetPositions(root.get(), qe);
  robot->SetVelocities(root.get(), ve);
  robot->SetJointDamping(root.get(), Eigen::Vector3d(1, 2, 3));
  RC_ASSERT(robot->GetPositions(*root) == Eigen::VectorXd(qe));
  RC_ASSERT(robot->GetVelocities(*root) == Eigen::VectorXd(ve));
  RC_ASSERT(robot->GetJointDamping(*root) == Eigen::VectorXd(Eigen::Vector3d(1, 2, 3)));
  const auto& own = robot->GetMyContextFromRoot(*root);
  Eigen::VectorXd x(6);
  x << qe, ve;
  RC_ASSERT(robot->get_state_output_port().Eval(own) == x);
  RC_ASSERT(robot->get_positions_output_port().Eval(own) == Eigen::VectorXd(qe));
  RC_ASSERT(robot->get_velocities_output_port().Eval(own) == Eigen::VectorXd(ve));
  const RobotState& s = robot->get_robot_state_output_port().Eval(own);
  RC_ASSERT(s.q == Eigen::VectorXd(qe));
  RC_ASSERT(s.v == Eigen::VectorXd(ve));
}

TEST(SimulatedRobot, BadVectorsAndModelsAreRejectedNamingTheBlockAndTheThing) {
  const std::string no_joint = R"(<robot name="rod"><link name="base"/><link name="tip">
      <inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>
      </inertial></link><joint name="weld" type="fixed"><parent link="base"/>
      <child link="tip"/></joint></robot>)";
  for (const Kind& kind : Kinds()) {
    SCOPED_TRACE(kind.name);
    Options o;
    o.joint_damping = Eigen::Vector3d(0.1, -0.2, 0.3);
    EXPECT_THAT(
        [&] { kind.make(Planar3(), o); },
        ThrowsMessage<std::invalid_argument>(HasSubstr(
            kind.name + ": options.joint_damping[1] = -0.200000: must be finite and >= 0")));
    o = {};
    o.initial_velocities = Eigen::Vector2d(0, 0);
    EXPECT_THAT([&] { kind.make(Planar3(), o); },
                ThrowsMessage<std::invalid_argument>(
                    HasSubstr(kind.name + ": options.initial_velocities has size 2, model '")));
    RobotModelOptions tool;
    tool.tool_link = "tip";
    EXPECT_THAT([&] { kind.make(RobotModel::FromUrdfString(no_joint, tool), {}); },
                ThrowsMessage<std::invalid_argument>(
                    HasSubstr(kind.name + ": model 'rod' has no movable joint")));
    const auto robot = kind.make(Planar3(), {});
    const auto context = robot->CreateDefaultContext();
    EXPECT_THAT([&] { robot->SetPositions(context.get(), Eigen::Vector4d::Zero()); },
                ThrowsMessage<std::invalid_argument>(
                    HasSubstr(kind.name + ": SetPositions: q has size 4, model '")));
    EXPECT_THAT([&] { robot->SetVelocities(context.get(), Eigen::Vector3d(0, std::nan(""), 0)); },
                ThrowsMessage<std::invalid_argument>(
                    HasSubstr(kind.name + ": SetVelocities: v[1] = nan: must be finite")));
    EXPECT_THAT(
        [&] { robot->SetJointDamping(context.get(), Eigen::Vector3d(0, 0, -1)); },
        ThrowsMessage<std::invalid_argument>(HasSubstr(
            kind.name + ": SetJointDamping: damping[2] = -1.000000: must be finite and >= 0")));
    EXPECT_EQ(robot->GetPositions(*context), Eigen::VectorXd::Zero(3));  // nothing was set
  }
}

}  // namespace
}  // namespace dac::multibody
