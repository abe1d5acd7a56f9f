#include "dac/systems/primitives/multiplexer.h"

#include <string>
#include <utility>

#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
std::vector<int> Scalars(int n) {
  internal::CheckPositiveSize("Multiplexer", "num_scalar_inputs", n);
  return std::vector<int>(static_cast<size_t>(n), 1);
}

std::vector<int> Checked(std::vector<int> input_sizes) {
  if (input_sizes.empty()) {
    internal::ThrowArgument("Multiplexer", "input_sizes", "is empty: a multiplexer needs inputs");
  }
  for (size_t i = 0; i < input_sizes.size(); ++i) {
    const std::string name = "input_sizes[" + std::to_string(i) + "]";
    internal::CheckPositiveSize("Multiplexer", name.c_str(), input_sizes[i]);
  }
  return input_sizes;
}

// Where each input starts in y, and (last) the size of y.
std::vector<int> Offsets(const std::vector<int>& sizes) {
  std::vector<int> offsets{0};
  for (int n : sizes) offsets.push_back(offsets.back() + n);
  return offsets;
}
}  // namespace

Multiplexer::Multiplexer(int num_scalar_inputs) : Multiplexer(Scalars(num_scalar_inputs)) {}

Multiplexer::Multiplexer(std::vector<int> input_sizes)
    : input_sizes_(Checked(std::move(input_sizes))),
      offsets_(Offsets(input_sizes_)),
      inputs_(DeclareInputs()),
      y_(DeclareVectorOutputPort("y", offsets_.back(), &Multiplexer::CalcOutput,
                                 {DependencyTicket::all_inputs()})) {
  offsets_.pop_back();
}

std::vector<InputPortOf<Eigen::VectorXd>> Multiplexer::DeclareInputs() {
  std::vector<InputPortOf<Eigen::VectorXd>> inputs;
  inputs.reserve(input_sizes_.size());
  for (size_t i = 0; i < input_sizes_.size(); ++i) {
    inputs.push_back(DeclareVectorInputPort("u" + std::to_string(i), input_sizes_[i]));
  }
  return inputs;
}

const InputPortOf<Eigen::VectorXd>& Multiplexer::get_input_port(int i) const {
  System::get_input_port(i);  // an index out of range throws, naming the block
  return inputs_[static_cast<size_t>(i)];
}

void Multiplexer::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  for (size_t k = 0; k < inputs_.size(); ++k) {
    y->segment(offsets_[k], input_sizes_[k]) = EvalVectorInput(context, inputs_[k]);
  }
}

}  // namespace dac::systems
