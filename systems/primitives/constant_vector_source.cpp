#include "dac/systems/primitives/constant_vector_source.h"

#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
const char* const kBlock = "ConstantVectorSource";

int CheckedSize(const Eigen::VectorXd& value) {
  internal::CheckPositiveSize(kBlock, "value.size()", static_cast<int>(value.size()));
  internal::CheckFinite(kBlock, "value", value);
  return static_cast<int>(value.size());
}
}  // namespace

ConstantVectorSource::ConstantVectorSource(const Eigen::VectorXd& value)
    : size_(CheckedSize(value)),
      y_(DeclareVectorOutputPort("y", size_, &ConstantVectorSource::CalcOutput,
                                 {DependencyTicket::parameters()})) {
  DeclareNumericParameter(value);
}

const Eigen::VectorXd& ConstantVectorSource::get_source_value(const Context& context) const {
  return GetMyContextFromRoot(context).get_numeric_parameter(0);
}

void ConstantVectorSource::set_source_value(Context* context, const Eigen::VectorXd& value) const {
  internal::CheckSize(kBlock, "value", value.size(), size_, "the source");
  internal::CheckFinite(kBlock, "value", value);
  GetMyMutableContextFromRoot(context).get_mutable_numeric_parameter(0) = value;
}

void ConstantVectorSource::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  *y = context.get_numeric_parameter(0);
}

}  // namespace dac::systems
