#include "dac/systems/constraints/blended_motion_predictor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dac::constraints {

namespace {

double ValidatedBlendTime(double blend_time, const char* owner) {
  if (!(std::isfinite(blend_time) && blend_time >= 0.0)) {
    std::ostringstream msg;
    msg << owner << "blend_time = " << blend_time << " must be finite and >= 0";
    throw std::invalid_argument(msg.str());
  }
  return blend_time;
}

// The quintic smoothstep w(s) = 10s³ − 15s⁴ + 6s⁵ on [0, 1] and its first two derivatives in t
// (s = τ / T): w(0) = 0, w(1) = 1, ẇ and ẅ zero at both ends (C²).
Eigen::Vector3d Smoothstep(double tau, double duration) {
  if (!(tau < duration)) return {1.0, 0.0, 0.0};
  const double x = std::max(tau, 0.0) / duration;
  const double x2 = x * x;
  return {x2 * x * (10.0 - 15.0 * x + 6.0 * x2), 30.0 * x2 * (1.0 - x) * (1.0 - x) / duration,
          60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (duration * duration)};
}

}  // namespace

Eigen::Vector3d StandardDeviationWithRates(double v, double vdot, double vddot) {
  if (!std::isfinite(v)) return {std::numeric_limits<double>::infinity(), 0.0, 0.0};
  const double s = std::sqrt(std::max(v, 0.0));
  if (!(s > 0.0)) return {0.0, 0.0, 0.0};
  const double sdot = vdot / (2.0 * s);
  return {s, sdot, (vddot - 2.0 * sdot * sdot) / (2.0 * s)};
}

BlendedMotionPredictor::BlendedMotionPredictor(int channels, const MotionPredictorOptions& filter,
                                               double blend_time, const char* owner)
    : filter_(channels, filter),
      blend_time_(ValidatedBlendTime(blend_time, owner)),
      blend_from_(static_cast<std::size_t>(channels)),
      scratch_(static_cast<std::size_t>(channels)) {}

SampleVerdict BlendedMotionPredictor::Update(double now, double t_capture,
                                             const Eigen::Ref<const Eigen::VectorXd>& z) {
  const bool was_initialised = filter_.initialised();
  // The output now, which the correction will fade out; its acceleration the model's own.
  if (was_initialised) {
    for (int j = 0; j < channels(); ++j) {
      ChannelPrediction& n = scratch_[static_cast<std::size_t>(j)];
      Predict(j, now, &n);
      ChannelPrediction raw;
      filter_.Predict(j, now, &raw);
      n.acceleration = raw.acceleration;
    }
  }
  const SampleVerdict verdict = filter_.Update(t_capture, z);
  if (verdict == SampleVerdict::kAccepted && was_initialised) {
    blend_from_.swap(scratch_);
    blend_start_ = now;
  }
  return verdict;
}

void BlendedMotionPredictor::Predict(int channel, double t, ChannelPrediction* out) const {
  filter_.Predict(channel, t, out);
  const double tau = t - blend_start_;
  if (!(blend_time_ > 0.0) || !(tau < blend_time_)) return;
  const Eigen::Vector3d w = Smoothstep(tau, blend_time_);
  const ChannelPrediction& b = blend_from_[static_cast<std::size_t>(channel)];
  const auto mix = [&](double y_old, double r_old, double a_old, double& value, double& rate,
                       double& accel) {
    const double dy = value - y_old, dr = rate - r_old;
    accel = w[2] * dy + 2.0 * w[1] * dr + w[0] * accel + (1.0 - w[0]) * a_old;
    rate = w[1] * dy + w[0] * rate + (1.0 - w[0]) * r_old;
    value = w[0] * value + (1.0 - w[0]) * y_old;
  };
  mix(b.value + b.rate * tau + 0.5 * b.acceleration * tau * tau, b.rate + b.acceleration * tau,
      b.acceleration, out->value, out->rate, out->acceleration);
  const double v_rate = std::max(b.variance_rate, 0.0);
  mix(b.variance + v_rate * tau, v_rate, 0.0, out->variance, out->variance_rate,
      out->variance_acceleration);
}

}  // namespace dac::constraints
