#pragma once
/// MultibodyPlant — a fixed-base robot (a RobotModel) as a continuous-time block: the simulated
/// stand-in for the robot. Its ports are RobotSystem's (the FRI hardware block has the same), so a
/// diagram can swap one for the other.
///
///   inputs   "torque"       vector[n]  joint torques Γ (N m; N for a prismatic joint)
///            "tool_force"   vector[3]  world-frame force f at the tool point (N): the
///                                      operator's hand. (In a diagram every input needs a
///                                      source; a standalone context without one reads 0.)
///   outputs  "state"          vector[2n]  x = (q, q̇)
///            "q"              vector[n]   joint positions (rad)
///            "v"              vector[n]   joint velocities q̇ (rad/s)
///            "tool_position"  vector[3]   tool point, world frame (m)
///            "robot_state"    RobotState {q, v}
///            "dynamics"       RobotDynamics at (q, q̇): A, b, g, tool x, ẋ, J, J̇q̇
///                             (RobotModel::ComputeDynamics)
///   state    x = (q, q̇), continuous, 2n (SimulatedRobot: the state, the damping parameter,
///            the outputs that copy x and the context helpers)
///   parameter 0  joint damping D (vector[n], N m s/rad, ≥ 0)
///
///   A(q) q̈ + b(q, q̇) + g(q) = Γ + Jᵀ f − D q̇                         eq. (12) with the hand
///                                                                     force and joint friction
///   ẋ = (q̇, q̈)
///
/// Every output depends on the continuous state only (never on an input, nor on D): no direct
/// feedthrough, so a controller closes its loop through the plant without an algebraic loop.
///
/// The block is immutable; the RobotWorkspace every computation writes lives in the context's
/// scratch space (one per context). After the first evaluation with a context, derivatives and
/// outputs allocate nothing.
///
/// Errors: the constructor throws std::invalid_argument naming the option at fault (size, value).
/// A non-finite torque or tool force makes q̈ non-finite (NaN) instead of throwing, so that the
/// Simulator reports it as a SimulationError naming this plant and the time. An unconnected
/// "torque" input throws when the derivatives are evaluated.

#include <Eigen/Core>

#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_state.h"
#include "dac/systems/multibody/robot_system.h"
#include "dac/systems/multibody/simulated_robot.h"

namespace dac::multibody {

struct MultibodyPlantOptions {
  /// Default of the joint damping parameter D (size n, finite, ≥ 0). Empty: the model's
  /// joint_damping() (from the URDF or RobotModelOptions).
  Eigen::VectorXd joint_damping;
  /// Initial joint positions (size n, finite). Empty: zero.
  Eigen::VectorXd initial_positions;
  /// Initial joint velocities (size n, finite). Empty: zero.
  Eigen::VectorXd initial_velocities;
};

class MultibodyPlant final : public SimulatedRobot {
 public:
  explicit MultibodyPlant(RobotModel model, const MultibodyPlantOptions& options = {});

  const RobotModel& model() const { return model_; }
  /// False: the plant applies Γ as given; gravity is g(q) in eq. (12).
  bool gravity_compensated_by_robot() const final { return false; }

  /// ½ q̇ᵀ A q̇ at the context's state (J).
  double CalcKineticEnergy(const systems::Context& context) const;
  /// Gravity's potential energy at the context's q (J; RobotModel::PotentialEnergy).
  double CalcPotentialEnergy(const systems::Context& context) const;

 protected:
  void DoCalcTimeDerivatives(const systems::Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const final;

 private:
  void CalcToolPosition(const systems::Context& context, Eigen::VectorXd* out) const final;
  void CalcDynamics(const systems::Context& context, RobotDynamics* out) const final;

  RobotModel model_;
  int n_;
  int scratch_ = -1;
};

}  // namespace dac::multibody
