#pragma once
/// RobotModel — a fixed-base robot read from URDF, and the quantities a controller needs of it at
/// one (q, q̇) (paper eq. 12):
///
///   A(q) q̈ + b(q, q̇) + g(q) = Γ                                        eq. (12)
///
///   A   mass matrix (n×n, symmetric positive definite; plus the armature on its diagonal)
///   b   Coriolis/centrifugal generalized force (zero at q̇ = 0)
///   g   generalized gravity force: holding still needs Γ = g
///
/// Constant model + mutable workspace (after Pinocchio): a RobotModel never changes after it is
/// loaded and is a cheap shared handle (copies share one immutable model; meant to be used from
/// several threads at once, each with its own workspace — not yet tested). Every buffer a
/// computation writes lives in a RobotWorkspace made by MakeWorkspace(); after the first call with
/// a workspace nothing is allocated (tested by counting operator new).
///
/// Conventions
///  - Joints are numbered depth-first from the root link (siblings in joint-name order, as urdfdom
///    orders them); fixed joints have no number. For a serial chain that is the chain order.
///  - The root link is the world (fixed base); its frame is the world frame.
///  - Gravity is a load option (default (0, 0, −9.81): world z up, as for the LWR). URDF has no
///    gravity element: the planar models need RobotModelOptions::gravity = (0, −9.81, 0).
///  - A spatial Jacobian has rows [ω; v]: angular velocity of the frame, then the linear velocity
///    of the point, both in world coordinates (as Simbody's and Drake's spatial vectors). A wrench
///    is [torque; force] in the same order.
///  - Units SI; angles in rad.
///
/// The computations are own recursions in world coordinates — forward kinematics (body poses,
/// velocities, Coriolis accelerations), composite-body A, Newton–Euler b and g, the Jacobians —
/// formed in place, because a general multibody library's realize and matrix operators cost more
/// than the arithmetic for a 3- to 7-joint chain (and they allocate). No Simbody here: dac::simbody
/// (systems/multibody/simbody/) builds a Simbody tree from the same parsed URDF, and the tests
/// check every quantity against Simbody's operators on it, closed forms and finite differences.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dac/systems/multibody/robot_state.h"

namespace dac::multibody {

/// A malformed or unsupported robot description. The message starts with the source (file name or
/// "<string>") and, where it is known, the line, and names the link or joint at fault.
class UrdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class JointType { kRevolute, kContinuous, kPrismatic };

/// One movable joint (fixed joints are folded into the tree and not listed).
struct JointInfo {
  std::string name;
  JointType type = JointType::kRevolute;
  std::string parent_link;
  std::string child_link;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          ///< unit axis in the child link frame
  double lower = -std::numeric_limits<double>::infinity();  ///< position limit (rad or m)
  double upper = std::numeric_limits<double>::infinity();
  double velocity_limit = std::numeric_limits<double>::infinity();  ///< rad/s or m/s
  double effort_limit = std::numeric_limits<double>::infinity();    ///< N m or N
  double damping = 0.0;  ///< viscous, N m s/rad (URDF <dynamics damping>)
};

/// A point fixed on a link (frame): index from RobotModel::FindLink, point in that link's frame.
struct Station {
  int link = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

struct RobotModelOptions {
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< world frame, m/s²
  /// Link carrying the tool point used by ComputeDynamics/ForwardDynamics without a Station.
  /// Empty: the link named "tool" if there is one, else the last link in depth-first order.
  std::string tool_link;
  Eigen::Vector3d tool_point = Eigen::Vector3d::Zero();  ///< in the tool link's frame
  /// If non-empty (size n), replaces the URDF joint damping.
  Eigen::VectorXd joint_damping;
  /// Armature (size n, ≥ 0, kg m² or kg for a prismatic joint; empty: zero): the rotor inertia of
  /// each joint's motor reflected through its gear (N² J_rotor), added to A(q)'s diagonal. URDF
  /// has no element for it. Without it the LWR's wrist has A(7,7) ≈ 8.7e-5 kg m², which makes
  /// joint damping or stiff joint-space feedback numerically stiff; see
  /// Lwr4PlusArmatureEstimate() for plausible values. (The rotor's gyroscopic coupling is
  /// neglected, as in the usual armature model.)
  Eigen::VectorXd armature;
};

/// Plausible LWR 4+ armature (kg m², joints A1 A2 E1 A3 A4 A5 A6): ESTIMATES, not published
/// figures. Order of magnitude N² J_rotor for the LWR's harmonic drives (N ≈ 160) with rotor
/// inertias of about 1.2e-5 kg m² (joints 1-2) down to 2e-6 kg m² (wrist). Under KUKA's
/// joint-torque control the apparent motor inertia is lower (torque feedback scales it down).
inline Eigen::VectorXd Lwr4PlusArmatureEstimate() {
  Eigen::VectorXd armature(7);
  armature << 0.30, 0.30, 0.15, 0.15, 0.10, 0.05, 0.05;
  return armature;
}

class RobotModel;
namespace internal {
struct RobotModelAccess;  // internal/robot_model_access.h: the parsed URDF, for dac::simbody
}

/// Every buffer the computations of one RobotModel write.
/// Made by RobotModel::MakeWorkspace; movable, not copyable; one per thread.
class RobotWorkspace {
 public:
  RobotWorkspace(RobotWorkspace&&) noexcept;
  RobotWorkspace& operator=(RobotWorkspace&&) noexcept;
  RobotWorkspace(const RobotWorkspace&) = delete;
  RobotWorkspace& operator=(const RobotWorkspace&) = delete;
  ~RobotWorkspace();

  struct Impl;  ///< defined in robot_model.cpp

 private:
  friend class RobotModel;
  explicit RobotWorkspace(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

using Vector6d = Eigen::Matrix<double, 6, 1>;

class RobotModel {
 public:
  /// Reads a URDF file. Throws UrdfError (message names file, link/joint and the fault) or
  /// std::runtime_error if the file cannot be read.
  static RobotModel FromUrdfFile(const std::string& path, const RobotModelOptions& options = {});
  /// Reads URDF text; `source_name` is used in error messages.
  static RobotModel FromUrdfString(const std::string& urdf_xml,
                                   const RobotModelOptions& options = {},
                                   const std::string& source_name = "<string>");

  // ---- the model (constant) ----
  const std::string& name() const;
  int num_joints() const;
  const std::vector<JointInfo>& joints() const;
  std::vector<std::string> joint_names() const;
  const std::vector<std::string>& link_names() const;  ///< depth-first, root first
  Eigen::VectorXd position_lower_limits() const;
  Eigen::VectorXd position_upper_limits() const;
  Eigen::VectorXd velocity_limits() const;
  Eigen::VectorXd effort_limits() const;
  const Eigen::VectorXd& joint_damping() const;
  const Eigen::VectorXd& armature() const;  ///< RobotModelOptions::armature (zeros if unset)
  const Eigen::Vector3d& gravity() const;
  /// Index of a link (frame) by name; throws std::invalid_argument listing the known links.
  int FindLink(std::string_view link_name) const;
  /// Station on a named link; throws std::invalid_argument for an unknown name.
  Station MakeStation(std::string_view link_name,
                      const Eigen::Vector3d& point = Eigen::Vector3d::Zero()) const;
  const Station& tool() const;  ///< the configured tool point (RobotModelOptions)
  double total_mass() const;    ///< of all moving links

  RobotWorkspace MakeWorkspace() const;

  // ---- computations: q, q̇ of size n (else std::invalid_argument); outputs preallocated ----
  // Each call takes the configuration it is about; the workspace remembers the last (q, q̇) and
  // recomputes only what changed.

  /// World pose of a link frame.
  Eigen::Isometry3d LinkPose(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                             int link) const;
  /// World position of a station.
  Eigen::Vector3d StationPosition(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Station& s) const;
  /// World velocity ẋ = J q̇ of a station.
  Eigen::Vector3d StationVelocity(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& v,
                                  const Station& s) const;
  /// Translational Jacobian of a station, J (3×n): ẋ = J q̇. `jacobian` must be 3×n.
  void StationJacobian(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Station& s, Eigen::Ref<Eigen::MatrixXd> jacobian) const;
  /// Spatial Jacobian (6×n) of the link frame at the station point: [ω; v] = J q̇.
  void SpatialJacobian(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Station& s, Eigen::Ref<Eigen::MatrixXd> jacobian) const;
  /// Bias acceleration J̇ q̇ of a station (world frame, m/s²): ẍ = J q̈ + J̇ q̇.
  Eigen::Vector3d StationBiasAcceleration(RobotWorkspace& ws,
                                          const Eigen::Ref<const Eigen::VectorXd>& q,
                                          const Eigen::Ref<const Eigen::VectorXd>& v,
                                          const Station& s) const;
  /// A(q), n×n.
  void MassMatrix(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                  Eigen::Ref<Eigen::MatrixXd> mass_matrix) const;
  /// b(q, q̇), n.
  void Coriolis(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> b) const;
  /// g(q), n: the torques that hold the robot still.
  void Gravity(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
               Eigen::Ref<Eigen::VectorXd> g) const;
  /// Potential energy of gravity, −Σ mᵢ gravityᵀ cᵢ (zero at the world origin), J.
  double PotentialEnergy(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// Kinetic energy ½ q̇ᵀ A q̇, J.
  double KineticEnergy(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v) const;

  /// Everything of eq. (12) and the station kinematics in one pass, into `out` (resized by the
  /// caller: RobotDynamics(n)); throws std::invalid_argument if `out` has the wrong size.
  void ComputeDynamics(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v, const Station& s,
                       RobotDynamics& out) const;
  /// Same for the configured tool station.
  void ComputeDynamics(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v, RobotDynamics& out) const;

  /// Forward dynamics: q̈ = A⁻¹ (τ + J_toolᵀ w − b − g − D q̇), eq. (12) solved for q̈, where
  /// w = [torque; force] is a world-frame wrench applied at the tool station (for a pure force
  /// at the tool point: w = [0; f]), J_tool the spatial Jacobian there, D = diag(joint_damping()).
  void ForwardDynamics(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v,
                       const Eigen::Ref<const Eigen::VectorXd>& tau, const Vector6d& tool_wrench,
                       Eigen::Ref<Eigen::VectorXd> qdd) const;

  struct Impl;  ///< defined in robot_model.cpp

 private:
  friend struct internal::RobotModelAccess;
  explicit RobotModel(std::shared_ptr<const Impl> impl);
  std::shared_ptr<const Impl> impl_;
};

}  // namespace dac::multibody
