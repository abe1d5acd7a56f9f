#pragma once
/// RobotSystem — the ports of a robot, declared once: the base of every block that stands for
/// the robot in a diagram (the simulated MultibodyPlant, the FRI hardware block FriRobot), so
/// that a diagram takes any of them and wires it through these accessors.
///
///   inputs   "torque"         vector[n]   joint torques Γ (N m; N for a prismatic joint)
///            "tool_force"     vector[3]   world-frame force f at the tool point (N): the
///                                         operator's hand
///   outputs  "state"          vector[2n]  x = (q, q̇)
///            "q"              vector[n]   joint positions (rad)
///            "v"              vector[n]   joint velocities q̇ (rad/s)
///            "tool_position"  vector[3]   tool point, world frame (m)
///            "robot_state"    RobotState {q, v}
///            "dynamics"       RobotDynamics at (q, q̇): A, b, g, tool x, ẋ, J, J̇q̇, the
///                             terms of eq. (12)
///
/// The base declares these ports in this order in its constructor (so they are inputs 0, 1 and
/// outputs 0 … 5 of every robot); a subclass declares its own ports after them. Each output is
/// computed by a protected pure virtual (CalcState … CalcDynamics) and depends on what the subclass
/// gives in OutputPrerequisites (its state, a cache entry). No output may depend on an input: a
/// robot has no direct feedthrough, so a controller closes its loop through it without an algebraic
/// loop.
///
/// Work several outputs share can live in one cache entry of RobotDynamics, "model_dynamics",
/// that the base declares before the outputs when OutputPrerequisites::model_dynamics is set
/// (computed by CalcModelDynamics; outputs name it with model_dynamics_ticket() and read it with
/// EvalModelDynamics).
///
/// Errors: the constructor throws std::invalid_argument for num_joints < 1, and
/// std::logic_error naming the output when its prerequisites name an input or nothing at all.

#include <optional>

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::multibody {

class RobotSystem : public systems::LeafSystem {
 public:
  /// What each output depends on (DependencyTicket): not an input, not nothing.
  struct OutputPrerequisites {
    systems::Prerequisites state;
    systems::Prerequisites positions;
    systems::Prerequisites velocities;
    systems::Prerequisites tool_position;
    systems::Prerequisites robot_state;
    systems::Prerequisites dynamics;
    /// Set: the base declares the cache entry "model_dynamics" with these prerequisites.
    std::optional<systems::Prerequisites> model_dynamics;
  };

  int num_joints() const { return num_joints_; }
  /// True when the robot adds g(q) to the commanded torque itself (the KRC does): a controller
  /// that adds it too must not (see FriRobot's GravityHandling).
  virtual bool gravity_compensated_by_robot() const = 0;

  const systems::InputPortOf<Eigen::VectorXd>& get_torque_input_port() const {
    return torque_input_;
  }
  const systems::InputPortOf<Eigen::VectorXd>& get_tool_force_input_port() const {
    return tool_force_input_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_state_output_port() const {
    return state_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_positions_output_port() const {
    return positions_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_velocities_output_port() const {
    return velocities_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_tool_position_output_port() const {
    return tool_position_output_;
  }
  const systems::OutputPortOf<RobotState>& get_robot_state_output_port() const {
    return robot_state_output_;
  }
  const systems::OutputPortOf<RobotDynamics>& get_dynamics_output_port() const {
    return dynamics_output_;
  }

 protected:
  /// Declares the ports above for `num_joints` joints (and "model_dynamics" if asked).
  RobotSystem(int num_joints, const OutputPrerequisites& prerequisites);

  /// Each output's calc; `out` has the output's size (a RobotState or RobotDynamics keeps its
  /// buffers between calls).
  virtual void CalcState(const systems::Context& context, Eigen::VectorXd* out) const = 0;
  virtual void CalcPositions(const systems::Context& context, Eigen::VectorXd* out) const = 0;
  virtual void CalcVelocities(const systems::Context& context, Eigen::VectorXd* out) const = 0;
  virtual void CalcToolPosition(const systems::Context& context, Eigen::VectorXd* out) const = 0;
  virtual void CalcRobotState(const systems::Context& context, RobotState* out) const = 0;
  virtual void CalcDynamics(const systems::Context& context, RobotDynamics* out) const = 0;
  /// The "model_dynamics" cache entry's calc; only called when it was declared (the default
  /// throws std::logic_error).
  virtual void CalcModelDynamics(const systems::Context& context, RobotDynamics* out) const;

  /// The ticket naming "model_dynamics" in OutputPrerequisites (it is the first cache entry).
  static systems::DependencyTicket model_dynamics_ticket() {
    return systems::DependencyTicket::cache_entry(kModelDynamicsCache);
  }
  /// The "model_dynamics" cache entry's value in `context` (this block's own).
  const RobotDynamics& EvalModelDynamics(const systems::Context& context) const {
    return EvalCache<RobotDynamics>(context, model_dynamics_cache_);
  }

 private:
  static constexpr int kModelDynamicsCache = 0;

  int DeclareModelDynamics(const std::optional<systems::Prerequisites>& prerequisites);

  int num_joints_;
  systems::InputPortOf<Eigen::VectorXd> torque_input_;
  systems::InputPortOf<Eigen::VectorXd> tool_force_input_;
  int model_dynamics_cache_;
  systems::OutputPortOf<Eigen::VectorXd> state_output_;
  systems::OutputPortOf<Eigen::VectorXd> positions_output_;
  systems::OutputPortOf<Eigen::VectorXd> velocities_output_;
  systems::OutputPortOf<Eigen::VectorXd> tool_position_output_;
  systems::OutputPortOf<RobotState> robot_state_output_;
  systems::OutputPortOf<RobotDynamics> dynamics_output_;
};

}  // namespace dac::multibody
