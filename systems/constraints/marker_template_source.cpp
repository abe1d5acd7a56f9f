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

Eigen::Matrix3d Skew(const Eigen::Vector3d& k) {
  Eigen::Matrix3d s;
  s << 0.0, -k.z(), k.y(), k.z(), 0.0, -k.x(), -k.y(), k.x(), 0.0;
  return s;
}

Eigen::Matrix3Xd CheckedReference(Eigen::Matrix3Xd reference) {
  if (reference.cols() < 1) Bad("reference_markers has 0 markers (need M >= 1)");
  if (!reference.allFinite()) {
    std::ostringstream msg;
    msg << "reference_markers are not finite:\n" << reference;
    Bad(msg.str());
  }
  return reference;
}

// The reference's geometry: 2 markers must not coincide, 3 or more must not be collinear.
// Returns the unit axis d_ref for M = 2 (zero otherwise).
Eigen::Vector3d CheckedAxis(const Eigen::Matrix3Xd& reference, const Eigen::Vector3d& centroid) {
  const Eigen::Index m = reference.cols();
  const double scale = (reference.colwise() - centroid).norm() + 1e-300;
  if (m == 2) {
    const Eigen::Vector3d d = reference.col(1) - reference.col(0);
    if (d.norm() <= 1e-12 * std::max(1.0, reference.cwiseAbs().maxCoeff())) {
      std::ostringstream msg;
      msg << "the 2 reference markers coincide (distance " << d.norm() << " m)";
      Bad(msg.str());
    }
    return d.normalized();
  }
  if (m >= 3) {
    const Eigen::Matrix3Xd q = reference.colwise() - centroid;
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(q * q.transpose());
    const Eigen::Vector3d s = svd.singularValues();
    if (!(s[1] > 1e-12 * s[0]) || scale < 1e-12) {
      std::ostringstream msg;
      msg << "the " << m << " reference markers are collinear (covariance singular values "
          << s.transpose() << "); use 2 markers for a line";
      Bad(msg.str());
    }
  }
  return Eigen::Vector3d::Zero();
}

const MarkerTemplateOptions& CheckedOptions(const MarkerTemplateOptions& options, Eigen::Index m) {
  if (options.acceleration_input) {
    if (!options.velocity_input) Bad("options.acceleration_input needs options.velocity_input");
    if (m == 2) {
      Bad("options.acceleration_input is not offered for M = 2 markers (use 1, or 3 or more)");
    }
  }
  if (!(std::isfinite(options.hold_period) && options.hold_period >= 0.0)) {
    std::ostringstream msg;
    msg << "options.hold_period = " << options.hold_period << " must be finite and >= 0";
    Bad(msg.str());
  }
  return options;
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
      reference_(CheckedReference(std::move(reference_markers))),
      reference_centroid_(reference_.rowwise().mean()),
      template_centred_(template_.positions().colwise() - reference_centroid_),
      reference_axis_(CheckedAxis(reference_, reference_centroid_)),
      options_(CheckedOptions(options, reference_.cols())),
      markers_(DeclareVectorInputPort("markers", static_cast<int>(3 * reference_.cols()))),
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
  return DeclareVectorInputPort(name, static_cast<int>(3 * reference_.cols()));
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
  const Eigen::Index m = reference_.cols();
  if (markers.size() != 3 * m || (velocities.size() != 0 && velocities.size() != 3 * m) ||
      (accelerations.size() != 0 &&
       (accelerations.size() != 3 * m || velocities.size() == 0 || m == 2))) {
    std::ostringstream msg;
    msg << "MarkerTemplateSource::Fit: markers has " << markers.size() << " entries, velocities "
        << velocities.size() << " and accelerations " << accelerations.size() << ", expected "
        << 3 * m << " (3 x " << m
        << " markers; velocities may be empty; accelerations may be empty, and need velocities "
           "and M != 2)";
    throw std::invalid_argument(msg.str());
  }
  if (!markers.allFinite() || !velocities.allFinite() || !accelerations.allFinite()) return false;
  const bool with_v = velocities.size() != 0;
  const bool with_a = accelerations.size() != 0;
  Eigen::Vector3d cddot = Eigen::Vector3d::Zero();
  if (with_a) {
    for (Eigen::Index k = 0; k < m; ++k) cddot += accelerations.segment<3>(3 * k);
    cddot /= static_cast<double>(m);
  }
  Eigen::Matrix3d rotation_acceleration = Eigen::Matrix3d::Zero();
  const Eigen::Map<const Eigen::Matrix3Xd> mk(markers.data(), 3, m);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Vector3d cdot = Eigen::Vector3d::Zero();
  for (Eigen::Index k = 0; k < m; ++k) {
    c += mk.col(k);
    if (with_v) cdot += velocities.segment<3>(3 * k);
  }
  c /= static_cast<double>(m);
  cdot /= static_cast<double>(m);
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rate = Eigen::Matrix3d::Zero();
  if (m == 2) {
    // Minimal rotation taking â = d_ref/‖d_ref‖ to b̂ = d/‖d‖ (Rodrigues).
    const Eigen::Vector3d d = mk.col(1) - mk.col(0);
    const double len = d.norm();
    if (!(len > 0.0)) return false;  // coincident measured markers: no direction
    const Eigen::Vector3d& a = reference_axis_;
    const Eigen::Vector3d b = d / len;
    const Eigen::Vector3d k = a.cross(b);
    const double cosine = a.dot(b);
    Eigen::Vector3d bdot = Eigen::Vector3d::Zero();
    if (with_v) {
      const Eigen::Vector3d ddot = velocities.segment<3>(3) - velocities.segment<3>(0);
      bdot = (ddot - b * b.dot(ddot)) / len;
    }
    if (1.0 + cosine > 1e-9) {
      const Eigen::Matrix3d kx = Skew(k);
      const double inv = 1.0 / (1.0 + cosine);
      rotation += kx + kx * kx * inv;
      if (with_v) {
        const Eigen::Matrix3d kdot = Skew(a.cross(bdot));
        const double cdot_ab = a.dot(bdot);
        rate = kdot + (kdot * kx + kx * kdot) * inv - (kx * kx) * (cdot_ab * inv * inv);
      }
    } else {
      // Antiparallel: a half turn about an axis perpendicular to â (the minimal rotation is not
      // unique here); the rate keeps only the observable part ω = b̂ × ḃ.
      const Eigen::Vector3d e =
          (std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY());
      const Eigen::Vector3d axis = (e - a * a.dot(e)).normalized();
      rotation = 2.0 * axis * axis.transpose() - Eigen::Matrix3d::Identity();
      if (with_v) rate = Skew(b.cross(bdot)) * rotation;
    }
  } else if (m >= 3) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (Eigen::Index k = 0; k < m; ++k) {
      h.noalias() += (reference_.col(k) - reference_centroid_) * (mk.col(k) - c).transpose();
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d& u = svd.matrixU();
    const Eigen::Matrix3d& v = svd.matrixV();
    Eigen::Vector3d diag(1.0, 1.0, (v * u.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
    rotation = v * diag.asDiagonal() * u.transpose();  // Kabsch
    if (with_v) {
      Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
      Eigen::Vector3d moment = Eigen::Vector3d::Zero();
      for (Eigen::Index k = 0; k < m; ++k) {
        const Eigen::Vector3d q = mk.col(k) - c;
        inertia += q.squaredNorm() * Eigen::Matrix3d::Identity() - q * q.transpose();
        moment += q.cross(velocities.segment<3>(3 * k) - cdot);
      }
      const Eigen::Vector3d omega = inertia.ldlt().solve(moment);
      rate = Skew(omega) * rotation;  // Ṙ = [ω]× R
      if (with_a) {
        Eigen::Vector3d moment_a = Eigen::Vector3d::Zero();
        for (Eigen::Index k = 0; k < m; ++k) {
          const Eigen::Vector3d q = mk.col(k) - c;
          moment_a +=
              q.cross(accelerations.segment<3>(3 * k) - cddot - omega.cross(omega.cross(q)));
        }
        const Eigen::Vector3d alpha = inertia.ldlt().solve(moment_a);
        const Eigen::Matrix3d w = Skew(omega);
        rotation_acceleration = (Skew(alpha) + w * w) * rotation;  // R̈ = ([α]× + [ω]×²) R
      }
    }
  }
  out->rotation = rotation;
  out->rotation_rate = rate;
  out->centroid = c;
  out->centroid_velocity = cdot;
  out->rotation_acceleration = rotation_acceleration;
  out->centroid_acceleration = cddot;
  out->valid = true;
  return true;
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
  motion->translation = tf.valid ? tf.centroid : reference_centroid_;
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
