#pragma once
/// MarkerTemplateSource — a template point cloud (e.g. the CT-registered phantom mesh) moved
/// rigidly by tracked markers, as in the paper's LWR experiment where two Optotrak markers on the
/// phantom gave its motion (Petersen & Rodriguez y Baena, §III.A, §III.D).
///
///   inputs:  markers (vector[3M]: measured marker positions mₖ, [x₀ y₀ z₀ x₁ …])
///            marker_velocities (vector[3M]: ṁₖ; only with
///                               options.velocity_input — the diagram builder rejects unconnected
///                               inputs, so without it the port does not exist and the cloud
///                               has no velocities)
///            marker_accelerations (vector[3M]: m̈ₖ; only with options.acceleration_input,
///                               which needs velocity_input; the cloud then has accelerations)
///   outputs: cloud (PointCloud: the moved template, timestamp = t)
///            status (vector[2]: [tracking, age]; tracking = 1 when every marker is
///                    visible now, 0 when the cloud uses a held transform; age = t − time
///                    of the held transform (0 while tracking, +inf before any valid one))
///            template (PointCloud: the points qᵢ = pᵢ − c_ref, constant)
///            frame_motion (FrameMotion: R, c and their rates, so that cloud = R qᵢ + c
///                    with the same velocities and accelerations). A MetaballField with
///                    a frame_motion input fed by "template" and "frame_motion" gives the
///                    field of `cloud` without rebuilding its index at each new transform.
///   state:   abstract 0: the last valid transform, latched by a periodic unrestricted update
///            every options.hold_period (or at every step when hold_period = 0)
///
///   transform  xᵢ = R (pᵢ − c_ref) + c,   c = mean mₖ, c_ref = mean of the reference markers
///     M = 1    R = I (translation only)
///     M = 2    R = the minimal rotation taking d_ref = r₁ − r₀ to d = m₁ − m₀ (axis d_ref × d):
///              R = I + [k]× + [k]×² / (1 + c), k = â × b̂, c = â·b̂ (Rodrigues); the rotation
///              about the marker axis is unobservable and taken as zero
///     M ≥ 3    least-squares rigid fit (Kabsch): H = Σ (rₖ − c_ref)(mₖ − c)ᵀ = U S Vᵀ,
///              R = V diag(1, 1, det(V Uᵀ)) Uᵀ
///   velocity   ẋᵢ = Ṙ (pᵢ − c_ref) + ċ,   ċ = mean ṁₖ
///     M = 1    Ṙ = 0
///     M = 2    Ṙ = d/dt of the Rodrigues formula above (exact for the minimal-rotation motion)
///     M ≥ 3    Ṙ = [ω]× R with ω the least-squares angular velocity:
///              (Σ ‖qₖ‖² I − qₖqₖᵀ) ω = Σ qₖ × (ṁₖ − ċ), qₖ = mₖ − c (exact for rigid motion)
///   acceleration (only with options.acceleration_input, input "marker_accelerations" m̈ₖ):
///              ẍᵢ = R̈ (pᵢ − c_ref) + c̈,   c̈ = mean m̈ₖ
///     M = 1    R̈ = 0
///     M ≥ 3    R̈ = ([α]× + [ω]×²) R with (Σ ‖qₖ‖² I − qₖqₖᵀ) α = Σ qₖ × (m̈ₖ − c̈ − ω × (ω × qₖ))
///              (exact for rigid motion: q̈ₖ = α × qₖ + ω × (ω × qₖ))
///     M = 2    not offered (the constructor rejects it)
///   Without it no accelerations are output (read as ẍᵢ = 0 downstream).
///
///   Invisible markers: if any entry of either input is non-finite, the cloud uses the held
///   transform (the last latched valid one; the reference pose R = I, c = c_ref before any),
///   with zero velocities, and status reports tracking = 0.
///   Prerequisites: cloud and status on the inputs, the held transform and time.
///
/// Errors (std::invalid_argument naming the value): no reference markers, non-finite reference
/// markers or template, M = 2 coincident reference markers, M ≥ 3 collinear reference markers,
/// hold_period < 0 or non-finite; an input of the wrong size at evaluation names both sizes.

#include <limits>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/constraints/rigid_point_fit.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/option_fields.h"

namespace dac::constraints {

struct MarkerTemplateOptions {
  double hold_period = 0.01;    ///< s; how often the last valid transform is latched (0: per step)
  bool velocity_input = false;  ///< declare input "marker_velocities" (cloud with velocities)
  /// Declare input "marker_accelerations" (cloud with accelerations: the known-motion law,
  /// eq. 15-16, needs ẍᵢ). Needs velocity_input, and M = 1 or M >= 3.
  bool acceleration_input = false;
};

/// The fields of MarkerTemplateOptions (option_fields.h); the two inputs are the scenario's
/// wiring, not among them.
template <class V>
void VisitFields(V& v, MarkerTemplateOptions& o) {
  v.Number("hold_period", o.hold_period, systems::Limits::NonNegative());
}

class MarkerTemplateSource final : public systems::LeafSystem {
 public:
  /// template_cloud: the points pᵢ in the pose where the markers were at reference_markers
  /// (3×M, M ≥ 1). The template's own velocities, if any, are ignored.
  MarkerTemplateSource(PointCloud template_cloud, Eigen::Matrix3Xd reference_markers,
                       const MarkerTemplateOptions& options = {});

  const systems::InputPortOf<Eigen::VectorXd>& get_markers_input_port() const { return markers_; }
  /// Only with options.velocity_input; otherwise throws std::logic_error naming the block.
  const systems::InputPortOf<Eigen::VectorXd>& get_marker_velocities_input_port() const;
  /// Only with options.acceleration_input; otherwise throws std::logic_error naming the block.
  const systems::InputPortOf<Eigen::VectorXd>& get_marker_accelerations_input_port() const;
  const systems::OutputPortOf<PointCloud>& get_cloud_output_port() const { return cloud_output_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_status_output_port() const {
    return status_output_;
  }
  const systems::OutputPortOf<PointCloud>& get_template_output_port() const {
    return template_output_;
  }
  const systems::OutputPortOf<FrameMotion>& get_frame_motion_output_port() const {
    return frame_motion_output_;
  }

  int num_markers() const { return fit_.num_points(); }
  const PointCloud& template_cloud() const { return template_; }
  const Eigen::Matrix3Xd& reference_markers() const { return fit_.reference(); }

  /// The transform fitted to measured markers (3M) and optional velocities (3M or size 0).
  /// Returns false (and leaves *out unchanged) when an entry is non-finite. Allocates nothing.
  bool Fit(const Eigen::Ref<const Eigen::VectorXd>& markers,
           const Eigen::Ref<const Eigen::VectorXd>& velocities, MarkerTransform* out) const;
  /// The same with accelerations (3M or size 0; 3M needs velocities and M != 2).
  bool Fit(const Eigen::Ref<const Eigen::VectorXd>& markers,
           const Eigen::Ref<const Eigen::VectorXd>& velocities,
           const Eigen::Ref<const Eigen::VectorXd>& accelerations, MarkerTransform* out) const;

 private:
  bool FitNow(const systems::Context& context, MarkerTransform* out) const;
  void Latch(const systems::Context& context, systems::State* next) const;
  void CalcCloud(const systems::Context& context, PointCloud* cloud) const;
  void CalcStatus(const systems::Context& context, Eigen::VectorXd* status) const;
  void CalcFrameMotion(const systems::Context& context, FrameMotion* motion) const;
  std::optional<systems::InputPortOf<Eigen::VectorXd>> DeclareRateInput(bool declare,
                                                                        const char* name);
  int DeclareMotionCache();

  PointCloud template_;
  RigidPointFit fit_;                  // the reference markers and the fit
  Eigen::Matrix3Xd template_centred_;  // pᵢ − c_ref
  MarkerTemplateOptions options_;
  systems::InputPortOf<Eigen::VectorXd> markers_;
  std::optional<systems::InputPortOf<Eigen::VectorXd>> velocities_;     // velocity_input
  std::optional<systems::InputPortOf<Eigen::VectorXd>> accelerations_;  // acceleration_input
  int motion_cache_ = -1;  // the fitted (or held) FrameMotion, shared by cloud and frame_motion
  systems::OutputPortOf<PointCloud> cloud_output_;
  systems::OutputPortOf<Eigen::VectorXd> status_output_;
  systems::OutputPortOf<PointCloud> template_output_;
  systems::OutputPortOf<FrameMotion> frame_motion_output_;
};

}  // namespace dac::constraints
