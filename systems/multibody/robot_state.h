#pragma once
/// Plain-Eigen value types through which the rest of dac sees a robot (systems/README.md: no
/// Simbody in public headers; systems/control sees robots only through these).

#include <Eigen/Core>

namespace dac::multibody {

/// Joint-space state of an n-joint robot.
struct RobotState {
  Eigen::VectorXd q;  ///< joint positions (rad), size n
  Eigen::VectorXd v;  ///< joint velocities q̇ (rad/s), size n
};

/// What a controller needs of the robot at one (q, q̇): the terms of eq. (12),
/// A(q) q̈ + b(q, q̇) + g(q) = Γ, and the kinematics of the tool (constraint) point.
/// All buffers are sized once (Resize) and then written in place, so a tick allocates nothing.
struct RobotDynamics {
  Eigen::MatrixXd mass_matrix;  ///< A(q), n×n, symmetric positive definite
  Eigen::VectorXd coriolis;     ///< b(q, q̇), n
  Eigen::VectorXd gravity;      ///< g(q), n
  Eigen::Vector3d tool_position = Eigen::Vector3d::Zero();           ///< x, world frame (m)
  Eigen::Vector3d tool_velocity = Eigen::Vector3d::Zero();           ///< ẋ = J q̇ (m/s)
  Eigen::Matrix<double, 3, Eigen::Dynamic> tool_jacobian;            ///< J, translational, 3×n
  Eigen::Vector3d tool_bias_acceleration = Eigen::Vector3d::Zero();  ///< J̇ q̇ (m/s²)

  explicit RobotDynamics(int n = 0) { Resize(n); }
  void Resize(int n) {
    mass_matrix.setZero(n, n);
    coriolis.setZero(n);
    gravity.setZero(n);
    tool_jacobian.setZero(3, n);
  }
  int num_joints() const { return static_cast<int>(coriolis.size()); }
};

}  // namespace dac::multibody
