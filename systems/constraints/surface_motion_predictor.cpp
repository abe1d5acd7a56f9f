#include "dac/systems/constraints/surface_motion_predictor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/LU>

#include "dac/systems/constraints/internal/cross_matrix.h"

namespace dac::constraints {

using systems::Context;
using systems::DependencyTicket;
using systems::State;

namespace {

using internal::CrossMatrix;

constexpr int kChannels = 6;  // c (3), 2ρa (3)

const SurfaceMotionPredictorOptions& Validated(const SurfaceMotionPredictorOptions& o) {
  const auto bad = [](const char* name, double value, const char* rule) {
    std::ostringstream msg;
    msg << "SurfaceMotionPredictor: options." << name << " = " << value << " " << rule;
    throw std::invalid_argument(msg.str());
  };
  if (!(std::isfinite(o.update_period) && o.update_period > 0.0)) {
    bad("update_period", o.update_period, "must be finite and > 0");
  }
  if (!(std::isfinite(o.max_future) && o.max_future >= 0.0)) {
    bad("max_future", o.max_future, "must be finite and >= 0");
  }
  if (!(std::isfinite(o.blend_time) && o.blend_time >= 0.0)) {
    bad("blend_time", o.blend_time, "must be finite and >= 0");
  }
  return o;
}

double TemplateRadius(const Eigen::Matrix3Xd& centred) {
  double r2 = 0.0;
  for (Eigen::Index i = 0; i < centred.cols(); ++i) r2 = std::max(r2, centred.col(i).squaredNorm());
  // A template of one point (or all at the centroid) has no rotational extent; 1 mm keeps the
  // rotation channels' scale finite.
  return std::max(std::sqrt(r2), 1e-3);
}

// s = √V and its time derivatives from V, V̇, V̈: ṡ = V̇ / 2s, s̈ = (V̈ − 2ṡ²) / 2s.
Eigen::Vector3d SqrtWithRates(double v, double vdot, double vddot) {
  if (!std::isfinite(v)) return {std::numeric_limits<double>::infinity(), 0.0, 0.0};
  const double s = std::sqrt(std::max(v, 0.0));
  if (!(s > 0.0)) return {0.0, 0.0, 0.0};
  const double sdot = vdot / (2.0 * s);
  return {s, sdot, (vddot - 2.0 * sdot * sdot) / (2.0 * s)};
}

}  // namespace

SurfaceMotionPredictor::SurfaceMotionPredictor(PointCloud template_cloud,
                                               Eigen::Matrix3Xd reference,
                                               const SurfaceMotionPredictorOptions& options)
    : fit_(std::move(reference), "SurfaceMotionPredictor"),
      template_centred_(
          Eigen::Matrix3Xd(template_cloud.positions().colwise() - fit_.reference_centroid())),
      radius_(TemplateRadius(template_centred_.positions())),
      options_(Validated(options)),
      measured_(DeclareAbstractInputPort<PointCloud>("measured", PointCloud())),
      prediction_cache_(DeclarePredictionCache()),
      template_output_(DeclareAbstractOutputPort<PointCloud>(
          "template", template_centred_,
          [this](const Context&, PointCloud* out) { *out = template_centred_; },
          {DependencyTicket::nothing()})),
      frame_motion_output_(DeclareAbstractOutputPort<FrameMotion>(
          "frame_motion", FrameMotion{},
          [this](const Context& context, FrameMotion* out) {
            *out = EvalCache<Prediction>(context, prediction_cache_).motion;
          },
          {DependencyTicket::cache_entry(prediction_cache_)})),
      uncertainty_output_(DeclareVectorOutputPort(
          "uncertainty", 3,
          [this](const Context& context, Eigen::VectorXd* out) {
            *out = EvalCache<Prediction>(context, prediction_cache_).uncertainty;
          },
          {DependencyTicket::cache_entry(prediction_cache_)})),
      status_output_(DeclareVectorOutputPort("status", kStatusSize,
                                             &SurfaceMotionPredictor::CalcStatus,
                                             {DependencyTicket::cache_entry(prediction_cache_),
                                              DependencyTicket::xa(), DependencyTicket::time()})) {
  template_centred_.set_frame(template_cloud.frame());
}

int SurfaceMotionPredictor::DeclarePredictionCache() {
  DeclareAbstractState<SurfaceMotionPredictorState>(
      SurfaceMotionPredictorState{.filter = MotionPredictor(kChannels, options_.filter)});
  DeclarePeriodicUnrestrictedUpdateEvent(
      options_.update_period, 0.0,
      [this](const Context& context, State* next) { Update(context, next); });
  return DeclareCacheEntry<Prediction>(
      "prediction", Prediction{},
      [this](const Context& context, Prediction* out) { CalcPrediction(context, out); },
      {DependencyTicket::xa(), DependencyTicket::time()});
}

const SurfaceMotionPredictorState& SurfaceMotionPredictor::GetState(const Context& context) const {
  return context.get_abstract_state<SurfaceMotionPredictorState>(0);
}

bool SurfaceMotionPredictor::PoseToChannels(const Eigen::Matrix3d& rotation,
                                            const Eigen::Vector3d& centroid,
                                            Eigen::Matrix<double, 6, 1>* channels) const {
  // [a]× = (R − I)(R + I)⁻¹ (the inverse Cayley map); R + I is singular for a half turn.
  const Eigen::Matrix3d plus = rotation + Eigen::Matrix3d::Identity();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(plus);
  if (!(std::abs(lu.determinant()) > 1e-9)) return false;
  const Eigen::Matrix3d a_skew = (rotation - Eigen::Matrix3d::Identity()) * lu.inverse();
  const Eigen::Vector3d a(0.5 * (a_skew(2, 1) - a_skew(1, 2)), 0.5 * (a_skew(0, 2) - a_skew(2, 0)),
                          0.5 * (a_skew(1, 0) - a_skew(0, 1)));
  channels->head<3>() = centroid;
  channels->tail<3>() = 2.0 * radius_ * a;
  return channels->allFinite();
}

void SurfaceMotionPredictor::Update(const Context& context, State* next) const {
  const PointCloud& measured = measured_.Eval(context);
  SurfaceMotionPredictorState& s = next->get_mutable_abstract_state<SurfaceMotionPredictorState>(0);
  const double stamp = measured.timestamp();
  if (s.has_stamp && stamp == s.last_stamp) return;  // the same frame as before
  if (measured.empty() && !s.has_stamp) return;      // nothing delivered yet
  s.has_stamp = true;
  s.last_stamp = stamp;
  if (stamp > context.get_time() + options_.max_future) {
    ++s.future;
    return;
  }
  const Eigen::Index m = fit_.num_points();
  MarkerTransform pose;
  Eigen::Matrix<double, 6, 1> z;
  if (static_cast<Eigen::Index>(measured.size()) != m ||
      !fit_.Fit(Eigen::Map<const Eigen::VectorXd>(measured.positions().data(), 3 * m),
                Eigen::VectorXd(), Eigen::VectorXd(), &pose) ||
      !PoseToChannels(pose.rotation, pose.centroid, &z)) {
    ++s.invalid;
    return;
  }
  // The output now, which the correction fades out.
  std::array<ChannelPrediction, kChannels> now{};
  const bool was_initialised = s.filter.initialised();
  for (int j = 0; j < kChannels; ++j) {
    ChannelPrediction& n = now[static_cast<std::size_t>(j)];
    PredictChannel(s, j, context.get_time(), &n);
    ChannelPrediction raw;
    s.filter.Predict(j, context.get_time(), &raw);
    n.acceleration = raw.acceleration;  // the model's, without the blend's own terms
  }
  switch (s.filter.Update(stamp, z)) {
    case SampleVerdict::kAccepted:
      ++s.accepted;
      if (was_initialised) {
        s.blend_from = now;
        s.blend_start = context.get_time();
      }
      break;
    case SampleVerdict::kInitialised:
      ++s.accepted;
      break;
    case SampleVerdict::kRestarted:
      ++s.accepted;
      ++s.restarts;
      break;
    case SampleVerdict::kDuplicate:
    case SampleVerdict::kOutOfOrder:
      ++s.out_of_order;
      break;
    case SampleVerdict::kNonFinite:
      ++s.invalid;
      break;
  }
}

namespace {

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

void SurfaceMotionPredictor::PredictChannel(const SurfaceMotionPredictorState& state, int channel,
                                            double t, ChannelPrediction* out) const {
  state.filter.Predict(channel, t, out);
  const double tau = t - state.blend_start;
  if (!(options_.blend_time > 0.0) || !(tau < options_.blend_time)) return;
  const Eigen::Vector3d w = Smoothstep(tau, options_.blend_time);
  const ChannelPrediction& b = state.blend_from[static_cast<std::size_t>(channel)];
  // y = w y_new + (1 − w) y_old, y_old = y_b + ẏ_b τ + ½ a_b τ² (header), a_b the old filter's
  // own acceleration (the output's, mid-blend, holds ẅ Δy, which continued would drift by cm).
  // The variance's old path only grows, V_old = V_b + max(V̇_b, 0) τ.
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

void SurfaceMotionPredictor::CalcPrediction(const Context& context, Prediction* out) const {
  const SurfaceMotionPredictorState& state = GetState(context);
  const MotionPredictor& filter = state.filter;
  FrameMotion& motion = out->motion;
  motion.has_rates = true;
  if (!filter.initialised()) {  // the reference pose, at rest, unknown
    motion = FrameMotion{};
    motion.translation = fit_.reference_centroid();
    motion.has_rates = true;
    out->uncertainty << std::numeric_limits<double>::infinity(), 0.0, 0.0;
    return;
  }
  const double t = context.get_time();
  Eigen::Vector3d a, adot, addot;
  double v_c = 0.0, vdot_c = 0.0, vddot_c = 0.0, v_r = 0.0, vdot_r = 0.0, vddot_r = 0.0;
  ChannelPrediction p;
  for (int j = 0; j < 3; ++j) {
    PredictChannel(state, j, t, &p);
    motion.translation[j] = p.value;
    motion.translation_rate[j] = p.rate;
    motion.translation_acceleration[j] = p.acceleration;
    v_c += p.variance;
    vdot_c += p.variance_rate;
    vddot_c += p.variance_acceleration;
    PredictChannel(state, 3 + j, t, &p);
    const double to_a = 0.5 / radius_;  // channel = 2ρ a
    a[j] = to_a * p.value;
    adot[j] = to_a * p.rate;
    addot[j] = to_a * p.acceleration;
    v_r += p.variance;
    vdot_r += p.variance_rate;
    vddot_r += p.variance_acceleration;
  }
  // Cayley: R = (I − A)⁻¹ (I + A), Ṙ = (I − A)⁻¹ Ȧ (I + R), R̈ = (I − A)⁻¹ (Ä (I + R) + 2 Ȧ Ṙ).
  const Eigen::Matrix3d skew_a = CrossMatrix(a);
  const Eigen::Matrix3d skew_adot = CrossMatrix(adot);
  const Eigen::PartialPivLU<Eigen::Matrix3d> minus(Eigen::Matrix3d::Identity() - skew_a);
  motion.rotation = minus.solve(Eigen::Matrix3d::Identity() + skew_a);
  const Eigen::Matrix3d plus_r = Eigen::Matrix3d::Identity() + motion.rotation;
  motion.rotation_rate = minus.solve(skew_adot * plus_r);
  motion.rotation_acceleration =
      minus.solve(CrossMatrix(addot) * plus_r + 2.0 * skew_adot * motion.rotation_rate);
  out->uncertainty = SqrtWithRates(v_c, vdot_c, vddot_c) + SqrtWithRates(v_r, vdot_r, vddot_r);
}

void SurfaceMotionPredictor::CalcStatus(const Context& context, Eigen::VectorXd* status) const {
  const SurfaceMotionPredictorState& s = GetState(context);
  (*status)[kAccepted] = static_cast<double>(s.accepted);
  (*status)[kInvalid] = static_cast<double>(s.invalid);
  (*status)[kOutOfOrder] = static_cast<double>(s.out_of_order);
  (*status)[kFuture] = static_cast<double>(s.future);
  (*status)[kRestarts] = static_cast<double>(s.restarts);
  (*status)[kAge] = s.filter.initialised() ? context.get_time() - s.filter.last_capture_time()
                                           : std::numeric_limits<double>::infinity();
  (*status)[kSigma] = EvalCache<Prediction>(context, prediction_cache_).uncertainty[0];
}

}  // namespace dac::constraints
