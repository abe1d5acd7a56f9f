#include "dac/systems/primitives/adder.h"

#include <string>

#include "dac/systems/primitives/internal/argument_checks.h"

namespace dac::systems {

Adder::Adder(int num_inputs, int size) : size_(size) {
  internal::CheckPositiveSize("Adder", "num_inputs", num_inputs);
  internal::CheckPositiveSize("Adder", "size", size);
  for (int i = 0; i < num_inputs; ++i) DeclareVectorInputPort("u" + std::to_string(i), size);
  DeclareVectorOutputPort("sum", size, &Adder::CalcSum, {DependencyTicket::all_inputs()});
}

void Adder::CalcSum(const Context& context, Eigen::VectorXd* sum) const {
  *sum = EvalVectorInput(context, 0);
  for (int i = 1; i < num_input_ports(); ++i) *sum += EvalVectorInput(context, i);
}

}  // namespace dac::systems
