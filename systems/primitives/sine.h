#pragma once
/// Sine — a sinusoid per element, with its first two time derivatives (for trajectories).
///
///   inputs:  none
///   outputs: y     (vector[n])
///            ydot  (vector[n])
///            yddot (vector[n])
///
///   y_i  = a_i sin(ω_i t + φ_i) + b_i
///   ẏ_i  = a_i ω_i cos(ω_i t + φ_i)
///   ÿ_i  = −a_i ω_i² sin(ω_i t + φ_i)
///
///   a amplitude, ω angular frequency in rad/s (2π·f for f in Hz), φ phase in rad, b bias.
///   Every output depends on time only.
///
/// Errors: size < 1, vectors of different sizes or a non-finite entry throws
/// std::invalid_argument naming the argument.

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class Sine final : public LeafSystem {
 public:
  /// The same sinusoid on each of `size` elements.
  Sine(double amplitude, double frequency, double phase, int size, double bias = 0.0);
  /// One sinusoid per element; an empty `biases` means zero bias.
  Sine(const Eigen::VectorXd& amplitudes, const Eigen::VectorXd& frequencies,
       const Eigen::VectorXd& phases, const Eigen::VectorXd& biases = Eigen::VectorXd());

  int size() const { return static_cast<int>(amplitudes_.size()); }
  const Eigen::VectorXd& amplitudes() const { return amplitudes_; }
  const Eigen::VectorXd& frequencies() const { return frequencies_; }
  const Eigen::VectorXd& phases() const { return phases_; }
  const Eigen::VectorXd& biases() const { return biases_; }

  const OutputPortOf<Eigen::VectorXd>& get_value_output_port() const { return y_; }
  const OutputPortOf<Eigen::VectorXd>& get_first_derivative_output_port() const { return ydot_; }
  const OutputPortOf<Eigen::VectorXd>& get_second_derivative_output_port() const { return yddot_; }

 private:
  int ValidatedSize() const;
  void CalcValue(const Context& context, Eigen::VectorXd* y) const;
  void CalcFirstDerivative(const Context& context, Eigen::VectorXd* ydot) const;
  void CalcSecondDerivative(const Context& context, Eigen::VectorXd* yddot) const;

  Eigen::VectorXd amplitudes_;
  Eigen::VectorXd frequencies_;
  Eigen::VectorXd phases_;
  Eigen::VectorXd biases_;
  OutputPortOf<Eigen::VectorXd> y_;
  OutputPortOf<Eigen::VectorXd> ydot_;
  OutputPortOf<Eigen::VectorXd> yddot_;
};

}  // namespace dac::systems
