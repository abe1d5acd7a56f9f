#pragma once
/// Adder — the sum of N vector inputs of the same size.
///
///   inputs:  u0 … u{N-1} (vector[n])             get_input_port(i) is u_i
///   output:  sum (vector[n])
///
///   sum = Σ_i u_i    direct feedthrough from every input
///
/// Errors: num_inputs < 1 or size < 1 throws std::invalid_argument naming it.

#include <vector>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class Adder final : public LeafSystem {
 public:
  Adder(int num_inputs, int size);

  /// u_i; an index out of range throws std::out_of_range naming the block.
  const InputPortOf<Eigen::VectorXd>& get_input_port(int i) const;
  const OutputPortOf<Eigen::VectorXd>& get_output_port() const { return sum_; }
  int size() const { return size_; }

 private:
  void CalcSum(const Context& context, Eigen::VectorXd* sum) const;
  std::vector<InputPortOf<Eigen::VectorXd>> DeclareInputs(int num_inputs);
  int size_;
  std::vector<InputPortOf<Eigen::VectorXd>> inputs_;
  OutputPortOf<Eigen::VectorXd> sum_;
};

}  // namespace dac::systems
