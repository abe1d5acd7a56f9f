#pragma once
/// Multiplexer — stacks vector inputs into one vector.
///
///   inputs:  u0 … u{k-1} (vector[n_i])           get_input_port(i) is u_i
///   output:  y (vector[Σ n_i])
///
///   y = [u0; u1; …; u{k-1}]                      direct feedthrough from every input
///
/// Errors: no inputs or an input size < 1 throws std::invalid_argument naming 'input_sizes[i]'.

#include <vector>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class Multiplexer final : public LeafSystem {
 public:
  /// One input per entry of `input_sizes`, of that size.
  explicit Multiplexer(std::vector<int> input_sizes);
  /// `num_scalar_inputs` inputs of size 1.
  explicit Multiplexer(int num_scalar_inputs);

  /// u_i; an index out of range throws std::out_of_range naming the block.
  const InputPortOf<Eigen::VectorXd>& get_input_port(int i) const;
  const OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }
  const std::vector<int>& input_sizes() const { return input_sizes_; }
  /// Where input i starts in y.
  int input_offset(int i) const { return offsets_.at(static_cast<size_t>(i)); }

 private:
  void CalcOutput(const Context& context, Eigen::VectorXd* y) const;
  std::vector<InputPortOf<Eigen::VectorXd>> DeclareInputs();
  std::vector<int> input_sizes_;
  std::vector<int> offsets_;
  std::vector<InputPortOf<Eigen::VectorXd>> inputs_;
  OutputPortOf<Eigen::VectorXd> y_;
};

}  // namespace dac::systems
