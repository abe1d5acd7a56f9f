#include "dac/systems/primitives/pass_through.h"

#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
int CheckedSize(int size) {
  internal::CheckPositiveSize("PassThrough", "size", size);
  return size;
}
}  // namespace

PassThrough::PassThrough(int size)
    : size_(CheckedSize(size)),
      u_(DeclareVectorInputPort("u", size_)),
      y_(DeclareVectorOutputPort("y", size_, &PassThrough::CalcOutput,
                                 {DependencyTicket::input(u_)})) {}

void PassThrough::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  *y = EvalVectorInput(context, u_);
}

}  // namespace dac::systems
