#pragma once
/// BlendedMotionPredictor — a MotionPredictor whose output does not jump when a sample corrects
/// it. A tracker's frame moves the filter's estimate by its innovation (after lost frames by
/// millimetres); a field fed by that estimate would move the forbidden region by as much within
/// one control tick. Here each correction is faded in over blend_time instead: for
/// τ = t − t_u < blend_time after the update at t_u every channel (value, rates, variance and its
/// rates) is
///
///   y = w y_new + (1 − w) y_old,   y_old = y_u + ẏ_u τ + ½ a_u τ²,
///   ẏ = ẇ Δy + w ẏ_new + (1 − w) ẏ_old,   ÿ = ẅ Δy + 2 ẇ Δẏ + w ÿ_new + (1 − w) ÿ_old,
///
/// with Δy = y_new − y_old, y_u and ẏ_u the output as it was at t_u (so value and rate stay
/// continuous, also when samples come within a blend), a_u the old filter's own acceleration
/// (a constant-acceleration path stays exact; the output's, mid-blend, holds ẅ Δy, which
/// continued would drift by cm), and w the quintic smoothstep of τ / blend_time (w, ẇ, ẅ vanish
/// at both ends: the output is C²). The variance's old path only grows: V_old = V_u + max(V̇_u, 0)
/// τ. blend_time = 0 passes the filter through.
///
/// Pure math, no system: SurfaceMotionPredictor (a tracked body's 6 pose channels) and
/// CloudMotionPredictor (every point of a sampled cloud) keep one in their state. Nothing
/// allocates after construction (copies between equal-sized predictors do not either).
///
/// Errors: as MotionPredictor's, and std::invalid_argument for a blend_time < 0 or not finite.

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/constraints/motion_predictor.h"

namespace dac::constraints {

/// σ = √V and its time derivatives from V, V̇, V̈: σ̇ = V̇ / 2σ, σ̈ = (V̈ − 2σ̇²) / 2σ; (+inf, 0, 0)
/// for a non-finite V, zeros for V ≤ 0.
Eigen::Vector3d StandardDeviationWithRates(double variance, double variance_rate,
                                           double variance_acceleration);

class BlendedMotionPredictor {
 public:
  /// `owner` prefixes the blend_time error (e.g. "SurfaceMotionPredictor: options.").
  BlendedMotionPredictor(int channels, const MotionPredictorOptions& filter, double blend_time,
                         const char* owner = "BlendedMotionPredictor: ");

  /// Feeds sample z captured at t_capture, received at `now` (the blend starts there). Returns
  /// the filter's verdict; an accepted sample after the first starts a blend.
  SampleVerdict Update(double now, double t_capture, const Eigen::Ref<const Eigen::VectorXd>& z);

  /// Channel j's blended output at t (as MotionPredictor::Predict, which says the errors).
  void Predict(int channel, double t, ChannelPrediction* out) const;

  const MotionPredictor& filter() const { return filter_; }
  bool initialised() const { return filter_.initialised(); }
  double last_capture_time() const { return filter_.last_capture_time(); }
  int channels() const { return filter_.channels(); }
  double blend_time() const { return blend_time_; }
  /// When the current blend started (−inf before the second accepted sample).
  double blend_start() const { return blend_start_; }

 private:
  MotionPredictor filter_;
  double blend_time_;
  /// Each channel's output (value, rates, variance and its rates) when the last sample was
  /// accepted, with the old filter's own acceleration: the path the blend fades out.
  std::vector<ChannelPrediction> blend_from_;
  std::vector<ChannelPrediction> scratch_;  // the next blend's start, kept if the sample is used
  double blend_start_ = -std::numeric_limits<double>::infinity();
};

}  // namespace dac::constraints
