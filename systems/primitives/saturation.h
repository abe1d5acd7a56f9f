#pragma once
/// Saturation — clamps each element of its input between constant limits.
///
///   input:   u (vector[n])
///   output:  y (vector[n])
///
///   y_i = min(max(u_i, lo_i), hi_i)              direct feedthrough; a NaN u_i gives NaN y_i
///
/// Limits may be ±∞ (no limit on that side). Errors: different sizes, a NaN limit, or
/// lo_i > hi_i throws std::invalid_argument naming 'min'/'max' and the index.

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class Saturation final : public LeafSystem {
 public:
  Saturation(const Eigen::VectorXd& min, const Eigen::VectorXd& max);
  /// The same limits on every element of a vector of `size`.
  Saturation(double min, double max, int size);

  const InputPortOf<Eigen::VectorXd>& get_input_port() const { return u_; }
  const OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }
  const Eigen::VectorXd& min() const { return min_; }
  const Eigen::VectorXd& max() const { return max_; }

 private:
  void CalcOutput(const Context& context, Eigen::VectorXd* y) const;
  Eigen::VectorXd min_;
  Eigen::VectorXd max_;
  InputPortOf<Eigen::VectorXd> u_;
  OutputPortOf<Eigen::VectorXd> y_;
};

}  // namespace dac::systems
