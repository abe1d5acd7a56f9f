#pragma once
// Private helpers of dac_control: argument checks that name what is at fault. Not installed.

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "dac/systems/control/task_spec.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control::internal {

/// The joint count the mass-matrix factor's and the hierarchy solver's loops are also compiled
/// for, besides any n at run time (the LWR 4+'s 7: loops of known length, unrolled).
inline constexpr int kLwrJoints = 7;

/// Every entry finite: x · 0 is 0 for a finite x and NaN for ±inf or NaN, so the sum is 0 exactly
/// when all are. Eigen vectorises the sum; its allFinite, entry by entry, cost a control tick ~1k
/// instructions on the hierarchy's checks alone.
template <class Derived>
bool AllFinite(const Eigen::DenseBase<Derived>& x) {
  return (x.derived().array() * 0.0).sum() == 0.0;
}

inline std::string Dims(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

/// Throws std::invalid_argument unless `task` is non-null and sized m×n.
inline void CheckTaskSize(const char* who, const TaskSpec* task, int m, int n) {
  if (task == nullptr) throw std::invalid_argument(std::string(who) + ": task is null");
  if (task->jacobian.rows() != m || task->jacobian.cols() != n ||
      task->bias_acceleration.size() != m || task->reference_acceleration.size() != m) {
    throw std::invalid_argument(
        std::string(who) + ": task '" + task->name + "' must be sized " + std::to_string(m) +
        " DOF x " + std::to_string(n) + " joints (use MakeTaskSpec), got jacobian " +
        Dims(task->jacobian.rows(), task->jacobian.cols()) + ", bias_acceleration " +
        std::to_string(task->bias_acceleration.size()) + ", reference_acceleration " +
        std::to_string(task->reference_acceleration.size()));
  }
}

/// Throws std::invalid_argument unless the tool terms of `dynamics` are sized for n joints.
inline void CheckToolKinematics(const char* who, const multibody::RobotDynamics& dynamics, int n) {
  if (dynamics.tool_jacobian.cols() != n) {
    throw std::invalid_argument(std::string(who) + ": dynamics.tool_jacobian is " +
                                Dims(dynamics.tool_jacobian.rows(), dynamics.tool_jacobian.cols()) +
                                ", the law is sized for " + std::to_string(n) + " joints");
  }
}

inline void CheckGain(const char* who, const char* name, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(who) + ": " + name + " must be finite and >= 0, got " +
                                std::to_string(value));
  }
}

inline void CheckPositive(const char* who, const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(who) + ": " + name + " must be finite and > 0, got " +
                                std::to_string(value));
  }
}

inline void CheckJoints(const char* who, int n) {
  if (n < 1) {
    throw std::invalid_argument(std::string(who) + ": num_joints must be >= 1, got " +
                                std::to_string(n));
  }
}

}  // namespace dac::control::internal
