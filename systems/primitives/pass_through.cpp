#include "dac/systems/primitives/pass_through.h"

#include "dac/systems/primitives/internal/argument_checks.h"

namespace dac::systems {

PassThrough::PassThrough(int size) : size_(size) {
  internal::CheckPositiveSize("PassThrough", "size", size);
  DeclareVectorInputPort("u", size);
  DeclareVectorOutputPort("y", size, &PassThrough::CalcOutput, {DependencyTicket::input(0)});
}

void PassThrough::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  *y = EvalVectorInput(context, 0);
}

}  // namespace dac::systems
