#include "dac/systems/control/field_at_tool.h"

namespace dac::control {

void SampleFieldAt(const constraints::ImplicitField& field, const Eigen::Vector3d& x,
                   FieldAtTool* out) {
  field.Evaluate(x, out);
}

constraints::ImplicitField MakeEmptyImplicitField() {
  return constraints::ImplicitField(constraints::PointCloud(), constraints::ImplicitFieldOptions{});
}

}  // namespace dac::control
