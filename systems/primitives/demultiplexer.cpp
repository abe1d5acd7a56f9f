#include "dac/systems/primitives/demultiplexer.h"

#include <string>
#include <utility>

#include "dac/systems/primitives/argument_checks.h"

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

std::vector<int> Checked(std::vector<int> output_sizes) {
  if (output_sizes.empty()) {
    internal::ThrowArgument(kBlock, "output_sizes", "is empty: a demultiplexer needs outputs");
  }
  for (size_t i = 0; i < output_sizes.size(); ++i) {
    const std::string name = "output_sizes[" + std::to_string(i) + "]";
    internal::CheckPositiveSize(kBlock, name.c_str(), output_sizes[i]);
  }
  return output_sizes;
}

// Where each piece starts in u, and (last) the size of u.
std::vector<int> Offsets(const std::vector<int>& sizes) {
  std::vector<int> offsets{0};
  for (int n : sizes) offsets.push_back(offsets.back() + n);
  return offsets;
}
}  // namespace

Demultiplexer::Demultiplexer(int size, int output_size) : Demultiplexer(Even(size, output_size)) {}

Demultiplexer::Demultiplexer(std::vector<int> output_sizes)
    : output_sizes_(Checked(std::move(output_sizes))),
      offsets_(Offsets(output_sizes_)),
      u_(DeclareVectorInputPort("u", offsets_.back())) {
  offsets_.pop_back();
  for (size_t i = 0; i < output_sizes_.size(); ++i) {
    const int offset = offsets_[i];
    const int n = output_sizes_[i];
    outputs_.push_back(
        DeclareVectorOutputPort("y" + std::to_string(i), n,
                                [this, offset, n](const Context& context, Eigen::VectorXd* y) {
                                  *y = EvalVectorInput(context, u_).segment(offset, n);
                                },
                                {DependencyTicket::input(u_)}));
  }
}

const OutputPortOf<Eigen::VectorXd>& Demultiplexer::get_output_port(int i) const {
  System::get_output_port(i);  // an index out of range throws, naming the block
  return outputs_[static_cast<size_t>(i)];
}

}  // namespace dac::systems
