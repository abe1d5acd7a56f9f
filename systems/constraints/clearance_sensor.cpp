#include "dac/systems/constraints/clearance_sensor.h"

#include <cmath>
#include <limits>

namespace dac::constraints {

Eigen::Vector3d UnitNormalOrZero(const Eigen::Vector3d& normal) {
  return normal.allFinite() && normal.norm() > 0.0 ? Eigen::Vector3d(normal.normalized())
                                                   : Eigen::Vector3d::Zero();
}

Clearance MeasureClearance(const ImplicitField& truth, const Eigen::Vector3d& x,
                           const Eigen::Vector3d& unit_normal) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const NearestPoint nearest = truth.NearestDistance(x);
  Clearance c;
  c.distance = nearest.distance;
  if (!x.allFinite()) {
    c.distance = kNaN;
    c.signed_distance = kNaN;
    return c;
  }
  if (unit_normal.isZero() || nearest.index == NearestPoint::kNone) {
    c.signed_distance = kNaN;
    return c;
  }
  // The nearest point is indexed in the cloud's own frame: take the offset there, then rotate it
  // into the world (x = R q + c).
  const FrameMotion& m = truth.frame_motion();
  const Eigen::Vector3d body = m.rotation.transpose() * (x - m.translation);
  const Eigen::Vector3d offset = m.rotation * (body - truth.cloud().position(nearest.index));
  c.signed_distance = offset.dot(unit_normal) < 0.0 ? -nearest.distance : nearest.distance;
  return c;
}

ClearanceSensor::ClearanceSensor(const Eigen::Vector3d& surface_normal)
    : normal_(UnitNormalOrZero(surface_normal)),
      true_field_(DeclareAbstractInputPort<ImplicitField>("true_field", ImplicitField())),
      tool_position_(DeclareVectorInputPort("tool_position", 3)),
      clearance_(DeclareVectorOutputPort("clearance", 1, &ClearanceSensor::CalcClearance,
                                         {systems::DependencyTicket::input(true_field_),
                                          systems::DependencyTicket::input(tool_position_)})) {}

void ClearanceSensor::CalcClearance(const systems::Context& context, Eigen::VectorXd* out) const {
  const Eigen::Vector3d x = tool_position_.Eval(context).head<3>();
  const Clearance c = MeasureClearance(true_field_.Eval(context), x, normal_);
  (*out)[0] = is_signed() ? c.signed_distance : c.distance;
}

}  // namespace dac::constraints
