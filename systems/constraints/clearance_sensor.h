#pragma once
/// ClearanceSensor — how far the tool is from the TRUE surface: the distance from the tool point
/// to the nearest point of a cloud (the phantom's true surface points, not the controller's
/// samples), signed by the side of the surface the tool is on.
///
///   inputs:  "true_field"     ImplicitField over the true surface points (its frame motion
///                             applies: the points are R qᵢ + c in the world)
///            "tool_position"  vector[3]  tool point x (m)
///   output:  "clearance"      vector[1]  d = ‖x − p‖, p the nearest true point at any range
///                             (ImplicitField::NearestDistance); with a surface normal n, the
///                             signed d: −d when (x − p)·n < 0 (the tool is through the surface)
///   state:   none (the output depends on the two inputs only: evaluated when read, e.g. by a
///            publishing block, it adds no event and no integrator stop)
///
/// n is the unit normal of the surface on the side the tool comes from (normalised here); a zero
/// or non-finite n gives the unsigned d. An empty cloud gives +inf (NaN signed: no side); a
/// non-finite x gives NaN.

#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/framework/leaf_system.h"

namespace dac::constraints {

/// The clearance of `x` to the points of `truth`.
struct Clearance {
  double distance = 0.0;         ///< ‖x − p‖ (+inf for an empty cloud)
  double signed_distance = 0.0;  ///< ±distance by the side of n; NaN when n is zero or no point
};

/// `unit_normal`: unit, or zero (unknown side). Allocates nothing.
Clearance MeasureClearance(const ImplicitField& truth, const Eigen::Vector3d& x,
                           const Eigen::Vector3d& unit_normal);

/// `normal` normalised, or zero when it is zero or not finite.
Eigen::Vector3d UnitNormalOrZero(const Eigen::Vector3d& normal);

class ClearanceSensor final : public systems::LeafSystem {
 public:
  explicit ClearanceSensor(const Eigen::Vector3d& surface_normal = Eigen::Vector3d::Zero());

  const systems::InputPortOf<ImplicitField>& get_true_field_input_port() const {
    return true_field_;
  }
  const systems::InputPortOf<Eigen::VectorXd>& get_tool_position_input_port() const {
    return tool_position_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_clearance_output_port() const {
    return clearance_;
  }
  /// The unit normal used (zero: unsigned).
  const Eigen::Vector3d& surface_normal() const { return normal_; }
  bool is_signed() const { return !normal_.isZero(); }

 private:
  void CalcClearance(const systems::Context& context, Eigen::VectorXd* out) const;

  Eigen::Vector3d normal_;
  systems::InputPortOf<ImplicitField> true_field_;
  systems::InputPortOf<Eigen::VectorXd> tool_position_;
  systems::OutputPortOf<Eigen::VectorXd> clearance_;
};

}  // namespace dac::constraints
