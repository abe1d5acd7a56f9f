#pragma once
/// HandsOnController — the two-state hands-on controller of §IV.B, composed from the laws of this
/// folder (no sub-diagram): free motion away from the constraint, the constraint hierarchy on it.
///
///   inputs:  0 "dynamics"     multibody::RobotDynamics (A, b, g, tool x, ẋ, J, J̇q̇)
///            1 "robot_state"  multibody::RobotState (q, q̇)
///            2 "field"        constraints::ImplicitField
///   outputs: 0 "torque"       vector[n]: Γ of the current mode
///            1 "mode"         vector[1]: 0 free, 1 constrained (depends on the state only)
///            2 "level_set"    vector[1]: f(x, t) at the tool point
///            3 "last_switch"  vector[3]: [number of switches, t and f of the last one] (NaN
///                             before the first; depends on the state only)
///   state:   discrete group 0, vector[4]: [mode, switches, t of last switch, f at last switch]
///            abstract 0: TangentFrame of the tangent task (see CartesianTangentTask)
///   cache:   "field_at_tool" (EvalFieldAtTool), "implicit_function" (the IF task and its
///            ImplicitFunctionTaskState, GetImplicitFunctionState), "torque": computed from the
///            context; the scratch space holds only the other tasks' and the solvers' buffers
///
///   free        Γ = J_ptᵀ F_pt + J_{p|pt}ᵀ F_{p|pt}                             eq. (21)
///               Cartesian task (3 DOF, target (x, 0, 0): zero gains leave the tool free) over
///               the posture task (damping Kd q̇, optional Kp towards posture_target)
///   constrained Γ = J_IFᵀ F_IF + J_{pt|IF}ᵀ F_{pt|IF} + J_{p|pt|IF}ᵀ F_{p|pt|IF}      eq. (20)
///               IF task (eq. 15 predicted / eq. 17 unpredicted, as ImplicitFunctionTask) over
///               the tangent task (zero gains) over the posture task
///
/// Mode switch (hysteresis, ModeSwitch): free → constrained when f falls below f_engage,
/// constrained → free when f rises above f_disengage > f_engage. Two mechanisms, one state:
///  - Witnesses (use_witnesses, for the Simulator with a continuous plant): "engage" = f − f_engage
///    while free (a constant +1 while constrained), direction positive → non-positive; "disengage"
///    = f − f_disengage while constrained (a constant −1 while free), direction negative →
///    non-negative. CVODE locates the crossing, so the switch happens at f = f_engage (resp.
///    f_disengage) to the root-finding tolerance. Switching the mode makes the witness that fired
///    jump to its constant, away from zero, so it cannot fire again at once, and the other one
///    starts on the far side of its own threshold (f_engage < f_disengage).
///  - A periodic unrestricted update every mode_update_period (if > 0): mode ← ModeSwitch::Next(
///    mode, f(t_k)) and the stored tangent frame ← the current one. This is all a discrete-time
///    executor (no continuous state, no witnesses, e.g. the real-time loop) needs: the update at
///    t_k runs before the outputs at t_k are evaluated, so Γ(t_k) already uses the mode decided by
///    f(t_k) — the switch is quantised to the period (|Δf| ≤ |ḟ|·period) but never delayed by a
///    tick. With witnesses as well, the update agrees with them (after a located switch f is on
///    the near side of the other threshold) and only catches a crossing they missed.
///  An initialization update applies the same rule once at the start (a witness needs a sign
///  change, so a tool that starts below f_engage would otherwise stay free), and
///  UpdateModeAt(context) does what the periodic update does, for callers stepping the block.
///
/// Errors: the constructor validates every option (std::invalid_argument naming it, e.g.
/// f_disengage ≤ f_engage); evaluation errors are those of the laws and the solver.

#include <vector>

#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/control/cartesian_tangent_task_law.h"
#include "dac/systems/control/cartesian_task_law.h"
#include "dac/systems/control/field_at_tool.h"
#include "dac/systems/control/implicit_function_task_law.h"
#include "dac/systems/control/mode_switch.h"
#include "dac/systems/control/posture_task_law.h"
#include "dac/systems/control/tangent_frame.h"
#include "dac/systems/control/task_hierarchy_solver.h"
#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/leaf_system.h"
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

class HandsOnController final : public systems::LeafSystem {
 public:
  /// Entries of discrete state group 0.
  enum ModeEntry { kMode, kSwitchCount, kLastSwitchTime, kLastSwitchLevel, kModeStateSize };
  const systems::OutputPort& get_last_switch_output_port() const { return get_output_port(3); }

  /// Throws std::invalid_argument naming the option at fault.
  HandsOnController(int num_joints, const HandsOnControllerOptions& options);

  using System::get_input_port;
  using System::get_output_port;
  const systems::InputPort& get_dynamics_input_port() const { return get_input_port(0); }
  const systems::InputPort& get_robot_state_input_port() const { return get_input_port(1); }
  const systems::InputPort& get_field_input_port() const { return get_input_port(2); }
  const systems::OutputPort& get_torque_output_port() const { return get_output_port(0); }
  const systems::OutputPort& get_mode_output_port() const { return get_output_port(1); }
  const systems::OutputPort& get_level_set_output_port() const { return get_output_port(2); }

  int num_joints() const { return n_; }
  const HandsOnControllerOptions& options() const { return options_; }
  const ModeSwitch& mode_switch() const { return switch_; }

  /// The mode held in `context` (this block's context).
  ConstraintMode GetMode(const systems::Context& context) const;
  /// Sets the mode (e.g. to start constrained); does not count as a switch.
  void SetMode(systems::Context* context, ConstraintMode mode) const;
  /// Switch count, time and level of the last switch (NaN before the first).
  int GetSwitchCount(const systems::Context& context) const;
  double GetLastSwitchTime(const systems::Context& context) const;
  double GetLastSwitchLevel(const systems::Context& context) const;
  /// The mode ModeSwitch gives for the current level (what UpdateModeAt would store).
  ConstraintMode NextMode(const systems::Context& context) const;
  /// The periodic update, applied to `context` (this block's): mode ← NextMode, frame ← current.
  void UpdateModeAt(systems::Context* context) const;
  /// The field sample at the tool point (cached).
  const FieldAtTool& EvalFieldAtTool(const systems::Context& context) const;
  /// The IF law's quantities at the current inputs (ImplicitFunctionTaskLaw::Compute on the field
  /// sample at the tool point and the dynamics input): the cache entry the constrained torque
  /// uses, computed from the context if stale. Valid in either mode and whether or not the torque
  /// was evaluated; needs the dynamics and field inputs.
  const ImplicitFunctionTaskState& GetImplicitFunctionState(const systems::Context& context) const;

 private:
  struct Scratch {
    TaskSpec cartesian, tangent, posture;
    TangentFrame frame;
    TaskHierarchyWorkspace free_workspace, constrained_workspace;
  };
  /// The cache entry "implicit_function": the IF task and the law's quantities (eq. 9–17).
  struct ImplicitFunctionTask {
    TaskSpec task;
    ImplicitFunctionTaskState state;
  };

  void CalcTorque(const systems::Context& context, Eigen::VectorXd* torque) const;
  /// Writes the switch into the next discrete state if `mode` differs from the current one.
  void RecordSwitch(const systems::Context& context, ConstraintMode mode,
                    Eigen::VectorXd* next_mode_state) const;
  void ComputeFrame(const systems::Context& context, TangentFrame* frame) const;
  double Level(const systems::Context& context) const;

  int n_;
  HandsOnControllerOptions options_;
  ModeSwitch switch_;
  ImplicitFunctionTaskLaw implicit_function_law_;
  CartesianTaskLaw cartesian_law_;
  CartesianTangentTaskLaw tangent_law_;
  PostureTaskLaw posture_law_;
  TaskHierarchySolver free_solver_;         // eq. (21): Cartesian (3), posture (n)
  TaskHierarchySolver constrained_solver_;  // eq. (20): IF (1), tangent (2), posture (n)
  const systems::InputPort* dynamics_ = nullptr;
  const systems::InputPort* robot_state_ = nullptr;
  const systems::InputPort* field_ = nullptr;
  int scratch_ = -1;
  int sample_cache_ = -1;
  int implicit_function_cache_ = -1;
  int torque_cache_ = -1;
};

}  // namespace dac::control
