#include "dac/systems/primitives/multiplexer.h"

#include <string>
#include <utility>

#include "dac/systems/primitives/internal/argument_checks.h"

namespace dac::systems {

namespace {
std::vector<int> Scalars(int n) {
  internal::CheckPositiveSize("Multiplexer", "num_scalar_inputs", n);
  return std::vector<int>(static_cast<size_t>(n), 1);
}
}  // namespace

Multiplexer::Multiplexer(int num_scalar_inputs) : Multiplexer(Scalars(num_scalar_inputs)) {}

Multiplexer::Multiplexer(std::vector<int> input_sizes) : input_sizes_(std::move(input_sizes)) {
  if (input_sizes_.empty()) {
    internal::ThrowArgument("Multiplexer", "input_sizes", "is empty: a multiplexer needs inputs");
  }
  int total = 0;
  for (size_t i = 0; i < input_sizes_.size(); ++i) {
    const std::string name = "input_sizes[" + std::to_string(i) + "]";
    internal::CheckPositiveSize("Multiplexer", name.c_str(), input_sizes_[i]);
    offsets_.push_back(total);
    total += input_sizes_[i];
    DeclareVectorInputPort("u" + std::to_string(i), input_sizes_[i]);
  }
  DeclareVectorOutputPort("y", total, &Multiplexer::CalcOutput, {DependencyTicket::all_inputs()});
}

void Multiplexer::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  for (int i = 0; i < num_input_ports(); ++i) {
    const size_t k = static_cast<size_t>(i);
    y->segment(offsets_[k], input_sizes_[k]) = EvalVectorInput(context, i);
  }
}

}  // namespace dac::systems
