#pragma once
/// ConstraintModeSwitch — the hands-on controller's two states (§IV.B) as a block: hysteresis on
/// the level f of the tool point (ModeSwitch), and the torque of the active mode.
///
///   inputs:  "level"               vector[1]: f at the tool point (FieldAtToolSampler)
///            "free_torque"         vector[n]: Γ of eq. (21) (Cartesian + posture)
///            "constrained_torque"  vector[n]: Γ of eq. (20) (IF + tangent + posture)
///   outputs: "torque"       vector[n]: the active mode's input; only that one is evaluated, so
///                           the other mode's hierarchy is not computed
///            "mode"         vector[1]: 0 free, 1 constrained (depends on the state only)
///            "last_switch"  vector[3]: [number of switches, t and f of the last one] (NaN
///                           before the first; depends on the state only)
///   state:   discrete group 0, vector[4]: [mode, switches, t of last switch, f at last switch]
///
/// free → constrained when f falls below f_engage, constrained → free when f rises above
/// f_disengage > f_engage. Two mechanisms, one state:
///  - Witnesses (use_witnesses, for the Simulator with a continuous plant): "engage" = f − f_engage
///    while free (a constant +1 while constrained), direction positive → non-positive; "disengage"
///    = f − f_disengage while constrained (a constant −1 while free), direction negative →
///    non-negative. CVODE locates the crossing, so the switch happens at f = f_engage (resp.
///    f_disengage) to the root-finding tolerance. Switching makes the witness that fired jump to
///    its constant, away from zero, and the other one starts on the far side of its threshold.
///  - A periodic unrestricted update every update_period (if > 0): mode ← ModeSwitch::Next(mode,
///    f(t_k)). This is all a discrete-time executor needs: the update at t_k runs before the
///    outputs at t_k are evaluated, so Γ(t_k) already uses the mode decided by f(t_k).
///  An initialization update applies the same rule at the start (a witness needs a sign change,
///  so a tool that starts below f_engage would otherwise stay free). A NaN level keeps the mode.

#include <Eigen/Core>

#include "dac/systems/control/mode_switch.h"
#include "dac/systems/framework/leaf_system.h"

namespace dac::control {

struct ConstraintModeSwitchOptions {
  double engage_level = 0.0;     ///< f_engage: engage when f falls below it
  double disengage_level = 0.1;  ///< f_disengage > f_engage: disengage when f rises above it
  bool use_witnesses = true;     ///< declare the two witness functions
  double update_period = 1e-3;   ///< > 0: periodic mode update; 0: none
  ConstraintMode initial_mode = ConstraintMode::kFree;
};

class ConstraintModeSwitch final : public systems::LeafSystem {
 public:
  /// Entries of discrete state group 0.
  enum ModeEntry { kMode, kSwitchCount, kLastSwitchTime, kLastSwitchLevel, kModeStateSize };

  /// Throws std::invalid_argument naming the option at fault (num_joints < 1, f_disengage ≤
  /// f_engage, a negative or non-finite period, neither witnesses nor a period).
  ConstraintModeSwitch(int num_joints, const ConstraintModeSwitchOptions& options);

  const systems::InputPortOf<Eigen::VectorXd>& get_level_input_port() const { return level_; }
  const systems::InputPortOf<Eigen::VectorXd>& get_free_torque_input_port() const {
    return free_torque_;
  }
  const systems::InputPortOf<Eigen::VectorXd>& get_constrained_torque_input_port() const {
    return constrained_torque_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_torque_output_port() const { return torque_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_mode_output_port() const { return mode_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_last_switch_output_port() const {
    return last_switch_;
  }

  const ConstraintModeSwitchOptions& options() const { return options_; }
  const ModeSwitch& mode_switch() const { return switch_; }

  // Each takes this block's own context.
  ConstraintMode GetMode(const systems::Context& context) const;
  /// Sets the mode (e.g. to start constrained); does not count as a switch.
  void SetMode(systems::Context* context, ConstraintMode mode) const;
  /// Switch count, time and level of the last switch (NaN before the first).
  int GetSwitchCount(const systems::Context& context) const;
  double GetLastSwitchTime(const systems::Context& context) const;
  double GetLastSwitchLevel(const systems::Context& context) const;
  /// The mode ModeSwitch gives for the current level (what the updates would store).
  ConstraintMode NextMode(const systems::Context& context) const;
  /// The periodic update, applied to `context`: mode ← NextMode (counted if it changes).
  void UpdateModeAt(systems::Context* context) const;

 private:
  double Level(const systems::Context& context) const { return level_.Eval(context)(0); }
  /// Writes the switch into `mode_state` (the next state) if `mode` differs from the current.
  void RecordSwitch(const systems::Context& context, ConstraintMode mode,
                    Eigen::VectorXd* mode_state) const;

  int n_;
  ConstraintModeSwitchOptions options_;
  ModeSwitch switch_;
  systems::InputPortOf<Eigen::VectorXd> level_;
  systems::InputPortOf<Eigen::VectorXd> free_torque_;
  systems::InputPortOf<Eigen::VectorXd> constrained_torque_;
  int mode_group_ = -1;
  systems::OutputPortOf<Eigen::VectorXd> torque_;
  systems::OutputPortOf<Eigen::VectorXd> mode_;
  systems::OutputPortOf<Eigen::VectorXd> last_switch_;
};

}  // namespace dac::control
