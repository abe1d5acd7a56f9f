#include "dac/systems/constraints/marker_template_source.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace dac::constraints {

using systems::Context;
using systems::DependencyTicket;
using systems::State;

namespace {

[[noreturn]] void Bad(const std::string& what) {
  throw std::invalid_argument("MarkerTemplateSource: " + what);
}

const MarkerTemplateOptions& CheckedOptions(const MarkerTemplateOptions& options, Eigen::Index m) {
  if (options.acceleration_input) {
    if (!options.velocity_input) Bad("options.acceleration_input needs options.velocity_input");
    if (m == 2) {
      Bad("options.acceleration_input is not offered for M = 2 markers (use 1, or 3 or more)");
    }
  }
  return systems::CheckOptionFields("MarkerTemplateSource", options);  // VisitFields' ranges
}

// The "cloud" model: the template without its own motion.
PointCloud MovingModel(PointCloud model) {
  model.ClearMotion();
  return model;
}

PointCloud Centred(const Eigen::Matrix3Xd& points, const std::string& frame) {
  PointCloud centred(points);
  centred.set_frame(frame);
  return centred;
}

}  // namespace

MarkerTemplateSource::MarkerTemplateSource(PointCloud template_cloud,
                                           Eigen::Matrix3Xd reference_markers,
                                           const MarkerTemplateOptions& options)
    : template_(std::move(template_cloud)),
      fit_(std::move(reference_markers), "MarkerTemplateSource"),
      template_centred_(template_.positions().colwise() - fit_.reference_centroid()),
      options_(CheckedOptions(options, fit_.num_points())),
      markers_(DeclareVectorInputPort("markers", static_cast<int>(3 * fit_.num_points()))),
      velocities_(DeclareRateInput(options_.velocity_input, "marker_velocities")),
      accelerations_(DeclareRateInput(options_.acceleration_input, "marker_accelerations")),
      motion_cache_(DeclareMotionCache()),
      cloud_output_(DeclareAbstractOutputPort<PointCloud>(
          "cloud", MovingModel(template_), &MarkerTemplateSource::CalcCloud,
          {DependencyTicket::cache_entry(motion_cache_), DependencyTicket::time()})),
      status_output_(DeclareVectorOutputPort(
          "status", 2, &MarkerTemplateSource::CalcStatus,
          {DependencyTicket::all_inputs(), DependencyTicket::xa(), DependencyTicket::time()})),
      template_output_(DeclareAbstractOutputPort<PointCloud>(
          "template", Centred(template_centred_, template_.frame()),
          [centred = Centred(template_centred_, template_.frame())](
              const Context&, PointCloud* out) { *out = centred; },
          {DependencyTicket::nothing()})),
      frame_motion_output_(DeclareAbstractOutputPort<FrameMotion>(
          "frame_motion", FrameMotion{},
          [this](const Context& context, FrameMotion* motion) {
            *motion = EvalCache<FrameMotion>(context, motion_cache_);
          },
          {DependencyTicket::cache_entry(motion_cache_)})) {
  auto latch = [this](const Context& context, State* next) { Latch(context, next); };
  if (options_.hold_period > 0.0) {
    DeclarePeriodicUnrestrictedUpdateEvent(options_.hold_period, 0.0, latch);
  } else {
    DeclarePerStepUnrestrictedUpdateEvent(latch);
  }
}

std::optional<systems::InputPortOf<Eigen::VectorXd>> MarkerTemplateSource::DeclareRateInput(
    bool declare, const char* name) {
  if (!declare) return std::nullopt;
  return DeclareVectorInputPort(name, static_cast<int>(3 * fit_.num_points()));
}

int MarkerTemplateSource::DeclareMotionCache() {
  DeclareAbstractState<MarkerTransform>(MarkerTransform{});
  // One fit per context, shared by the cloud and frame_motion outputs.
  return DeclareCacheEntry<FrameMotion>(
      "frame_motion", FrameMotion{},
      [this](const Context& context, FrameMotion* motion) { CalcFrameMotion(context, motion); },
      {DependencyTicket::all_inputs(), DependencyTicket::xa(), DependencyTicket::time()});
}

const systems::InputPortOf<Eigen::VectorXd>&
MarkerTemplateSource::get_marker_velocities_input_port() const {
  if (!velocities_) {
    throw std::logic_error("MarkerTemplateSource '" + get_name() +
                           "': no 'marker_velocities' input (options.velocity_input is off)");
  }
  return *velocities_;
}

const systems::InputPortOf<Eigen::VectorXd>&
MarkerTemplateSource::get_marker_accelerations_input_port() const {
  if (!accelerations_) {
    throw std::logic_error("MarkerTemplateSource '" + get_name() +
                           "': no 'marker_accelerations' input (options.acceleration_input is "
                           "off)");
  }
  return *accelerations_;
}

bool MarkerTemplateSource::Fit(const Eigen::Ref<const Eigen::VectorXd>& markers,
                               const Eigen::Ref<const Eigen::VectorXd>& velocities,
                               MarkerTransform* out) const {
  return Fit(markers, velocities, Eigen::VectorXd(), out);
}

bool MarkerTemplateSource::Fit(const Eigen::Ref<const Eigen::VectorXd>& markers,
                               const Eigen::Ref<const Eigen::VectorXd>& velocities,
                               const Eigen::Ref<const Eigen::VectorXd>& accelerations,
                               MarkerTransform* out) const {
  return fit_.Fit(markers, velocities, accelerations, out);
}

bool MarkerTemplateSource::FitNow(const Context& context, MarkerTransform* out) const {
  const Eigen::VectorXd& markers = markers_.Eval(context);
  if (accelerations_) {
    return Fit(markers, velocities_->Eval(context), accelerations_->Eval(context), out);
  }
  if (velocities_) return Fit(markers, velocities_->Eval(context), out);
  return Fit(markers, Eigen::VectorXd(), out);
}

void MarkerTemplateSource::Latch(const Context& context, State* next) const {
  MarkerTransform fitted;
  if (FitNow(context, &fitted)) {
    fitted.time = context.get_time();
    next->get_mutable_abstract_state<MarkerTransform>(0) = fitted;
  }
}

void MarkerTemplateSource::CalcCloud(const Context& context, PointCloud* cloud) const {
  const FrameMotion& m = EvalCache<FrameMotion>(context, motion_cache_);
  const bool with_v = velocities_.has_value();
  const bool with_a = accelerations_.has_value();
  cloud->Refill(template_centred_.cols(), with_v, with_a,
                [&](Eigen::Matrix3Xd& p, Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& a) {
                  for (Eigen::Index i = 0; i < p.cols(); ++i) {
                    const auto q = template_centred_.col(i);
                    p.col(i).noalias() = m.rotation * q + m.translation;  // xᵢ = R qᵢ + c
                    if (with_v) v.col(i).noalias() = m.rotation_rate * q + m.translation_rate;
                    if (with_a) {
                      a.col(i).noalias() = m.rotation_acceleration * q + m.translation_acceleration;
                    }
                  }
                });
  cloud->set_timestamp(context.get_time());
  if (cloud->frame() != template_.frame()) cloud->set_frame(template_.frame());
}

void MarkerTemplateSource::CalcFrameMotion(const Context& context, FrameMotion* motion) const {
  MarkerTransform now;
  const bool tracking = FitNow(context, &now);
  const MarkerTransform& tf = tracking ? now : context.get_abstract_state<MarkerTransform>(0);
  // xᵢ = R (pᵢ − c_ref) + c = R qᵢ + c (the held transform frozen: zero rates).
  motion->rotation = tf.rotation;
  motion->translation = tf.valid ? tf.centroid : fit_.reference_centroid();
  motion->has_rates = velocities_.has_value();
  const bool moving = tracking && velocities_.has_value();  // held: the cloud is frozen
  motion->rotation_rate = moving ? tf.rotation_rate : Eigen::Matrix3d::Zero();
  motion->translation_rate = moving ? tf.centroid_velocity : Eigen::Vector3d::Zero();
  const bool accelerating = moving && accelerations_.has_value();
  motion->rotation_acceleration = accelerating ? tf.rotation_acceleration : Eigen::Matrix3d::Zero();
  motion->translation_acceleration =
      accelerating ? tf.centroid_acceleration : Eigen::Vector3d::Zero();
}

void MarkerTemplateSource::CalcStatus(const Context& context, Eigen::VectorXd* status) const {
  MarkerTransform now;
  const bool tracking = FitNow(context, &now);
  (*status)[0] = tracking ? 1.0 : 0.0;
  if (tracking) {
    (*status)[1] = 0.0;
  } else {
    const MarkerTransform& held = context.get_abstract_state<MarkerTransform>(0);
    (*status)[1] =
        held.valid ? context.get_time() - held.time : std::numeric_limits<double>::infinity();
  }
}

}  // namespace dac::constraints
