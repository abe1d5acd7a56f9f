#include "dac/systems/primitives/integrator.h"

#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
const char* const kBlock = "Integrator";

Eigen::VectorXd Zeros(int size) {
  internal::CheckPositiveSize(kBlock, "size", size);
  return Eigen::VectorXd::Zero(size);
}

int CheckedSize(const Eigen::VectorXd& initial_value) {
  internal::CheckPositiveSize(kBlock, "initial_value.size()",
                              static_cast<int>(initial_value.size()));
  internal::CheckFinite(kBlock, "initial_value", initial_value);
  return static_cast<int>(initial_value.size());
}
}  // namespace

Integrator::Integrator(int size) : Integrator(Zeros(size)) {}

Integrator::Integrator(const Eigen::VectorXd& initial_value)
    : size_(CheckedSize(initial_value)),
      u_(DeclareVectorInputPort("u", size_)),
      y_(DeclareVectorOutputPort("y", size_, &Integrator::CalcOutput, {DependencyTicket::xc()})) {
  DeclareContinuousState(initial_value);
}

void Integrator::set_integral_value(Context* context, const Eigen::VectorXd& value) const {
  internal::CheckSize(kBlock, "value", value.size(), size_, "the integrator");
  GetMyMutableContextFromRoot(context).SetContinuousState(value);
}

void Integrator::DoCalcTimeDerivatives(const Context& context,
                                       Eigen::Ref<Eigen::VectorXd> derivatives) const {
  derivatives = EvalVectorInput(context, u_);  // ẋ = u
}

void Integrator::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  *y = context.get_continuous_state();
}

}  // namespace dac::systems
