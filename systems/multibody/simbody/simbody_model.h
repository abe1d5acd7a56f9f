#pragma once
/// SimbodyModel — the robot of a RobotModel as a Simbody MobilizedBody tree, built from the same
/// parsed URDF (links, joint frames and axes, mass properties), with the terms of eq. (12), the
/// tool kinematics and the forward dynamics taken from Simbody's own operators: an implementation
/// of the robot's physics independent of RobotModel's recursions. SimbodyPlant integrates it, and
/// the tests check RobotModel against it.
///
///   link i of the model  →  MobilizedBody i (the root link is Ground); joint k → mobility k
///   revolute, continuous →  MobilizedBody::Pin; prismatic → Slider; fixed → Weld
///   gravity              →  Force::Gravity (the model's, or SimbodyModelOptions::gravity)
///
/// At (q, q̇), from Simbody:
///   A     calcM, plus diag(armature)                         eq. (12)
///   b     calcResidualForceIgnoringConstraints at q̈ = 0 with no applied force
///   g     −Jᵀ F_g: multiplyBySystemJacobianTranspose of Force::Gravity's body forces
///   J, J̇q̇  calcStationJacobian, calcBiasForStationJacobian; x, ẋ
///   findStationLocation/VelocityInGround
///   q̈     with the mobility forces τ − D q̇, Force::Gravity and the tool wrench w at the tool
///         station, q̈ = M⁻¹ (τ + J_toolᵀ w − b − g − D q̇) by calcAccelerationIgnoringConstraints
///         (articulated-body forward dynamics, O(n))
///   Armature (RobotModelOptions::armature): Simbody has no rotor inertia, so with a non-zero one
///         (M + I_a) q̈ = τ + J_toolᵀ w − b − g − D q̇ is solved by Cholesky, M from calcM and the
///         right-hand side as minus calcResidualForceIgnoringConstraints at q̈ = 0 with those
///         forces applied: the same equation of motion as RobotModel::ForwardDynamics.
///
/// Constant model + mutable workspace, as RobotModel: a SimbodyModel is a cheap shared handle, and
/// the SimTK::State with every buffer lives in a SimbodyWorkspace (one per thread or context). A
/// call re-realizes the state only when q or q̇ changed. Unlike RobotModel's recursions, some of
/// Simbody's operators allocate.
///
/// No Simbody type in this header (systems/README.md); the implementation is the translation unit
/// compiled as C++17 without NDEBUG. Errors: q, q̇, τ of the wrong size or not finite, a station
/// out of range or a workspace of another model throw std::invalid_argument naming the call.

#include <memory>
#include <optional>

#include <Eigen/Core>

#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::simbody {

struct SimbodyModelOptions {
  /// World-frame gravity of the Simbody tree (m/s², finite). Empty: the RobotModel's gravity().
  std::optional<Eigen::Vector3d> gravity;
};

class SimbodyModel;

/// The SimTK::State of one SimbodyModel and the buffers its calls write. Made by
/// SimbodyModel::MakeWorkspace; movable, not copyable.
class SimbodyWorkspace {
 public:
  SimbodyWorkspace(SimbodyWorkspace&&) noexcept;
  SimbodyWorkspace& operator=(SimbodyWorkspace&&) noexcept;
  SimbodyWorkspace(const SimbodyWorkspace&) = delete;
  SimbodyWorkspace& operator=(const SimbodyWorkspace&) = delete;
  ~SimbodyWorkspace();

  struct Impl;  ///< defined in simbody_model.cpp (Simbody)

 private:
  friend class SimbodyModel;
  explicit SimbodyWorkspace(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class SimbodyModel {
 public:
  /// Builds the Simbody tree of `model` (its parsed URDF, tool station, armature and damping).
  /// Throws std::invalid_argument for a non-finite options.gravity.
  explicit SimbodyModel(multibody::RobotModel model, const SimbodyModelOptions& options = {});

  /// The model the tree was built from: joint table, links, tool station, armature, damping.
  const multibody::RobotModel& robot_model() const;
  int num_joints() const;
  /// The gravity of the tree's Force::Gravity (m/s², world frame).
  const Eigen::Vector3d& gravity() const;

  SimbodyWorkspace MakeWorkspace() const;

  /// A, b, g and the station's x, ẋ, J, J̇q̇ (above) into `out` (resized to n).
  void ComputeDynamics(SimbodyWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v, const multibody::Station& s,
                       multibody::RobotDynamics& out) const;
  /// Same for the model's tool station.
  void ComputeDynamics(SimbodyWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v,
                       multibody::RobotDynamics& out) const;
  /// World position of a station (findStationLocationInGround).
  Eigen::Vector3d StationPosition(SimbodyWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const multibody::Station& s) const;

  /// q̈ from Simbody's forward dynamics (above) with joint damping D = diag(damping) (size n,
  /// finite); w = [torque; force] is a world-frame wrench at the tool station.
  void ForwardDynamics(SimbodyWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v,
                       const Eigen::Ref<const Eigen::VectorXd>& tau,
                       const Eigen::Ref<const Eigen::VectorXd>& damping,
                       const multibody::Vector6d& tool_wrench,
                       Eigen::Ref<Eigen::VectorXd> qdd) const;
  /// Same with the model's joint_damping().
  void ForwardDynamics(SimbodyWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v,
                       const Eigen::Ref<const Eigen::VectorXd>& tau,
                       const multibody::Vector6d& tool_wrench,
                       Eigen::Ref<Eigen::VectorXd> qdd) const;

  /// Simbody's kinetic energy (MultibodySystem::calcKineticEnergy) plus the armature's ½ q̇ᵀ I_a q̇.
  double KineticEnergy(SimbodyWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v) const;
  /// Force::Gravity's potential energy, −Σ mᵢ gravityᵀ cᵢ (zero at the world origin).
  double PotentialEnergy(SimbodyWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q) const;

  struct Impl;  ///< defined in simbody_model.cpp (Simbody)

 private:
  std::shared_ptr<const Impl> impl_;
};

}  // namespace dac::simbody
