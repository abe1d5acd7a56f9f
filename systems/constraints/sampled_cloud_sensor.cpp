#include "dac/systems/constraints/sampled_cloud_sensor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace dac::constraints {

using systems::Context;
using systems::DependencyTicket;
using systems::State;

namespace {

SampledCloudSensorOptions Validated(const SampledCloudSensorOptions& o) {
  return systems::CheckOptionFields("SampledCloudSensor", o);  // the ranges of VisitFields
}

// --- xoshiro256** (Blackman & Vigna), seeded by splitmix64 --------------------------------------
std::uint64_t SplitMix64(std::uint64_t* x) {
  std::uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::array<std::uint64_t, 4> Seeded(std::uint64_t seed) {
  std::array<std::uint64_t, 4> s{};
  for (auto& w : s) w = SplitMix64(&seed);
  return s;
}

std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

std::uint64_t Next(std::array<std::uint64_t, 4>& s) {
  const std::uint64_t result = Rotl(s[1] * 5, 7) * 9;
  const std::uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = Rotl(s[3], 45);
  return result;
}

// Uniform in [0, 1).
double Uniform(std::array<std::uint64_t, 4>& s) {
  return static_cast<double>(Next(s) >> 11) * 0x1.0p-53;
}

// Two independent standard normals (Box–Muller).
std::pair<double, double> Normals(std::array<std::uint64_t, 4>& s) {
  const double u1 = 1.0 - Uniform(s);  // (0, 1]
  const double u2 = Uniform(s);
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double phi = 2.0 * std::numbers::pi * u2;
  return {r * std::cos(phi), r * std::sin(phi)};
}

// The first of Normals' two, without its sine (the same number: glibc's cos and sincos agree bit
// for bit; a fifth cheaper per point of the 40 Hz cloud).
double Normal(std::array<std::uint64_t, 4>& s) {
  const double u1 = 1.0 - Uniform(s);
  const double u2 = Uniform(s);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace

SampledCloudSensor::SampledCloudSensor(const SampledCloudSensorOptions& options)
    : options_(Validated(options)),
      cloud_(DeclareAbstractInputPort<PointCloud>("cloud", PointCloud())),
      cloud_output_(DeclareAbstractOutputPort<PointCloud>(
          "cloud", PointCloud(), &SampledCloudSensor::CalcCloud, {DependencyTicket::xa()})),
      age_output_(DeclareVectorOutputPort("age", 1, &SampledCloudSensor::CalcAge,
                                          {DependencyTicket::time(), DependencyTicket::xa()})) {
  SampledCloudSensorState initial;
  initial.rng = Seeded(options_.seed);
  DeclareAbstractState<SampledCloudSensorState>(initial);
  const double period = 1.0 / options_.rate;
  DeclarePeriodicUnrestrictedUpdateEvent(
      period, options_.offset,
      [this](const Context& context, State* next) { Sample(context, next); });
  if (options_.latency > 0.0) {
    DeclarePeriodicUnrestrictedUpdateEvent(
        period, options_.offset + options_.latency,
        [this](const Context& context, State* next) { Release(context, next); });
  }
}

void SampledCloudSensor::Sample(const Context& context, State* next) const {
  // `next` may already hold this instant's release (same-time events compose on `next`).
  SampledCloudSensorState& s = next->get_mutable_abstract_state<SampledCloudSensorState>(0);
  const double t = context.get_time();
  ++s.samples_taken;
  if (options_.frame_dropout > 0.0 && Uniform(s.rng) < options_.frame_dropout) {
    ++s.frames_dropped;
  } else {
    const PointCloud& truth = cloud_.Eval(context);
    const Eigen::Index n = truth.positions().cols();
    Eigen::Matrix3Xd measured(3, n);
    Eigen::Index kept = 0;
    const double sigma = options_.noise_sigma;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (options_.point_dropout > 0.0 && Uniform(s.rng) < options_.point_dropout) {
        ++s.points_dropped;
        continue;
      }
      measured.col(kept) = truth.positions().col(i);
      if (sigma > 0.0) {
        const auto [e0, e1] = Normals(s.rng);
        const double e2 = Normal(s.rng);
        measured.col(kept) += sigma * Eigen::Vector3d(e0, e1, e2);  // x̃ᵢ = xᵢ + σ εᵢ
      }
      ++kept;
    }
    measured.conservativeResize(3, kept);
    PointCloud sample(std::move(measured));  // positions only: motion is not measured
    sample.set_timestamp(t);
    sample.set_frame(truth.frame());
    s.queue.push_back(std::move(sample));
  }
  if (options_.latency == 0.0) Release(context, next);
}

void SampledCloudSensor::Release(const Context& context, State* next) const {
  SampledCloudSensorState& s = next->get_mutable_abstract_state<SampledCloudSensorState>(0);
  const double t = context.get_time();
  const double tolerance = 1e-9 * std::max(1.0, std::abs(t));
  while (!s.queue.empty() && s.queue.front().timestamp() + options_.latency <= t + tolerance) {
    s.held = std::move(s.queue.front());
    s.queue.pop_front();
    s.has_sample = true;
  }
}

void SampledCloudSensor::CalcCloud(const Context& context, PointCloud* out) const {
  *out = context.get_abstract_state<SampledCloudSensorState>(0).held;
}

void SampledCloudSensor::CalcAge(const Context& context, Eigen::VectorXd* age) const {
  const auto& s = context.get_abstract_state<SampledCloudSensorState>(0);
  (*age)[0] = s.has_sample ? context.get_time() - s.held.timestamp()
                           : std::numeric_limits<double>::infinity();
}

const SampledCloudSensorState& SampledCloudSensor::GetState(const Context& context) const {
  return context.get_abstract_state<SampledCloudSensorState>(0);
}

void SampledCloudSensor::SetSeed(Context* context, std::uint64_t seed) const {
  GetMyMutableContextFromRoot(context).get_mutable_abstract_state<SampledCloudSensorState>(0).rng =
      Seeded(seed);
}

}  // namespace dac::constraints
