#include "dac/systems/control/operator_hand_law.h"

#include "dac/systems/control/internal/checks.h"

namespace dac::control {

OperatorHandLaw::OperatorHandLaw(const Parameters& parameters) : parameters_(parameters) {
  systems::CheckOptionFields("OperatorHandLaw", parameters);  // the ranges of VisitFields
}

OperatorHandForce OperatorHandLaw::Compute(const Eigen::Vector3d& hand_position,
                                           const Eigen::Vector3d& hand_velocity,
                                           const Eigen::Vector3d& tool_position,
                                           const Eigen::Vector3d& tool_velocity) const {
  OperatorHandForce out;
  const Eigen::Vector3d raw = parameters_.stiffness * (hand_position - tool_position) +
                              parameters_.damping * (hand_velocity - tool_velocity);
  if (!raw.allFinite()) return out;
  const double magnitude = raw.norm();
  if (magnitude > parameters_.max_force) {
    out.force = raw * (parameters_.max_force / magnitude);
    out.magnitude = parameters_.max_force;
    out.saturated = true;
  } else {
    out.force = raw;
    out.magnitude = magnitude;
  }
  return out;
}

}  // namespace dac::control
