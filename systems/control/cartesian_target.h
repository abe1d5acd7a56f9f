#pragma once
/// CartesianTarget — a desired tool-point trajectory sample (position, velocity, acceleration),
/// world frame, for CartesianTaskLaw and CartesianTangentTaskLaw. As a port value ("target"
/// inputs of the blocks) it is a vector[9]: [x_des; ẋ_des; ẍ_des].

#include <Eigen/Core>

namespace dac::control {

struct CartesianTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< x_des (m)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< ẋ_des (m/s)
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< ẍ_des (m/s²), feed-forward
};

/// Where a Cartesian task block takes its target from.
enum class CartesianTargetSource {
  kInput,      ///< its "target" input, vector[9]
  kToolPoint,  ///< x_des = the tool point x, ẋ_des = ẍ_des = 0 (no input): Kp has no effect
               ///< and Kd damps the tool, which zero gains leave free (the hands-on run, §IV.B)
};

/// The kToolPoint target for a tool at `tool_position`.
inline CartesianTarget TargetAtToolPoint(const Eigen::Vector3d& tool_position) {
  CartesianTarget target;
  target.position = tool_position;
  return target;
}

/// Size of a CartesianTarget as a vector port: position, velocity, acceleration.
inline constexpr int kCartesianTargetSize = 9;

/// [x_des; ẋ_des; ẍ_des] (size 9, as the framework guarantees for a vector[9] port) → target.
inline void CartesianTargetFromVector(const Eigen::Ref<const Eigen::VectorXd>& v,
                                      CartesianTarget* target) {
  target->position = v.segment<3>(0);
  target->velocity = v.segment<3>(3);
  target->acceleration = v.segment<3>(6);
}

}  // namespace dac::control
