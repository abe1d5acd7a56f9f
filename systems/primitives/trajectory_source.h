#pragma once
/// TrajectorySource — a vector trajectory through knots (t_i, x_i), with its first two time
/// derivatives (for feed-forward terms).
///
///   inputs:  none
///   outputs: y     (vector[n])   x(t)
///            ydot  (vector[n])   ẋ(t)
///            yddot (vector[n])   ẍ(t)
///
///   piecewise linear: x(t) = x_i + (t − t_i)(x_{i+1} − x_i)/h_i,  ẍ = 0,  h_i = t_{i+1} − t_i
///   cubic spline:     C² cubic through every knot, with moments M_i = ẍ(t_i) from
///       h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} = 6(Δ_i − Δ_{i−1}),
///       Δ_i = (x_{i+1} − x_i)/h_i, and the end conditions
///         natural: M_0 = M_N = 0
///         clamped: ẋ(t_0) = v_0, ẋ(t_N) = v_N  (2h_0 M_0 + h_0 M_1 = 6(Δ_0 − v_0), and
///                  h_{N−1} M_{N−1} + 2h_{N−1} M_N = 6(v_N − Δ_{N−1}))
///   outside [t_0, t_N]: x holds its end value, ẋ = ẍ = 0.
///   On a knot the segment to its right is used (for the linear case's ẋ); at t_N the last one.
///   Every output depends on time only; evaluation allocates nothing.
///
/// Knots: `times` (N+1 ≥ 2 strictly increasing finite values) and `values` (n × (N+1), column i
/// is x_i). Errors: fewer than 2 knots, times not strictly increasing or non-finite, a column
/// count that differs from the number of times, non-finite values or end velocities of the
/// wrong size throw std::invalid_argument naming the argument (and the index at fault).

#include <vector>

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

enum class TrajectoryInterpolation {
  kPiecewiseLinear,
  kCubicNatural,  ///< ẍ = 0 at both ends
  kCubicClamped,  ///< ẋ given at both ends (zero with the three-argument constructor)
};

class TrajectorySource final : public LeafSystem {
 public:
  /// Linear, natural cubic, or clamped cubic with zero end velocities.
  TrajectorySource(std::vector<double> times, Eigen::MatrixXd values,
                   TrajectoryInterpolation interpolation);
  /// Clamped cubic with end velocities ẋ(t_0) = initial_velocity, ẋ(t_N) = final_velocity.
  TrajectorySource(std::vector<double> times, Eigen::MatrixXd values,
                   const Eigen::VectorXd& initial_velocity, const Eigen::VectorXd& final_velocity);

  int size() const { return static_cast<int>(values_.rows()); }
  int num_knots() const { return static_cast<int>(times_.size()); }
  double start_time() const { return times_.front(); }
  double end_time() const { return times_.back(); }
  TrajectoryInterpolation interpolation() const { return interpolation_; }
  const std::vector<double>& times() const { return times_; }
  const Eigen::MatrixXd& values() const { return values_; }

  /// The `order`-th time derivative (0, 1 or 2) at time t, written into `out` (resized if its
  /// size differs, which it does not in the ports' calls).
  void EvalDerivative(double t, int order, Eigen::VectorXd* out) const;
  /// x(t), allocating: for tests and set-up code.
  Eigen::VectorXd value(double t) const;

  const OutputPortOf<Eigen::VectorXd>& get_value_output_port() const { return outputs_[0]; }
  const OutputPortOf<Eigen::VectorXd>& get_first_derivative_output_port() const {
    return outputs_[1];
  }
  const OutputPortOf<Eigen::VectorXd>& get_second_derivative_output_port() const {
    return outputs_[2];
  }

 private:
  void Validate(const Eigen::VectorXd* initial_velocity, const Eigen::VectorXd* final_velocity);
  void ComputeMoments(const Eigen::VectorXd& initial_velocity,
                      const Eigen::VectorXd& final_velocity);
  void DeclarePorts();

  std::vector<double> times_;
  Eigen::MatrixXd values_;
  TrajectoryInterpolation interpolation_;
  Eigen::MatrixXd moments_;  ///< n × (N+1): ẍ at each knot (cubic only)
  std::vector<OutputPortOf<Eigen::VectorXd>> outputs_;  ///< x, ẋ, ẍ: DeclarePorts()
};

}  // namespace dac::systems
