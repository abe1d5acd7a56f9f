#include "dac/systems/primitives/demultiplexer.h"

#include <string>
#include <utility>

#include "dac/systems/primitives/internal/argument_checks.h"

namespace dac::systems {

namespace {
const char* const kBlock = "Demultiplexer";

std::vector<int> Even(int size, int output_size) {
  internal::CheckPositiveSize(kBlock, "size", size);
  internal::CheckPositiveSize(kBlock, "output_size", output_size);
  if (size % output_size != 0) {
    internal::ThrowArgument(
        kBlock, "output_size",
        "= " + std::to_string(output_size) + " does not divide size = " + std::to_string(size));
  }
  return std::vector<int>(static_cast<size_t>(size / output_size), output_size);
}
}  // namespace

Demultiplexer::Demultiplexer(int size, int output_size) : Demultiplexer(Even(size, output_size)) {}

Demultiplexer::Demultiplexer(std::vector<int> output_sizes)
    : output_sizes_(std::move(output_sizes)) {
  if (output_sizes_.empty()) {
    internal::ThrowArgument(kBlock, "output_sizes", "is empty: a demultiplexer needs outputs");
  }
  int total = 0;
  for (size_t i = 0; i < output_sizes_.size(); ++i) {
    const std::string name = "output_sizes[" + std::to_string(i) + "]";
    internal::CheckPositiveSize(kBlock, name.c_str(), output_sizes_[i]);
    offsets_.push_back(total);
    total += output_sizes_[i];
  }
  DeclareVectorInputPort("u", total);
  for (size_t i = 0; i < output_sizes_.size(); ++i) {
    const int offset = offsets_[i];
    const int n = output_sizes_[i];
    DeclareVectorOutputPort("y" + std::to_string(i), n,
                            [this, offset, n](const Context& context, Eigen::VectorXd* y) {
                              *y = EvalVectorInput(context, 0).segment(offset, n);
                            },
                            {DependencyTicket::input(0)});
  }
}

}  // namespace dac::systems
