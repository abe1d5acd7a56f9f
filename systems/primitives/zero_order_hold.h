#pragma once
/// ZeroOrderHold — samples a vector input periodically and holds it between samples.
///
///   input:   u (vector[n])
///   output:  y (vector[n])
///   state:   x (discrete, vector[n]), initially `initial_value` (default 0)
///
///   update:  x⁺ = u(t_k)     at t_k = offset + k·period, k = 0, 1, …
///   output:  y = x           depends on the state only: no direct feedthrough, so a hold
///                            breaks an algebraic loop
///
/// At a sample time the update runs before publishes (a logger at t_k sees u(t_k)).
/// For abstract values see AbstractZeroOrderHold<T>.
///
/// Errors: period ≤ 0 or non-finite, offset < 0, size < 1 or a non-finite initial value throws
/// std::invalid_argument naming the argument.

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class ZeroOrderHold final : public LeafSystem {
 public:
  /// A hold of a vector of `size`, starting at zero.
  ZeroOrderHold(double period, int size, double offset = 0.0);
  /// A hold whose output is `initial_value` until the first sample.
  ZeroOrderHold(double period, const Eigen::VectorXd& initial_value, double offset = 0.0);

  const InputPortOf<Eigen::VectorXd>& get_input_port() const { return u_; }
  const OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }
  double period() const { return period_; }
  double offset() const { return offset_; }
  int size() const { return size_; }

  /// Sets the held value in `context` (this hold's context, or a root context containing it).
  void set_held_value(Context* context, const Eigen::VectorXd& value) const;

 private:
  void CalcOutput(const Context& context, Eigen::VectorXd* y) const;
  double period_;
  double offset_;
  int size_;
  InputPortOf<Eigen::VectorXd> u_;
  OutputPortOf<Eigen::VectorXd> y_;
};

}  // namespace dac::systems
