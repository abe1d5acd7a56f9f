#pragma once
// Test helpers for dac_control: random matrices for rapidcheck properties, a moving-sphere
// implicit field (a simple analytic stand-in for the metaball field) and a planar 2R arm.

#include <cmath>
#include <vector>

#include <rapidcheck.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control::test {

/// A random matrix with entries in [-1, 1] (multiples of 1e-3), drawn inside a property.
inline Eigen::MatrixXd RandomMatrix(int rows, int cols) {
  const auto values = *rc::gen::container<std::vector<int>>(static_cast<std::size_t>(rows * cols),
                                                            rc::gen::inRange(-1000, 1001));
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows * cols; ++i) m.data()[i] = values[static_cast<std::size_t>(i)] * 1e-3;
  return m;
}

inline Eigen::VectorXd RandomVector(int size) { return RandomMatrix(size, 1); }

/// A random symmetric positive-definite "mass matrix": M Mᵀ + 0.2 I.
inline Eigen::MatrixXd RandomSpd(int n) {
  const Eigen::MatrixXd m = RandomMatrix(n, n);
  return m * m.transpose() + 0.2 * Eigen::MatrixXd::Identity(n, n);
}

/// Robot dynamics with random A, b, g and a random tool Jacobian.
inline multibody::RobotDynamics RandomDynamics(int n) {
  multibody::RobotDynamics d(n);
  d.mass_matrix = RandomSpd(n);
  d.coriolis = RandomVector(n);
  d.gravity = RandomVector(n);
  d.tool_jacobian = RandomMatrix(3, n);
  d.tool_bias_acceleration = RandomVector(3);
  return d;
}

/// q̈ = A⁻¹(Γ − b − g), computed independently of the code under test.
inline Eigen::VectorXd ForwardDynamics(const multibody::RobotDynamics& d,
                                       const Eigen::VectorXd& torque) {
  return d.mass_matrix.llt().solve(torque - d.coriolis - d.gravity);
}

/// A sphere of radius r whose centre moves as c(t) = c0 + a sin(ωt): f = ‖x − c(t)‖ − r, a signed
/// distance (‖∇f‖ = 1), f > 0 outside.
struct MovingSphere {
  Eigen::Vector3d center0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();
  double omega = 0.0;
  double radius = 0.1;

  Eigen::Vector3d Center(double t) const { return center0 + amplitude * std::sin(omega * t); }
  Eigen::Vector3d CenterVelocity(double t) const { return amplitude * omega * std::cos(omega * t); }
  Eigen::Vector3d CenterAcceleration(double t) const {
    return -amplitude * omega * omega * std::sin(omega * t);
  }
  double Value(const Eigen::Vector3d& x, double t) const { return (x - Center(t)).norm() - radius; }

  constraints::FieldSample Sample(const Eigen::Vector3d& x, double t,
                                  bool has_motion = true) const {
    constraints::FieldSample s;
    const Eigen::Vector3d r = x - Center(t);
    const double d = r.norm();
    const Eigen::Vector3d n = r / d;
    const Eigen::Matrix3d p = (Eigen::Matrix3d::Identity() - n * n.transpose()) / d;
    const Eigen::Vector3d cd = CenterVelocity(t);
    s.f = d - radius;
    s.gradient = n;
    s.hessian = p;
    s.has_motion = has_motion;
    s.df_dt = -n.dot(cd);
    s.dgradient_dt = -p * cd;
    s.d2f_dt2 = cd.dot(p * cd) - n.dot(CenterAcceleration(t));
    return s;
  }
};

/// A planar 2R arm in the x–y plane (link lengths l1, l2), tool kinematics in 3D (z row 0).
struct TwoLinkArm {
  double l1 = 0.5;
  double l2 = 0.4;

  Eigen::Vector3d Position(const Eigen::Vector2d& q) const {
    return {l1 * std::cos(q(0)) + l2 * std::cos(q(0) + q(1)),
            l1 * std::sin(q(0)) + l2 * std::sin(q(0) + q(1)), 0.0};
  }
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jacobian(const Eigen::Vector2d& q) const {
    Eigen::Matrix<double, 3, Eigen::Dynamic> j = Eigen::MatrixXd::Zero(3, 2);
    const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
    const double s12 = std::sin(q(0) + q(1)), c12 = std::cos(q(0) + q(1));
    j << -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12, 0.0, 0.0;
    return j;
  }
  Eigen::Matrix<double, 3, Eigen::Dynamic> JacobianDerivative(const Eigen::Vector2d& q,
                                                              const Eigen::Vector2d& v) const {
    Eigen::Matrix<double, 3, Eigen::Dynamic> j = Eigen::MatrixXd::Zero(3, 2);
    const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
    const double s12 = std::sin(q(0) + q(1)), c12 = std::cos(q(0) + q(1));
    const double w1 = v(0), w12 = v(0) + v(1);
    j << -l1 * c1 * w1 - l2 * c12 * w12, -l2 * c12 * w12, -l1 * s1 * w1 - l2 * s12 * w12,
        -l2 * s12 * w12, 0.0, 0.0;
    return j;
  }
  /// Tool kinematics of RobotDynamics (mass terms left as set by the caller).
  void Fill(const Eigen::Vector2d& q, const Eigen::Vector2d& v, multibody::RobotDynamics* d) const {
    d->tool_position = Position(q);
    d->tool_jacobian = Jacobian(q);
    d->tool_velocity = d->tool_jacobian * v;
    d->tool_bias_acceleration = JacobianDerivative(q, v) * v;
  }
};

}  // namespace dac::control::test
