#pragma once
/// OperatorHandLaw — the surgeon in simulation: a spring-damper from the operator's hand to the
/// tool point, saturated at a maximum force (the force the plant receives as external wrench).
///
///   F_raw = K (x_hand − x_tool) + D (ẋ_hand − ẋ_tool)
///   F     = F_raw · min(1, F_max / ‖F_raw‖)      (direction kept)

#include <Eigen/Core>

#include "dac/systems/framework/option_fields.h"

namespace dac::control {

struct OperatorHandForce {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< F on the tool, world frame (N)
  double magnitude = 0.0;                           ///< ‖F‖ (N), cf. Fig. 7
  bool saturated = false;                           ///< ‖F_raw‖ > F_max
};

class OperatorHandLaw {
 public:
  struct Parameters {
    double stiffness = 0.0;  ///< K (N/m)
    double damping = 0.0;    ///< D (N·s/m)
    double max_force = 0.0;  ///< F_max (N), > 0
  };

  /// Throws std::invalid_argument if stiffness or damping is negative or not finite, or
  /// max_force is not finite and > 0.
  explicit OperatorHandLaw(const Parameters& parameters);

  /// The hand's force on the tool. Non-finite inputs give a zero force (not saturated).
  OperatorHandForce Compute(const Eigen::Vector3d& hand_position,
                            const Eigen::Vector3d& hand_velocity,
                            const Eigen::Vector3d& tool_position,
                            const Eigen::Vector3d& tool_velocity) const;

  const Parameters& parameters() const { return parameters_; }

 private:
  Parameters parameters_;
};

/// The fields of OperatorHandLaw::Parameters and their ranges (option_fields.h).
template <class V>
void VisitFields(V& v, OperatorHandLaw::Parameters& p) {
  using systems::Limits;
  v.Number("stiffness", p.stiffness, Limits::NonNegative());
  v.Number("damping", p.damping, Limits::NonNegative());
  v.Number("max_force", p.max_force, Limits::Positive());
}

}  // namespace dac::control
