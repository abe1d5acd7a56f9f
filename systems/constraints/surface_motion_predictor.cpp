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

double TemplateRadius(const Eigen::Matrix3Xd& centred) {
  double r2 = 0.0;
  for (Eigen::Index i = 0; i < centred.cols(); ++i) r2 = std::max(r2, centred.col(i).squaredNorm());
  // A template of one point (or all at the centroid) has no rotational extent; 1 mm keeps the
  // rotation channels' scale finite.
  return std::max(std::sqrt(r2), 1e-3);
}

}  // namespace

const SurfaceMotionPredictorOptions& ValidatedPredictorTiming(
    const SurfaceMotionPredictorOptions& o, const char* owner) {
  return systems::CheckOptionFields(owner, o);
}

bool PredictorFrameLog::IsNew(const PointCloud& measured) const {
  if (has_stamp && measured.timestamp() == last_stamp) return false;  // the same frame as before
  return !(measured.empty() && !has_stamp);                           // nothing delivered yet
}

bool PredictorFrameLog::Admit(const PointCloud& measured, double now, double max_future) {
  if (!IsNew(measured)) return false;
  const double stamp = measured.timestamp();
  has_stamp = true;
  last_stamp = stamp;
  if (stamp > now + max_future) {
    ++future;
    return false;
  }
  return true;
}

void PredictorFrameLog::Count(SampleVerdict verdict) {
  switch (verdict) {
    case SampleVerdict::kAccepted:
    case SampleVerdict::kInitialised:
      ++accepted;
      break;
    case SampleVerdict::kRestarted:
      ++accepted;
      ++restarts;
      break;
    case SampleVerdict::kDuplicate:
    case SampleVerdict::kOutOfOrder:
      ++out_of_order;
      break;
    case SampleVerdict::kNonFinite:
      ++invalid;
      break;
  }
}

void PredictorFrameLog::WriteStatus(const BlendedMotionPredictor& filter, double t, double sigma,
                                    Eigen::VectorXd* status) const {
  using S = SurfaceMotionPredictor::StatusIndex;
  (*status)[S::kAccepted] = static_cast<double>(accepted);
  (*status)[S::kInvalid] = static_cast<double>(invalid);
  (*status)[S::kOutOfOrder] = static_cast<double>(out_of_order);
  (*status)[S::kFuture] = static_cast<double>(future);
  (*status)[S::kRestarts] = static_cast<double>(restarts);
  (*status)[S::kAge] = filter.initialised() ? t - filter.last_capture_time()
                                            : std::numeric_limits<double>::infinity();
  (*status)[S::kSigma] = sigma;
}

SurfaceMotionPredictor::SurfaceMotionPredictor(PointCloud template_cloud,
                                               Eigen::Matrix3Xd reference,
                                               const SurfaceMotionPredictorOptions& options)
    : fit_(std::move(reference), "SurfaceMotionPredictor"),
      template_centred_(
          Eigen::Matrix3Xd(template_cloud.positions().colwise() - fit_.reference_centroid())),
      radius_(TemplateRadius(template_centred_.positions())),
      options_(ValidatedPredictorTiming(options, "SurfaceMotionPredictor")),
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
  DeclareAbstractState<SurfaceMotionPredictorState>(SurfaceMotionPredictorState{
      .filter = BlendedMotionPredictor(kChannels, options_.filter, options_.blend_time,
                                       "SurfaceMotionPredictor: options."),
      .frames = {}});
  // The frame check runs only when the input holds a frame it has not seen (what Admit's first
  // two tests refuse changes nothing): between the tracker's frames no state is copied.
  DeclarePeriodicUnrestrictedUpdateEvent(
      options_.update_period, 0.0,
      [this](const Context& context, State* next) { Update(context, next); },
      [this](const Context& context) {
        return GetState(context).frames.IsNew(measured_.Eval(context));
      });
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
  if (!s.frames.Admit(measured, context.get_time(), options_.max_future)) return;
  const Eigen::Index m = fit_.num_points();
  MarkerTransform pose;
  Eigen::Matrix<double, 6, 1> z;
  if (static_cast<Eigen::Index>(measured.size()) != m ||
      !fit_.Fit(Eigen::Map<const Eigen::VectorXd>(measured.positions().data(), 3 * m),
                Eigen::VectorXd(), Eigen::VectorXd(), &pose) ||
      !PoseToChannels(pose.rotation, pose.centroid, &z)) {
    ++s.frames.invalid;
    return;
  }
  s.frames.Count(s.filter.Update(context.get_time(), measured.timestamp(), z));
}

void SurfaceMotionPredictor::CalcPrediction(const Context& context, Prediction* out) const {
  const SurfaceMotionPredictorState& state = GetState(context);
  const BlendedMotionPredictor& filter = state.filter;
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
    filter.Predict(j, t, &p);
    motion.translation[j] = p.value;
    motion.translation_rate[j] = p.rate;
    motion.translation_acceleration[j] = p.acceleration;
    v_c += p.variance;
    vdot_c += p.variance_rate;
    vddot_c += p.variance_acceleration;
    filter.Predict(3 + j, t, &p);
    const double to_a = 0.5 / radius_;  // channel = 2ρ a
    a[j] = to_a * p.value;
    adot[j] = to_a * p.rate;
    addot[j] = to_a * p.acceleration;
    v_r += p.variance;
    vdot_r += p.variance_rate;
    vddot_r += p.variance_acceleration;
  }
  // Cayley: R = (I − A)⁻¹ (I + A), Ṙ = (I − A)⁻¹ Ȧ (I + R), R̈ = (I − A)⁻¹ (Ä (I + R) + 2 Ȧ Ṙ),
  // with (I − [a]×)⁻¹ = (I + [a]× + a aᵀ) / (1 + aᵀa) in closed form ((I − [a]×) times it is I,
  // since [a]× a = 0 and [a]×² = a aᵀ − aᵀa I; I − [a]× is never singular).
  const Eigen::Matrix3d skew_a = CrossMatrix(a);
  const Eigen::Matrix3d skew_adot = CrossMatrix(adot);
  const Eigen::Matrix3d minus_inverse =
      (Eigen::Matrix3d::Identity() + skew_a + a * a.transpose()) / (1.0 + a.squaredNorm());
  motion.rotation = minus_inverse * (Eigen::Matrix3d::Identity() + skew_a);
  const Eigen::Matrix3d plus_r = Eigen::Matrix3d::Identity() + motion.rotation;
  motion.rotation_rate = minus_inverse * (skew_adot * plus_r);
  motion.rotation_acceleration =
      minus_inverse * (CrossMatrix(addot) * plus_r + 2.0 * skew_adot * motion.rotation_rate);
  out->uncertainty = StandardDeviationWithRates(v_c, vdot_c, vddot_c) +
                     StandardDeviationWithRates(v_r, vdot_r, vddot_r);
}

void SurfaceMotionPredictor::CalcStatus(const Context& context, Eigen::VectorXd* status) const {
  GetState(context).frames.WriteStatus(
      GetState(context).filter, context.get_time(),
      EvalCache<Prediction>(context, prediction_cache_).uncertainty[0], status);
}

}  // namespace dac::constraints
