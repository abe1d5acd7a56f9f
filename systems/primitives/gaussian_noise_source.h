#pragma once
/// GaussianNoiseSource — a vector of independent Gaussian samples, drawn afresh every period and
/// held in between (zero-order held white noise, e.g. the torque disturbance of a robot's
/// drives over each control period).
///
///   output  y (vector[n])
///   state   x (discrete, vector[n]): the current sample, initially sample 0
///
///   update  x⁺ = σ ⊙ ε_k   at t_k = offset + k·period, k = 0, 1, …, ε_k ~ N(0, I_n)
///   output  y = x          (state only: constant between updates)
///
/// ε_k is a pure function of (seed, k) (counter-based: splitmix64 of the counter, Box–Muller),
/// so equal seeds give equal outputs, whatever else runs, and Sample(k) tells any tick's value.
///
/// Errors: std::invalid_argument naming the argument for an empty σ, a negative or non-finite
/// entry of σ, period ≤ 0 or offset < 0.

#include <cstdint>

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class GaussianNoiseSource final : public LeafSystem {
 public:
  /// σ per entry (its size is the output's), the update period and offset, and the seed.
  GaussianNoiseSource(const Eigen::VectorXd& sigma, double period, std::uint64_t seed,
                      double offset = 0.0);

  const OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }
  const Eigen::VectorXd& sigma() const { return sigma_; }
  double period() const { return period_; }
  double offset() const { return offset_; }
  std::uint64_t seed() const { return seed_; }
  int size() const { return static_cast<int>(sigma_.size()); }

  /// σ ⊙ ε_k: the output from t_k to t_{k+1}.
  Eigen::VectorXd Sample(std::int64_t k) const;

 private:
  void SampleInto(std::int64_t k, Eigen::VectorXd* x) const;  ///< x sized; Sample(k) in place
  void CalcOutput(const Context& context, Eigen::VectorXd* y) const;

  Eigen::VectorXd sigma_;
  double period_;
  double offset_;
  std::uint64_t seed_;
  OutputPortOf<Eigen::VectorXd> y_;
};

}  // namespace dac::systems
