#pragma once
/// JointFriction — the friction torque of each joint of a robot, from its velocity: a smooth
/// Coulomb term and a viscous term, per joint.
///
///   input   "v"       vector[n]  joint velocities q̇ (rad/s; m/s for a prismatic joint)
///   output  "torque"  vector[n]  friction torque τ_f (N m; N), to be added to the commanded
///                                torque at the robot's "torque" input
///
///   τ_f,i = −τ_c,i · tanh(q̇_i / v_s) − b_i · q̇_i
///
///   τ_c  Coulomb level (N m, ≥ 0), b viscous coefficient (N m s/rad, ≥ 0), v_s the velocity
///        scale of the Coulomb term (rad/s, > 0).
///
/// Modelling choice: Coulomb friction is the discontinuous −τ_c sign(q̇) of a real joint, with
/// stiction at rest. The tanh regularisation replaces it by a smooth odd function (slope τ_c/v_s
/// at rest, within 1 − tanh(3) ≈ 0.5 % of τ_c above 3 v_s), so the integrator sees a right-hand
/// side without a jump at q̇ = 0 (no stick-slip events to locate); the price is that a joint
/// under a torque below τ_c creeps at a velocity below v_s instead of sticking.
///
/// Properties: |τ_f,i| ≤ τ_c,i + b_i |q̇_i|, τ_f,i q̇_i ≤ 0 (friction never adds energy), odd in
/// q̇, smooth. Stateless; direct feedthrough from "v" (a robot's "v" output has none from its
/// torque, so the loop robot → friction → torque is not algebraic).
///
/// Errors: std::invalid_argument naming the argument for sizes that differ, a negative or
/// non-finite coefficient, or v_s ≤ 0; an input of the wrong size throws at evaluation.

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::multibody {

class JointFriction final : public systems::LeafSystem {
 public:
  /// `coulomb` τ_c and `viscous` b, both of size n ≥ 1; `velocity_scale` v_s.
  JointFriction(const Eigen::VectorXd& coulomb, const Eigen::VectorXd& viscous,
                double velocity_scale);

  const systems::InputPortOf<Eigen::VectorXd>& get_velocity_input_port() const { return v_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_torque_output_port() const { return tau_; }
  int num_joints() const { return static_cast<int>(coulomb_.size()); }
  const Eigen::VectorXd& coulomb() const { return coulomb_; }
  const Eigen::VectorXd& viscous() const { return viscous_; }
  double velocity_scale() const { return velocity_scale_; }

  /// τ_f at joint velocities `v` (size n), the output's formula.
  Eigen::VectorXd CalcFriction(const Eigen::Ref<const Eigen::VectorXd>& v) const;

 private:
  void Apply(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> tau) const;
  void CalcTorque(const systems::Context& context, Eigen::VectorXd* out) const;

  Eigen::VectorXd coulomb_;
  Eigen::VectorXd viscous_;
  double velocity_scale_;
  systems::InputPortOf<Eigen::VectorXd> v_;
  systems::OutputPortOf<Eigen::VectorXd> tau_;
};

}  // namespace dac::multibody
