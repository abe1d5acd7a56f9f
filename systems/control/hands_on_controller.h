#pragma once
/// HandsOnController — the two-state hands-on controller of §IV.B as a diagram of this folder's
/// blocks: free motion away from the constraint, the constraint hierarchy on it.
///
///   inputs:  "dynamics"     multibody::RobotDynamics (A, b, g, tool x, ẋ, J, J̇q̇)
///            "robot_state"  multibody::RobotState (q, q̇)
///            "field"        constraints::ImplicitField
///   outputs: "torque"       vector[n]: Γ of the current mode
///            "mode"         vector[1]: 0 free, 1 constrained (depends on the state only)
///            "level_set"    vector[1]: f(x, t) at the tool point
///            "last_switch"  vector[3]: [number of switches, t and f of the last one] (NaN
///                           before the first; depends on the state only)
///
///   dynamics, field → sampler (FieldAtToolSampler) → field_at_tool ─┬→ implicit_function_task
///                                                                   ├→ tangent_task
///                                             nominal_level ────────┴→ mode_switch.level
///     (f + T₀ − T: with an uncertainty margin on the threshold the switch's levels stay where
///     they are in space; without one it is f)
///   dynamics → cartesian_task;  robot_state, posture_target → posture_task
///   free_hierarchy        [cartesian_task, posture_task]                       eq. (21)
///     Γ = J_ptᵀ F_pt + J_{p|pt}ᵀ F_{p|pt}
///   constrained_hierarchy [implicit_function_task, tangent_task, posture_task]  eq. (20)
///     Γ = J_IFᵀ F_IF + J_{pt|IF}ᵀ F_{pt|IF} + J_{p|pt|IF}ᵀ F_{p|pt|IF}
///   mode_switch (ConstraintModeSwitch): the torque of the active mode; the other hierarchy is
///     not computed (its input is read on demand)
///
/// The Cartesian and tangent tasks target the tool point itself (CartesianTargetSource::
/// kToolPoint): with the LWR's zero gains they leave the tool free, Kd damping it. The IF task is
/// eq. (15) predicted or eq. (17) unpredicted (ImplicitFunctionTaskLaw::Parameters). The mode
/// switch's witnesses and periodic update, and the tangent frame's update every
/// mode_update_period, are the blocks' own events (ConstraintModeSwitch, CartesianTangentTask).
///
/// The context helpers below take this controller's context (GetMyContextFromRoot inside a larger
/// diagram). Errors: the constructor validates every option (std::invalid_argument naming it, e.g.
/// f_disengage ≤ f_engage); evaluation errors are those of the laws and the solver.

#include <optional>

#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/control/cartesian_tangent_task.h"
#include "dac/systems/control/cartesian_task.h"
#include "dac/systems/control/constraint_mode_switch.h"
#include "dac/systems/control/field_at_tool.h"
#include "dac/systems/control/field_at_tool_sampler.h"
#include "dac/systems/control/implicit_function_task.h"
#include "dac/systems/control/mode_switch.h"
#include "dac/systems/control/posture_task.h"
#include "dac/systems/control/tangent_frame.h"
#include "dac/systems/control/task_hierarchy.h"
#include "dac/systems/framework/diagram.h"
#include "dac/systems/framework/option_fields.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

struct HandsOnControllerOptions {
  double engage_level = 0.0;     ///< f_engage: engage when f falls below it
  double disengage_level = 0.1;  ///< f_disengage > f_engage: disengage when f rises above it
  /// IF task: Kp, Kd, use_feed_forward (true: eq. 15 "predicted", false: eq. 17 "unpredicted").
  ImplicitFunctionTaskLaw::Parameters implicit_function{.kp = 100.0, .kd = 20.0};
  /// Free-mode Cartesian task (eq. 21); zero gains as on the LWR. Its target is (x, 0, 0), so
  /// Kd acts as Cartesian damping and Kp has no effect.
  CartesianTaskLaw::Parameters cartesian{};
  /// Constrained-mode tangent task (eq. 20); zero gains as on the LWR, target (x, 0, 0).
  CartesianTangentTaskLaw::Parameters tangent{};
  /// Posture task in both modes: pure damping (Kp = 0) as on the LWR.
  PostureTaskLaw::Parameters posture{.kp = 0.0, .kd = 5.0};
  Eigen::VectorXd posture_target;  ///< q_des for posture Kp (empty: zeros)
  TaskHierarchyOptions hierarchy{.compensate_gravity = true, .compensate_coriolis = false};
  bool use_witnesses = true;         ///< declare the two witness functions
  double mode_update_period = 1e-3;  ///< > 0: periodic mode/frame update; 0: none
  ConstraintMode initial_mode = ConstraintMode::kFree;
  TangentFrame initial_frame{.valid = true};  ///< n = z, t₁ = x, t₂ = y
};

/// The fields of HandsOnControllerOptions, their ranges and rules (option_fields.h): the levels
/// as f_engage / f_disengage, the laws' sections, the posture target, the hierarchy and the mode
/// update; the initial mode and frame are the run's start, not among them.
template <class V>
void VisitFields(V& v, HandsOnControllerOptions& o) {
  v.Number("f_engage", o.engage_level);
  v.Number("f_disengage", o.disengage_level);
  v.Check(o.disengage_level > o.engage_level, "f_disengage",
          "must be greater than f_engage (" + systems::FormatOptionNumber(o.engage_level) +
              "), got " + systems::FormatOptionNumber(o.disengage_level));
  v.Section("implicit_function", [&](V& s) { VisitFields(s, o.implicit_function); });
  v.Section("cartesian", [&](V& s) { VisitFields(s, o.cartesian); });
  v.Section("tangent", [&](V& s) { VisitFields(s, o.tangent); });
  v.Section("posture", [&](V& s) {
    VisitFields(s, o.posture);
    s.Vector("target", o.posture_target, systems::kAnyLengthOrEmpty);
  });
  v.Section("hierarchy", [&](V& s) { VisitFields(s, o.hierarchy); });
  v.Boolean("use_witnesses", o.use_witnesses);
  v.Number("mode_update_period", o.mode_update_period, systems::Limits::NonNegative());
  v.Check(o.use_witnesses || o.mode_update_period > 0.0, "mode_update_period",
          "must be > 0 with use_witnesses false (else the mode never changes)");
}

class HandsOnController final : public systems::Diagram {
 public:
  /// Throws std::invalid_argument naming the option at fault.
  HandsOnController(int num_joints, const HandsOnControllerOptions& options);

  const systems::InputPortOf<multibody::RobotDynamics>& get_dynamics_input_port() const {
    return *dynamics_;
  }
  const systems::InputPortOf<multibody::RobotState>& get_robot_state_input_port() const {
    return *robot_state_;
  }
  const systems::InputPortOf<constraints::ImplicitField>& get_field_input_port() const {
    return *field_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_torque_output_port() const { return *torque_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_mode_output_port() const { return *mode_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_level_set_output_port() const {
    return *level_set_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_last_switch_output_port() const {
    return *last_switch_;
  }

  int num_joints() const { return n_; }
  const HandsOnControllerOptions& options() const { return options_; }
  /// The hysteresis law.
  const ModeSwitch& mode_switch() const { return switch_block_->mode_switch(); }

  // The blocks it is made of.
  const FieldAtToolSampler& sampler() const { return *sampler_; }
  const ImplicitFunctionTask& implicit_function_task() const { return *implicit_function_; }
  const CartesianTangentTask& tangent_task() const { return *tangent_; }
  const CartesianTask& cartesian_task() const { return *cartesian_; }
  const PostureTask& posture_task() const { return *posture_; }
  const TaskHierarchy& free_hierarchy() const { return *free_hierarchy_; }
  const TaskHierarchy& constrained_hierarchy() const { return *constrained_hierarchy_; }
  const ConstraintModeSwitch& switcher() const { return *switch_block_; }

  // Context helpers; `context` is this controller's.
  ConstraintMode GetMode(const systems::Context& context) const;
  /// Sets the mode (e.g. to start constrained); does not count as a switch.
  void SetMode(systems::Context* context, ConstraintMode mode) const;
  /// Switch count, time and level of the last switch (NaN before the first).
  int GetSwitchCount(const systems::Context& context) const;
  double GetLastSwitchTime(const systems::Context& context) const;
  double GetLastSwitchLevel(const systems::Context& context) const;
  /// The mode the switch gives for the current level (what the periodic update would store).
  ConstraintMode NextMode(const systems::Context& context) const;
  /// What the periodic events do, for callers stepping the controller themselves: mode ←
  /// NextMode, tangent frame ← the current one.
  void UpdateModeAt(systems::Context* context) const;
  /// The field sample at the tool point (cached).
  const FieldAtTool& EvalFieldAtTool(const systems::Context& context) const;
  /// The IF law's quantities at the context's inputs (cached), in either mode.
  const ImplicitFunctionTaskState& GetImplicitFunctionState(const systems::Context& context) const;

 private:
  const systems::Context& Sub(const systems::System& block, const systems::Context& context) const;
  systems::Context& MutableSub(const systems::System& block, systems::Context* context) const;

  int n_;
  HandsOnControllerOptions options_;
  const FieldAtToolSampler* sampler_ = nullptr;
  const ImplicitFunctionTask* implicit_function_ = nullptr;
  const CartesianTangentTask* tangent_ = nullptr;
  const CartesianTask* cartesian_ = nullptr;
  const PostureTask* posture_ = nullptr;
  const TaskHierarchy* free_hierarchy_ = nullptr;
  const TaskHierarchy* constrained_hierarchy_ = nullptr;
  const ConstraintModeSwitch* switch_block_ = nullptr;
  std::optional<systems::InputPortOf<multibody::RobotDynamics>> dynamics_;
  std::optional<systems::InputPortOf<multibody::RobotState>> robot_state_;
  std::optional<systems::InputPortOf<constraints::ImplicitField>> field_;
  std::optional<systems::OutputPortOf<Eigen::VectorXd>> torque_, mode_, level_set_, last_switch_;
};

}  // namespace dac::control
