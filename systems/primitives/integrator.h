#pragma once
/// Integrator — a continuous-time integrator of a vector input.
///
///   input:   u (vector[n])
///   output:  y (vector[n])
///   state:   x (continuous, vector[n]), initially `initial_value` (default 0)
///
///   ẋ = u
///   y = x            depends on the state only: no direct feedthrough
///
/// Errors: size < 1 or a non-finite initial value throws std::invalid_argument naming it.

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class Integrator final : public LeafSystem {
 public:
  explicit Integrator(int size);
  explicit Integrator(const Eigen::VectorXd& initial_value);

  const InputPortOf<Eigen::VectorXd>& get_input_port() const { return u_; }
  const OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }
  int size() const { return size_; }

  /// Sets x in `context` (this integrator's context, or a root context containing it).
  void set_integral_value(Context* context, const Eigen::VectorXd& value) const;

 protected:
  void DoCalcTimeDerivatives(const Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const final;

 private:
  void CalcOutput(const Context& context, Eigen::VectorXd* y) const;
  int size_;
  InputPortOf<Eigen::VectorXd> u_;
  OutputPortOf<Eigen::VectorXd> y_;
};

}  // namespace dac::systems
