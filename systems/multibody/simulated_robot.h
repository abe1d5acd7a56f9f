#pragma once
/// SimulatedRobot — what the simulated robots (MultibodyPlant, simbody::SimbodyPlant) share: a
/// RobotSystem integrated in the diagram. It owns the state, the joint damping parameter and the
/// outputs that only copy the state; a subclass gives the physics (DoCalcTimeDerivatives), the
/// tool position and the dynamics.
///
///   state        x = (q, q̇), continuous, 2n; initially the given positions and velocities
///                (each empty: zero)
///   parameter 0  joint damping D (vector[n], N m s/rad, ≥ 0); default the given one (empty:
///                the model's joint_damping())
///   outputs      "state", "q", "v" and "robot_state" copy x; every output of a simulated
///                robot depends on x only (StateOnlyPrerequisites), no direct feedthrough
///
/// The context helpers take this robot's context or a root context containing it.
///
/// Errors: std::invalid_argument prefixed with the block's name ("MultibodyPlant: …") for a
/// model without a movable joint, and for a vector of the wrong size, with a non-finite entry or
/// (the damping) a negative one, naming it.

#include <string>

#include <Eigen/Core>

#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_system.h"

namespace dac::multibody {

class SimulatedRobot : public RobotSystem {
 public:
  static constexpr int kJointDampingParameter = 0;

  /// Sets q (size n, finite; else std::invalid_argument).
  void SetPositions(systems::Context* context, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// Sets q̇ (size n, finite; else std::invalid_argument).
  void SetVelocities(systems::Context* context, const Eigen::Ref<const Eigen::VectorXd>& v) const;
  Eigen::VectorXd GetPositions(const systems::Context& context) const;
  Eigen::VectorXd GetVelocities(const systems::Context& context) const;
  /// Sets the joint damping parameter D (size n, finite, ≥ 0; else std::invalid_argument).
  void SetJointDamping(systems::Context* context,
                       const Eigen::Ref<const Eigen::VectorXd>& damping) const;
  const Eigen::VectorXd& GetJointDamping(const systems::Context& context) const;

 protected:
  /// `block` names the subclass in errors; `model` gives n, the name and the default damping.
  SimulatedRobot(std::string block, const RobotModel& model,
                 const Eigen::VectorXd& initial_positions,
                 const Eigen::VectorXd& initial_velocities, const Eigen::VectorXd& joint_damping);

  /// Every output on the continuous state only.
  static OutputPrerequisites StateOnlyPrerequisites();
  /// Throws std::invalid_argument "<block>: <what> …" unless `x` has size n (or is empty, when
  /// `allow_empty`) with finite entries (≥ 0 too, when `nonnegative`).
  void CheckJointVector(const char* what, const Eigen::Ref<const Eigen::VectorXd>& x,
                        bool allow_empty, bool nonnegative) const;
  [[noreturn]] void Fail(const std::string& what) const;
  const std::string& block_name() const { return block_; }

 private:
  void CalcState(const systems::Context& context, Eigen::VectorXd* out) const final;
  void CalcPositions(const systems::Context& context, Eigen::VectorXd* out) const final;
  void CalcVelocities(const systems::Context& context, Eigen::VectorXd* out) const final;
  void CalcRobotState(const systems::Context& context, RobotState* out) const final;

  std::string block_;
  std::string model_name_;
};

}  // namespace dac::multibody
