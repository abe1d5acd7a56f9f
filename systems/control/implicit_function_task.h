#pragma once
/// ImplicitFunctionTask — the constraint task of §III.B–C as a block: turns the implicit field
/// sampled at the tool point into the 1-DOF TaskSpec of the hierarchy (ImplicitFunctionTaskLaw).
///
///   inputs:  "dynamics"       multibody::RobotDynamics (tool ẋ = J q̇, J, J̇q̇)
///            "field_at_tool"  FieldAtTool (FieldAtToolSampler): f, ∇f, ∇²f and, with point
///                             velocities, ∂f/∂t, ∂∇f/∂t, ∂²f/∂t² at x (eq. 2)
///   outputs: "task"           TaskSpec 1×n {J_IF, J̇_IF q̇, ẍ_ref}; inactive when ‖J_f J‖ ≈ 0
///            "state"          vector[7] (logging): [f, ẋ_IF, ẋ_IF^des, ẍ_IF^des, ẍ_ref, active,
///                             feed_forward] (the last two 0/1)
///   state:   none; every output is direct feedthrough of both inputs.
///
///   J_IF     = J_f J / ‖J_f J‖                                  eq. (9)
///   ẋ_IF     = J_IF q̇,  ẋ_IF^des = −(∂f/∂t)/‖J_f J‖              eq. (10), (11)
///   ẍ_ref    = ẍ_IF^des − Kp f + Kd (ẋ_IF^des − ẋ_IF)            eq. (15) predicted (known) motion
///   ẍ_ref    = −Kp f − Kd ẋ_IF                                  eq. (17) unpredicted motion
///
/// Which law: Parameters::use_feed_forward = true ("--predicted") uses eq. (15) whenever the field
/// carries motion (its cloud has velocities); false ("--unpredicted") always uses eq. (17) and
/// ignores the motion. For a field without motion the two coincide (every time derivative is 0).
///
/// Gains. Near the zero set the level obeys f̈ = −s Kp f − (Kd − ṡ/s) ḟ with s = ‖J_f J‖
/// (ImplicitFunctionTaskLaw): Kd = 2√Kp is critically damped where s = 1, and the damping ratio is
/// 1/√s in general — choose Kp, Kd for the s of the field and robot at hand.

#include <string>

#include "dac/systems/control/field_at_tool.h"
#include "dac/systems/control/implicit_function_task_law.h"
#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

class ImplicitFunctionTask final : public systems::LeafSystem {
 public:
  /// Entries of the "state" output.
  enum StateEntry {
    kLevel,
    kVelocity,
    kDesiredVelocity,
    kDesiredAcceleration,
    kReferenceAcceleration,
    kActive,
    kFeedForward,
    kStateSize
  };

  /// Throws std::invalid_argument as ImplicitFunctionTaskLaw does (num_joints < 1, bad gains).
  ImplicitFunctionTask(int num_joints, const ImplicitFunctionTaskLaw::Parameters& parameters,
                       std::string task_name = "implicit_function");

  const systems::InputPortOf<multibody::RobotDynamics>& get_dynamics_input_port() const {
    return dynamics_;
  }
  const systems::InputPortOf<FieldAtTool>& get_field_at_tool_input_port() const {
    return field_at_tool_;
  }
  const systems::OutputPortOf<TaskSpec>& get_task_output_port() const { return task_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_state_output_port() const { return state_; }

  const ImplicitFunctionTaskLaw& law() const { return law_; }
  int num_joints() const { return law_.num_joints(); }

  /// The law's intermediate quantities, from the context's inputs (cached).
  const ImplicitFunctionTaskState& EvalLawState(const systems::Context& context) const;

 private:
  struct Result {
    TaskSpec task;
    ImplicitFunctionTaskState state;
  };

  ImplicitFunctionTaskLaw law_;
  std::string task_name_;
  systems::InputPortOf<multibody::RobotDynamics> dynamics_;
  systems::InputPortOf<FieldAtTool> field_at_tool_;
  int result_cache_ = -1;
  systems::OutputPortOf<TaskSpec> task_;
  systems::OutputPortOf<Eigen::VectorXd> state_;
};

}  // namespace dac::control
