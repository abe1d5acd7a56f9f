#include "dac/systems/primitives/adder.h"

#include <string>

#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
int CheckedSize(int num_inputs, int size) {
  internal::CheckPositiveSize("Adder", "num_inputs", num_inputs);
  internal::CheckPositiveSize("Adder", "size", size);
  return size;
}
}  // namespace

Adder::Adder(int num_inputs, int size)
    : size_(CheckedSize(num_inputs, size)),
      inputs_(DeclareInputs(num_inputs)),
      sum_(DeclareVectorOutputPort("sum", size_, &Adder::CalcSum,
                                   {DependencyTicket::all_inputs()})) {}

std::vector<InputPortOf<Eigen::VectorXd>> Adder::DeclareInputs(int num_inputs) {
  std::vector<InputPortOf<Eigen::VectorXd>> inputs;
  inputs.reserve(static_cast<size_t>(num_inputs));
  for (int i = 0; i < num_inputs; ++i) {
    inputs.push_back(DeclareVectorInputPort("u" + std::to_string(i), size_));
  }
  return inputs;
}

const InputPortOf<Eigen::VectorXd>& Adder::get_input_port(int i) const {
  System::get_input_port(i);  // an index out of range throws, naming the block
  return inputs_[static_cast<size_t>(i)];
}

void Adder::CalcSum(const Context& context, Eigen::VectorXd* sum) const {
  *sum = EvalVectorInput(context, inputs_.front());
  for (size_t i = 1; i < inputs_.size(); ++i) *sum += EvalVectorInput(context, inputs_[i]);
}

}  // namespace dac::systems
