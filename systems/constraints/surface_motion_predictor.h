#pragma once
/// SurfaceMotionPredictor — latency compensation for a tracked surface. The paper's eq. (17)
/// takes the last sampled surface as the present one; a tracker that lags by Δ (an optical
/// tracker a few ms, a depth camera 50–100 ms, ultrasound ~150 ms, plus the sample-and-hold of
/// its frame rate) then puts the forbidden region where the surface was. This block estimates
/// the body's rigid motion from its time-stamped measurements and outputs the body as it is NOW,
/// with velocities and accelerations (so eq. 15's ∂f/∂t terms come from the prediction), and the
/// prediction's uncertainty (for UncertaintyMargin).
///
///   input:   measured (PointCloud: the body's reference points as measured, in the order of
///                      the reference — tracked markers, or a tracked cloud whose points
///                      correspond to the template's; timestamp = the CAPTURE time on the
///                      context's clock, e.g. SampledCloudSensor's sample time)
///   outputs: template (PointCloud: the template's points qᵢ = pᵢ − c_ref, constant)
///            frame_motion (FrameMotion: R(t), c(t) with Ṙ, R̈, ċ, c̈ predicted at the context
///                      time, has_rates; a MetaballField with a frame_motion input fed by
///                      "template" and "frame_motion" gives the present surface's field, its
///                      index never rebuilt)
///            uncertainty (vector[3]: σ, σ̇, σ̈ in m: the predicted position uncertainty of the
///                      template's points, σ = σ_c + σ_r (translation, and rotation at the
///                      template's radius ρ); +inf before the first frame)
///            status (vector[kStatusSize], see StatusIndex: counts, the age, σ)
///   state:   abstract SurfaceMotionPredictorState (the filter, the last frame's stamp, counts),
///            updated by a periodic unrestricted event every options.update_period
///
///   measurement  each new frame (a timestamp not seen before) is fitted rigidly to the
///                reference (RigidPointFit: M = 1 translation, M = 2 minimal rotation, M ≥ 3
///                Kabsch): x = R (p − c_ref) + c. The filter's 6 channels are c (m) and
///                2ρ a, a = the Cayley parameters of R ([a]× = (R − I)(R + I)⁻¹), i.e. the
///                rotation as the displacement it gives at the template's radius (m).
///   prediction   MotionPredictor (constant acceleration or quasi-periodic) at the context
///                time; R = (I − A)⁻¹ (I + A), A = [a]×, and exactly
///                Ṙ = (I − A)⁻¹ Ȧ (I + R),   R̈ = (I − A)⁻¹ (Ä (I + R) + 2 Ȧ Ṙ).
///   uncertainty  σ_c = √(Σ V(cⱼ)), σ_r = √(Σ V(2ρaⱼ)), with their exact time derivatives.
///   blend        a frame's correction does not jump the surface: it is faded in over
///                blend_time with a quintic smoothstep, C² with exact rates and a
///                constant-acceleration path kept exact (BlendedMotionPredictor).
///
/// Bad frames never move the forbidden region; each is counted and ignored: a size other than
/// the reference's M or a fit that fails (kInvalid), a capture time older than the last
/// accepted one (kOutOfOrder; one older by options.filter.restart_after or more restarts the
/// filter: kRestarts), a capture time more than options.max_future ahead of the context time
/// (kFuture). A stale stream (no new frame) lets σ grow; beyond filter.max_horizon the pose is
/// no longer extrapolated (MotionPredictor).
///
/// Errors (std::invalid_argument naming the option): update_period ≤ 0 or not finite,
/// max_future < 0 or not finite, the filter's options (MotionPredictor), the reference's
/// geometry (RigidPointFit), a reference of more than max points.

#include <array>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "dac/systems/constraints/blended_motion_predictor.h"
#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/motion_predictor.h"
#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/constraints/rigid_point_fit.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/option_fields.h"

namespace dac::constraints {

struct SurfaceMotionPredictorOptions {
  MotionPredictorOptions filter;  ///< the motion model and its noise (channel units: m)
  /// s; how often the input is checked for a new frame (each check copies the filter's state:
  /// every 2 ms keeps the predictor within 10 % of the LWR tick, dac_bench_compensation)
  double update_period = 2e-3;
  double max_future = 0.005;  ///< s; a capture time further ahead of the clock is ignored
  /// s; each frame's correction is blended in over this time (0: the output jumps by the
  /// innovation at the update, e.g. several mm after lost frames)
  double blend_time = 0.05;
};

/// The fields of SurfaceMotionPredictorOptions (option_fields.h): the filter's, in the same
/// section (a config's compensation keys), then the predictor's timing.
template <class V>
void VisitFields(V& v, SurfaceMotionPredictorOptions& o) {
  using systems::Limits;
  VisitFields(v, o.filter);
  v.Number("update_period", o.update_period, Limits::Positive());
  v.Number("max_future", o.max_future, Limits::NonNegative());
  v.Number("blend_time", o.blend_time, Limits::NonNegative());
}

/// Checks the options against VisitFields (the filter's fields and the timing): throws
/// std::invalid_argument "<owner>: options.<key> = <value> ...". Returns o.
const SurfaceMotionPredictorOptions& ValidatedPredictorTiming(
    const SurfaceMotionPredictorOptions& o, const char* owner);

/// What became of the frames a motion predictor saw (SurfaceMotionPredictor's and
/// CloudMotionPredictor's state, and their status outputs).
struct PredictorFrameLog {
  bool has_stamp = false;   ///< a frame has been seen
  double last_stamp = 0.0;  ///< the timestamp of the last frame seen (accepted or not)
  std::int64_t accepted = 0;
  std::int64_t invalid = 0;
  std::int64_t out_of_order = 0;
  std::int64_t future = 0;
  std::int64_t restarts = 0;

  /// Whether `measured` is a frame not seen yet (false for the frame seen last, or nothing yet):
  /// what Admit looks at, without counting it. The frame check runs only then.
  bool IsNew(const PointCloud& measured) const;
  /// Whether `measured` is a new frame to give the filter: false for the frame seen last,
  /// nothing yet, or a capture time more than max_future after `now` (counted in future).
  bool Admit(const PointCloud& measured, double now, double max_future);
  /// Counts the filter's verdict on an admitted frame.
  void Count(SampleVerdict verdict);
  /// The status vector (SurfaceMotionPredictor::StatusIndex) at time t with the output's σ.
  void WriteStatus(const BlendedMotionPredictor& filter, double t, double sigma,
                   Eigen::VectorXd* status) const;
};

/// The predictor's abstract state (public so tests and loggers can read it).
struct SurfaceMotionPredictorState {
  /// The 6 channels' filter, each correction blended in over options.blend_time.
  BlendedMotionPredictor filter;
  PredictorFrameLog frames;
};

class SurfaceMotionPredictor final : public systems::LeafSystem {
 public:
  /// Indices of the status output.
  enum StatusIndex : int {
    kAccepted = 0,    ///< frames used by the filter
    kInvalid = 1,     ///< wrong size or failed fit
    kOutOfOrder = 2,  ///< older than the last accepted frame
    kFuture = 3,      ///< captured after the context time + max_future
    kRestarts = 4,    ///< the sender restarted its clock (the filter restarted)
    kAge = 5,         ///< t − capture time of the last accepted frame (+inf before any)
    kSigma = 6,       ///< σ, as the uncertainty output
    kStatusSize = 7,
  };

  /// template_cloud: the body's points pᵢ in the pose where its reference points were at
  /// `reference` (3×M, M ≥ 1).
  SurfaceMotionPredictor(PointCloud template_cloud, Eigen::Matrix3Xd reference,
                         const SurfaceMotionPredictorOptions& options = {});

  const systems::InputPortOf<PointCloud>& get_measured_input_port() const { return measured_; }
  const systems::OutputPortOf<PointCloud>& get_template_output_port() const {
    return template_output_;
  }
  const systems::OutputPortOf<FrameMotion>& get_frame_motion_output_port() const {
    return frame_motion_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_uncertainty_output_port() const {
    return uncertainty_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_status_output_port() const {
    return status_output_;
  }

  const SurfaceMotionPredictorOptions& options() const { return options_; }
  /// ρ: the largest distance of a template point from the reference centroid (m).
  double template_radius() const { return radius_; }
  const SurfaceMotionPredictorState& GetState(const systems::Context& context) const;

  /// The 6 filter channels of a pose (c, 2ρa); false when R is a half turn (no Cayley form).
  bool PoseToChannels(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& centroid,
                      Eigen::Matrix<double, 6, 1>* channels) const;

 private:
  struct Prediction {
    FrameMotion motion;
    Eigen::Vector3d uncertainty = Eigen::Vector3d::Zero();
  };
  int DeclarePredictionCache();
  void Update(const systems::Context& context, systems::State* next) const;
  void CalcPrediction(const systems::Context& context, Prediction* out) const;
  void CalcStatus(const systems::Context& context, Eigen::VectorXd* status) const;

  RigidPointFit fit_;
  PointCloud template_centred_;
  double radius_;
  SurfaceMotionPredictorOptions options_;
  systems::InputPortOf<PointCloud> measured_;
  int prediction_cache_ = -1;
  systems::OutputPortOf<PointCloud> template_output_;
  systems::OutputPortOf<FrameMotion> frame_motion_output_;
  systems::OutputPortOf<Eigen::VectorXd> uncertainty_output_;
  systems::OutputPortOf<Eigen::VectorXd> status_output_;
};

}  // namespace dac::constraints
