#pragma once
/// SampledCloudSensor — a range sensor / camera observing a surface: the unknown-motion case of
/// the paper (Petersen & Rodriguez y Baena, §III.A and §IV.A: the surface is only known from
/// samples, 40 Hz in the simulations), with the imperfections a real sensor adds.
///
///   input:   cloud (PointCloud: the true surface)
///   outputs: cloud (PointCloud: the last released sample, positions only,
///                   timestamp = its sample time)
///            age (vector[1]: t − timestamp of the held sample; +inf before the
///                 first sample is released) — for a safety layer to detect stale clouds
///   state:   abstract 0: SampledCloudSensorState (held sample, queue of samples in flight,
///            RNG state, counters)
///
///   sampling  at t_k = offset + k / rate (periodic unrestricted update): with probability
///             frame_dropout the frame is lost (nothing queued); otherwise each point is kept
///             with probability 1 − point_dropout and measured as x̃ᵢ = xᵢ(t_k) + σ εᵢ,
///             εᵢ ~ N(0, I₃); velocities and accelerations are not measured; timestamp = t_k.
///   latency   a sample taken at t_k is released (becomes the output) at t_k + latency: the
///             queue is drained by a second periodic update at offset + latency + k / rate (or
///             at once when latency = 0).
///   RNG       xoshiro256** seeded from `seed` by splitmix64, Box–Muller normals; its state lives
///             in the context (abstract state), so equal seeds give identical outputs and the
///             system itself stays immutable.
///   Prerequisites: cloud on the abstract state only (it changes at the release events only,
///   so a MetaballField downstream rebuilds at the sensor rate); age on the state and time.
///
/// Errors (std::invalid_argument naming the option and its value): rate ≤ 0, offset < 0,
/// latency < 0, noise_sigma < 0, a probability ∉ [0, 1], or any of them non-finite.

#include <array>
#include <cstdint>
#include <deque>

#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/option_fields.h"

namespace dac::constraints {

struct SampledCloudSensorOptions {
  double rate = 40.0;          ///< samples per second (Hz)
  double offset = 0.0;         ///< time of the first sample (s)
  double latency = 0.0;        ///< delay from sampling to output (s)
  double noise_sigma = 0.0;    ///< σ of the Gaussian noise on each coordinate (m)
  double point_dropout = 0.0;  ///< probability that a point is missing from a sample
  double frame_dropout = 0.0;  ///< probability that a whole sample is lost
  std::uint64_t seed = 0;
};

/// The fields of SampledCloudSensorOptions and their ranges (systems/framework/option_fields.h).
template <class V>
void VisitFields(V& v, SampledCloudSensorOptions& o) {
  using systems::Limits;
  v.Number("rate", o.rate, Limits::Positive());
  v.Number("offset", o.offset, Limits::NonNegative());
  v.Number("latency", o.latency, Limits::NonNegative());
  v.Number("noise_sigma", o.noise_sigma, Limits::NonNegative());
  v.Number("point_dropout", o.point_dropout, Limits::Closed(0.0, 1.0));
  v.Number("frame_dropout", o.frame_dropout, Limits::Closed(0.0, 1.0));
  v.Integer("seed", o.seed);
}

/// The sensor's abstract state (public so tests and loggers can inspect it).
struct SampledCloudSensorState {
  PointCloud held;                     ///< the current output
  bool has_sample = false;             ///< a sample has been released
  std::deque<PointCloud> queue;        ///< taken, not yet released (oldest first)
  std::array<std::uint64_t, 4> rng{};  ///< xoshiro256** state
  std::int64_t samples_taken = 0;
  std::int64_t frames_dropped = 0;
  std::int64_t points_dropped = 0;
};

class SampledCloudSensor final : public systems::LeafSystem {
 public:
  explicit SampledCloudSensor(const SampledCloudSensorOptions& options = {});

  const systems::InputPortOf<PointCloud>& get_cloud_input_port() const { return cloud_; }
  const systems::OutputPortOf<PointCloud>& get_cloud_output_port() const { return cloud_output_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_age_output_port() const { return age_output_; }

  const SampledCloudSensorOptions& options() const { return options_; }
  double period() const { return 1.0 / options_.rate; }

  /// This sensor's state in `context` (its own context).
  const SampledCloudSensorState& GetState(const systems::Context& context) const;
  /// Re-seeds the RNG in `context` (this sensor's context or a root context containing it).
  void SetSeed(systems::Context* context, std::uint64_t seed) const;

 private:
  void Sample(const systems::Context& context, systems::State* next) const;
  void Release(const systems::Context& context, systems::State* next) const;
  void CalcCloud(const systems::Context& context, PointCloud* out) const;
  void CalcAge(const systems::Context& context, Eigen::VectorXd* age) const;

  SampledCloudSensorOptions options_;
  systems::InputPortOf<PointCloud> cloud_;
  systems::OutputPortOf<PointCloud> cloud_output_;
  systems::OutputPortOf<Eigen::VectorXd> age_output_;
};

}  // namespace dac::constraints
