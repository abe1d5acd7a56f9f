#pragma once
/// PassThrough — copies its vector input to its output (a named junction in a diagram).
///
///   input:   u (vector[n])
///   output:  y (vector[n])
///
///   y = u            direct feedthrough
///
/// For an abstract value see AbstractPassThrough<T>.

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class PassThrough final : public LeafSystem {
 public:
  explicit PassThrough(int size);

  const InputPortOf<Eigen::VectorXd>& get_input_port() const { return u_; }
  const OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }
  int size() const { return size_; }

 private:
  void CalcOutput(const Context& context, Eigen::VectorXd* y) const;
  int size_;
  InputPortOf<Eigen::VectorXd> u_;
  OutputPortOf<Eigen::VectorXd> y_;
};

}  // namespace dac::systems
