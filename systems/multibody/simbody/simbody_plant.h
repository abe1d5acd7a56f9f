#pragma once
/// SimbodyPlant — a fixed-base robot simulated by Simbody: the ports of MultibodyPlant
/// (RobotSystem's), but the physics is Simbody's own forward dynamics on the Simbody tree built
/// from the same URDF (SimbodyModel), not RobotModel's recursions. A diagram swaps it for
/// MultibodyPlant, so a controller can run against an independent implementation of the physics.
///
///   inputs   "torque"         vector[n]   joint torques Γ (N m; N for a prismatic joint)
///            "tool_force"     vector[3]   world-frame force f at the tool point (N); a standalone
///                                         context without a source reads 0
///   outputs  "state"          vector[2n]  x = (q, q̇)
///            "q", "v"         vector[n]   joint positions (rad), velocities (rad/s)
///            "tool_position"  vector[3]   tool point, world frame (m): Simbody's
///            "robot_state"    RobotState {q, v}
///            "dynamics"       RobotDynamics at (q, q̇): A, b, g, tool x, ẋ, J, J̇q̇ — by default
///                             Simbody's operators (SimbodyModel::ComputeDynamics); with
///                             SimbodyPlantOptions::dynamics_model, that model's recursions
///   state    x = (q, q̇), continuous, 2n (SimulatedRobot: the state, the damping parameter,
///            the outputs that copy x and the context helpers)
///   parameter 0  joint damping D (vector[n], N m s/rad, ≥ 0)
///
///   ẋ = (q̇, q̈),  q̈ from Simbody's forward dynamics of
///   A(q) q̈ + b(q, q̇) + g(q) = Γ + Jᵀ f − D q̇         eq. (12) with the hand force and friction
///   (SimbodyModel::ForwardDynamics: Γ − D q̇ as mobility forces, Force::Gravity, f at the tool
///   station; with the model's armature, (A + I_a) q̈ solved by Cholesky). The derivative never
///   reads "dynamics".
///
/// What "dynamics" reports. By default the physics being integrated, from Simbody: the flagship
/// run on this plant is then Simbody's end to end, a check of the whole loop against an
/// independent implementation. A model-mismatch study needs the other set-up, which is what the
/// hardware gives (FriRobot reports the controller's RobotModel at the measured state): build the
/// plant from the "true" model (e.g. a perturbed URDF) and set dynamics_model to the controller's
/// model; "dynamics" is then that model's ComputeDynamics at the Simbody state, while the motion is
/// the true model's.
///
/// Every output depends on the continuous state only (no direct feedthrough). The block is
/// immutable; the SimTK::State and buffers live in the context's scratch (one per context).
/// Unlike MultibodyPlant, an evaluation may allocate (Simbody's operators do).
///
/// Errors: the constructor throws std::invalid_argument naming the option at fault. A
/// non-finite torque or tool force makes q̈ NaN (the Simulator reports it naming this plant and
/// the time). An unconnected "torque" input throws when the derivatives are evaluated.

#include <optional>

#include <Eigen/Core>

#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_state.h"
#include "dac/systems/multibody/robot_system.h"
#include "dac/systems/multibody/simbody/simbody_model.h"
#include "dac/systems/multibody/simulated_robot.h"

namespace dac::simbody {

struct SimbodyPlantOptions {
  /// Default of the joint damping parameter D (size n, finite, ≥ 0). Empty: the model's
  /// joint_damping() (from the URDF or RobotModelOptions).
  Eigen::VectorXd joint_damping;
  /// Initial joint positions (size n, finite). Empty: zero.
  Eigen::VectorXd initial_positions;
  /// Initial joint velocities (size n, finite). Empty: zero.
  Eigen::VectorXd initial_velocities;
  /// Gravity of the simulated world (m/s², finite). Empty: the model's gravity().
  std::optional<Eigen::Vector3d> gravity;
  /// Empty: "dynamics" is Simbody's. Set: "dynamics" is this model's ComputeDynamics at the
  /// plant's state (same joint count; typically the controller's model).
  std::optional<multibody::RobotModel> dynamics_model;
};

class SimbodyPlant final : public multibody::SimulatedRobot {
 public:
  explicit SimbodyPlant(multibody::RobotModel model, const SimbodyPlantOptions& options = {});

  /// The model the Simbody tree was built from.
  const multibody::RobotModel& model() const { return simbody_model_.robot_model(); }
  const SimbodyModel& simbody_model() const { return simbody_model_; }
  /// True when "dynamics" comes from SimbodyPlantOptions::dynamics_model.
  bool reports_dynamics_model() const { return dynamics_model_.has_value(); }
  /// False: the plant applies Γ as given; gravity is g(q) in eq. (12).
  bool gravity_compensated_by_robot() const final { return false; }

  /// Simbody's kinetic energy at the context's state, with the armature's (J).
  double CalcKineticEnergy(const systems::Context& context) const;
  /// Simbody's gravity potential energy at the context's q (J).
  double CalcPotentialEnergy(const systems::Context& context) const;

 protected:
  void DoCalcTimeDerivatives(const systems::Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const final;

 private:
  void CalcToolPosition(const systems::Context& context, Eigen::VectorXd* out) const final;
  void CalcDynamics(const systems::Context& context, multibody::RobotDynamics* out) const final;

  SimbodyModel simbody_model_;
  std::optional<multibody::RobotModel> dynamics_model_;
  int n_;
  int scratch_ = -1;
};

}  // namespace dac::simbody
