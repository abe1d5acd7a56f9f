#pragma once
// The LWR's 1 kHz hands-on control diagram over a tracked patch (test support, not a mock: every
// block is the library's but the TrackedPatch source), with the tracker's frames fed to the field
// as they come (eq. 17) or through the latency compensation (diagrams/surface_compensation.h).
// Shared by the compensation benchmark and the real-time allocation test.
//
//   state (MovingState: small motions about a nominal q) → robot (RobotDynamicsEvaluator),
//   tracker (TrackedPatch: 1000 points 3 mm under the tool, 1 mm at 0.5 Hz, 40 Hz, 100 ms late)
//     → [predictor → margin →] field → controller (HandsOnController, constrained) → hold

#include <cmath>
#include <memory>
#include <string>

#include "dac/diagrams/surface_compensation.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/control/hands_on_controller.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/robot_dynamics_evaluator.h"
#include "dac/systems/primitives/zero_order_hold.h"
#include "support/moving_lwr_state.h"
#include "support/tracked_patch.h"

namespace dac::test_support {

namespace compensated_control {
namespace sys = dac::systems;
namespace ctl = dac::control;
namespace cst = dac::constraints;
using dac::multibody::RobotDynamics;
using dac::multibody::RobotState;
using lwr_tick::kTick;
using lwr_tick::Lwr;
using lwr_tick::MovingState;
using lwr_tick::NominalQ;

/// 1000 points on a horizontal grid of spacing 2.5 mm, 3 mm under the tool at the nominal q.
inline cst::PointCloud PatchUnderTool() {
  auto ws = Lwr().MakeWorkspace();
  RobotDynamics d(7);
  Lwr().ComputeDynamics(ws, NominalQ(), Eigen::VectorXd::Zero(7), d);
  Eigen::Matrix3Xd p(3, 1000);
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 25; ++j) {
      p.col(25 * i + j) =
          d.tool_position + Eigen::Vector3d((i - 20) * 0.0025, (j - 12) * 0.0025, -0.003);
    }
  }
  return cst::PointCloud(p);
}

inline std::unique_ptr<sys::Diagram> ControlDiagram(bool compensated) {
  ctl::HandsOnControllerOptions o;
  o.disengage_level = 1.0;  // stays constrained (see control_bench.cpp)
  o.use_witnesses = false;  // the executor runs no witnesses: the periodic update switches
  o.implicit_function.use_feed_forward = compensated;
  sys::DiagramBuilder b;
  auto* state = b.AddNamedSystem<MovingState>("state");
  auto* robot = b.AddNamedSystem<dac::multibody::RobotDynamicsEvaluator>("robot", Lwr());
  const cst::PointCloud patch = PatchUnderTool();
  // 1 mm at 0.5 Hz along z, captured at 40 Hz and delivered 100 ms late.
  auto* tracker = b.AddNamedSystem<dac::test_support::TrackedPatch>(
      "tracker", patch, Eigen::Vector3d::UnitZ(), 0.001, 0.5, 40.0, 0.1);
  auto* controller = b.AddNamedSystem<ctl::HandsOnController>("controller", 7, o);
  const cst::ImplicitFieldOptions field_options;
  if (compensated) {
    dac::diagrams::CompensationConfig config;
    config.max_margin = 1e-4;  // this field's zero set is 5 mm deep: T₀ − s₀ M stays > 0
    const auto field = dac::diagrams::AddCompensatedField(
        &b, tracker->get_cloud_output_port(), patch, patch.positions(), field_options, config,
        patch.position(500), Eigen::Vector3d::UnitZ(), 0.0);
    b.Connect(field.field->get_field_output_port(), controller->get_field_input_port());
  } else {
    auto* field = b.AddNamedSystem<cst::MetaballField>("field", field_options);
    b.Connect(tracker->get_cloud_output_port(), field->get_cloud_input_port());
    b.Connect(field->get_field_output_port(), controller->get_field_input_port());
  }
  auto* hold = b.AddNamedSystem<sys::ZeroOrderHold>("hold", kTick, 7);
  b.Connect(state->get_output_port(), robot->get_robot_state_input_port());
  b.Connect(state->get_output_port(), controller->get_robot_state_input_port());
  b.Connect(robot->get_dynamics_output_port(), controller->get_dynamics_input_port());
  b.Connect(controller->get_torque_output_port(), hold->get_input_port());
  return b.Build(compensated ? "compensated" : "as_they_come");
}

}  // namespace compensated_control

using compensated_control::ControlDiagram;

}  // namespace dac::test_support
