#pragma once
/// Gain — multiplies its input by a constant matrix.
///
///   input:   u (vector[m])
///   output:  y (vector[n])
///
///   y = K u          K ∈ ℝ^{n×m}; the scalar form Gain(k, size) is K = k·I (n = m = size)
///                    direct feedthrough
///
/// Errors: an empty or non-finite K, or size < 1, throws std::invalid_argument naming it.

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class Gain final : public LeafSystem {
 public:
  /// y = k u for vectors of `size`.
  Gain(double k, int size);
  /// y = K u: input size K.cols(), output size K.rows().
  explicit Gain(const Eigen::MatrixXd& K);

  const InputPortOf<Eigen::VectorXd>& get_input_port() const { return u_; }
  const OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }
  const Eigen::MatrixXd& K() const { return K_; }

 private:
  void CalcOutput(const Context& context, Eigen::VectorXd* y) const;
  Eigen::MatrixXd K_;
  InputPortOf<Eigen::VectorXd> u_;
  OutputPortOf<Eigen::VectorXd> y_;
};

}  // namespace dac::systems
