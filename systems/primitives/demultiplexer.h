#pragma once
/// Demultiplexer — splits one vector into consecutive pieces.
///
///   input:   u (vector[Σ n_i])
///   outputs: y0 … y{k-1} (vector[n_i])           get_output_port(i) is y_i
///
///   y_i = u[o_i : o_i + n_i],  o_i = Σ_{j<i} n_j  direct feedthrough to every output
///
/// Errors: no outputs, an output size < 1, or a size not divisible by output_size throws
/// std::invalid_argument naming the argument.

#include <vector>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class Demultiplexer final : public LeafSystem {
 public:
  /// One output per entry of `output_sizes`, of that size.
  explicit Demultiplexer(std::vector<int> output_sizes);
  /// size / output_size outputs of `output_size` each.
  Demultiplexer(int size, int output_size);

  const InputPortOf<Eigen::VectorXd>& get_input_port() const { return u_; }
  /// y_i; an index out of range throws std::out_of_range naming the block.
  const OutputPortOf<Eigen::VectorXd>& get_output_port(int i) const;
  const std::vector<int>& output_sizes() const { return output_sizes_; }
  /// Where output i starts in u.
  int output_offset(int i) const { return offsets_.at(static_cast<size_t>(i)); }

 private:
  std::vector<int> output_sizes_;
  std::vector<int> offsets_;
  InputPortOf<Eigen::VectorXd> u_;
  std::vector<OutputPortOf<Eigen::VectorXd>> outputs_;
};

}  // namespace dac::systems
