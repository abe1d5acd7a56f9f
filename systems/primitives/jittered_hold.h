#pragma once
/// JitteredHold — a zero-order hold whose samples reach the output after a random delay: the
/// command link of a real-time robot interface, where the robot controller's clock is the master
/// (the KUKA KRC sends the measured state every cycle, and applies a command when it arrives). The
/// command is computed from the state at the tick t_k; computing and sending it takes a varying
/// time, so the robot starts applying it at t_k + d_k. Between the two the previous command stays
/// applied. (The other reading of "jitter", the controller sampling at jittered instants, does not
/// fit such a link: the KRC's cycle fixes the sampling instants, only the answer varies.)
///
///   input   u (vector[n])
///   output  y (vector[n])
///   state   discrete, one group of 2n + 2: [y, pending sample, release time, pending flag];
///           y initially `initial_value` (default 0)
///
///   sample   at t_k = offset + k·period: d_k = max_delay · U_k, U_k uniform in [0, 1) from
///            (seed, k); the sample u(t_k) becomes pending, released at t_k + d_k (at once when
///            d_k < 1e-9 period)
///   release  a witness (t − release time, rising through zero while a sample is pending) runs an
///            unrestricted update y⁺ = pending at t_k + d_k, located by the Simulator's root
///            finding (so the integrator restarts at the switch instead of stepping over it)
///   output   y: depends on the state only (no direct feedthrough, like ZeroOrderHold)
///
/// max_delay < period keeps the samples in order. d_k is a pure function of (seed, k)
/// (counter-based), so equal seeds give equal delays, and Delay(k) tells any tick's. With
/// max_delay = 0 the block is a ZeroOrderHold. Witnesses are located only where the diagram has
/// continuous state (the robot's); in a purely discrete diagram a pending sample is released at
/// the next tick at the latest, just before that tick's sample is taken.
///
/// Errors: std::invalid_argument naming the argument for period ≤ 0, offset < 0,
/// max_delay ∉ [0, period), an empty or non-finite initial value.

#include <cstdint>

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class JitteredHold final : public LeafSystem {
 public:
  /// A hold of a vector of `size`, starting at zero.
  JitteredHold(double period, int size, double max_delay, std::uint64_t seed, double offset = 0.0);
  /// A hold whose output is `initial_value` until the first release.
  JitteredHold(double period, const Eigen::VectorXd& initial_value, double max_delay,
               std::uint64_t seed, double offset = 0.0);

  const InputPortOf<Eigen::VectorXd>& get_input_port() const { return u_; }
  const OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }
  double period() const { return period_; }
  double offset() const { return offset_; }
  double max_delay() const { return max_delay_; }
  std::uint64_t seed() const { return seed_; }
  int size() const { return size_; }

  /// d_k, the delay of the sample taken at t_k (s, in [0, max_delay)).
  double Delay(std::int64_t k) const;

 private:
  void Sample(const Context& context, DiscreteValues* next) const;
  void Release(const Context& context, State* next) const;
  void CalcOutput(const Context& context, Eigen::VectorXd* y) const;

  double period_;
  double offset_;
  double max_delay_;
  std::uint64_t seed_;
  int size_;
  InputPortOf<Eigen::VectorXd> u_;
  OutputPortOf<Eigen::VectorXd> y_;
};

}  // namespace dac::systems
