#include "dac/systems/constraints/cloud_motion_predictor.h"

#include <limits>
#include <stdexcept>
#include <utility>

namespace dac::constraints {

using systems::Context;
using systems::DependencyTicket;
using systems::State;
using Status = SurfaceMotionPredictor::StatusIndex;

namespace {

PointCloud NonEmpty(PointCloud reference) {
  if (reference.empty()) {
    throw std::invalid_argument("CloudMotionPredictor: the reference cloud has no points");
  }
  reference.ClearMotion();
  return reference;
}

}  // namespace

CloudMotionPredictor::CloudMotionPredictor(PointCloud reference,
                                           const SurfaceMotionPredictorOptions& options)
    : reference_(NonEmpty(std::move(reference))),
      options_(ValidatedPredictorTiming(options, "CloudMotionPredictor")),
      measured_(DeclareAbstractInputPort<PointCloud>("measured", PointCloud())),
      prediction_cache_(DeclarePredictionCache()),
      cloud_output_(DeclareAbstractOutputPort<PointCloud>(
          "cloud", reference_,
          [this](const Context& context, PointCloud* out) {
            *out = EvalCache<Prediction>(context, prediction_cache_).cloud;
          },
          {DependencyTicket::cache_entry(prediction_cache_)})),
      uncertainty_output_(DeclareVectorOutputPort(
          "uncertainty", 3,
          [this](const Context& context, Eigen::VectorXd* out) {
            *out = EvalCache<Prediction>(context, prediction_cache_).uncertainty;
          },
          {DependencyTicket::cache_entry(prediction_cache_)})),
      status_output_(DeclareVectorOutputPort("status", Status::kStatusSize,
                                             &CloudMotionPredictor::CalcStatus,
                                             {DependencyTicket::cache_entry(prediction_cache_),
                                              DependencyTicket::xa(), DependencyTicket::time()})) {}

int CloudMotionPredictor::DeclarePredictionCache() {
  const int channels = static_cast<int>(3 * reference_.size());
  DeclareAbstractState<CloudMotionPredictorState>(CloudMotionPredictorState{
      .filter = BlendedMotionPredictor(channels, options_.filter, options_.blend_time,
                                       "CloudMotionPredictor: options."),
      .frames = {}});
  DeclarePeriodicUnrestrictedUpdateEvent(
      options_.update_period, 0.0,
      [this](const Context& context, State* next) { Update(context, next); });
  return DeclareCacheEntry<Prediction>(
      "prediction", Prediction{.cloud = reference_},
      [this](const Context& context, Prediction* out) { CalcPrediction(context, out); },
      {DependencyTicket::xa(), DependencyTicket::time()});
}

const CloudMotionPredictorState& CloudMotionPredictor::GetState(const Context& context) const {
  return context.get_abstract_state<CloudMotionPredictorState>(0);
}

void CloudMotionPredictor::Update(const Context& context, State* next) const {
  const PointCloud& measured = measured_.Eval(context);
  CloudMotionPredictorState& s = next->get_mutable_abstract_state<CloudMotionPredictorState>(0);
  if (!s.frames.Admit(measured, context.get_time(), options_.max_future)) return;
  if (measured.size() != reference_.size()) {
    ++s.frames.invalid;
    return;
  }
  const Eigen::Map<const Eigen::VectorXd> z(measured.positions().data(),
                                            3 * static_cast<Eigen::Index>(measured.size()));
  s.frames.Count(s.filter.Update(context.get_time(), measured.timestamp(), z));
}

void CloudMotionPredictor::CalcPrediction(const Context& context, Prediction* out) const {
  const BlendedMotionPredictor& filter = GetState(context).filter;
  if (!filter.initialised()) {  // the reference, at rest, unknown
    out->cloud = reference_;
    out->uncertainty << std::numeric_limits<double>::infinity(), 0.0, 0.0;
    return;
  }
  const double t = context.get_time();
  double v = 0.0, vdot = 0.0, vddot = 0.0;
  out->cloud.Refill(
      reference_.size(), true, true,
      [&](Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& xdot, Eigen::Matrix3Xd& xddot) {
        ChannelPrediction p;
        for (Eigen::Index i = 0; i < x.cols(); ++i) {
          for (int k = 0; k < 3; ++k) {
            filter.Predict(static_cast<int>(3 * i + k), t, &p);
            x(k, i) = p.value;
            xdot(k, i) = p.rate;
            xddot(k, i) = p.acceleration;
            v += p.variance;
            vdot += p.variance_rate;
            vddot += p.variance_acceleration;
          }
        }
      },
      NonFinitePolicy::kReject);
  out->cloud.set_timestamp(t);
  out->cloud.set_frame(reference_.frame());
  const double n = static_cast<double>(reference_.size());
  out->uncertainty = StandardDeviationWithRates(v / n, vdot / n, vddot / n);
}

void CloudMotionPredictor::CalcStatus(const Context& context, Eigen::VectorXd* status) const {
  GetState(context).frames.WriteStatus(
      GetState(context).filter, context.get_time(),
      EvalCache<Prediction>(context, prediction_cache_).uncertainty[0], status);
}

}  // namespace dac::constraints
