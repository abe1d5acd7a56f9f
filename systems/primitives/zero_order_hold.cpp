#include "dac/systems/primitives/zero_order_hold.h"

#include "dac/systems/framework/state.h"
#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
const char* const kBlock = "ZeroOrderHold";

Eigen::VectorXd Zeros(int size) {
  internal::CheckPositiveSize(kBlock, "size", size);
  return Eigen::VectorXd::Zero(size);
}

int CheckedSize(double period, double offset, const Eigen::VectorXd& initial_value) {
  internal::CheckPeriod(kBlock, "period", period);
  internal::CheckOffset(kBlock, "offset", offset);
  internal::CheckPositiveSize(kBlock, "initial_value.size()",
                              static_cast<int>(initial_value.size()));
  internal::CheckFinite(kBlock, "initial_value", initial_value);
  return static_cast<int>(initial_value.size());
}
}  // namespace

ZeroOrderHold::ZeroOrderHold(double period, int size, double offset)
    : ZeroOrderHold(period, Zeros(size), offset) {}

ZeroOrderHold::ZeroOrderHold(double period, const Eigen::VectorXd& initial_value, double offset)
    : period_(period),
      offset_(offset),
      size_(CheckedSize(period, offset, initial_value)),
      u_(DeclareVectorInputPort("u", size_)),
      y_(DeclareVectorOutputPort("y", size_, &ZeroOrderHold::CalcOutput,
                                 {DependencyTicket::xd()})) {
  DeclareDiscreteState(initial_value);
  DeclarePeriodicDiscreteUpdateEvent(period, offset,
                                     [u = u_](const Context& context, DiscreteValues* next) {
                                       next->get_mutable_vector(0) = u.Eval(context);
                                     });
}

void ZeroOrderHold::set_held_value(Context* context, const Eigen::VectorXd& value) const {
  internal::CheckSize(kBlock, "value", value.size(), size_, "the hold");
  GetMyMutableContextFromRoot(context).get_mutable_discrete_state(0) = value;
}

void ZeroOrderHold::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  *y = context.get_discrete_state(0);
}

}  // namespace dac::systems
