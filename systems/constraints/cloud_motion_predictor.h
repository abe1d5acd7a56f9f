#pragma once
/// CloudMotionPredictor — latency compensation for a sampled surface that deforms: the paper's
/// unknown-motion case (eq. 17), where the controller sees the surface only through a sensor's
/// samples, each as it was at its capture time. Where SurfaceMotionPredictor fits one rigid
/// motion to a tracked body, this block filters every sampled point on its own, so a surface
/// whose middle moves more than its rim (the phantoms' deformation) is predicted as it deforms.
///
///   input:   measured (PointCloud: the surface's N points in the reference's order, every
///                      frame — a range sensor that samples the same material points, e.g.
///                      SampledCloudSensor without point dropout; timestamp = CAPTURE time)
///   outputs: cloud (PointCloud: the N points predicted at the context time, with velocities
///                   and accelerations, so a MetaballField fed by it carries eq. 15's ∂f/∂t
///                   terms; the reference at rest before the first frame)
///            uncertainty (vector[3]: σ, σ̇, σ̈ in m: the RMS over the points of each point's
///                   predicted position σ, with its exact rates; +inf before the first frame)
///            status (vector[kStatusSize], the layout of SurfaceMotionPredictor::StatusIndex)
///   state:   abstract CloudMotionPredictorState (the filter of 3N channels, the last frame's
///            stamp, counts), updated by a periodic unrestricted event every
///            options.update_period
///
///   measurement  channel 3i + k is coordinate k of point i (m); a frame is one sample of all.
///   prediction   BlendedMotionPredictor (constant acceleration or quasi-periodic, each
///                correction faded in over options.blend_time) at the context time.
///   uncertainty  σ² = (1/N) Σᵢ Σₖ V(3i + k), σ = √σ² with its time derivatives.
///
/// Bad frames never move the forbidden region; each is counted and ignored: a size other than
/// N or a non-finite point (kInvalid), a capture time older than the last accepted one
/// (kOutOfOrder; older by filter.restart_after or more restarts the filter: kRestarts), a
/// capture time more than max_future ahead of the context time (kFuture). A stale stream lets
/// σ grow; beyond filter.max_horizon the points are no longer extrapolated.
///
/// Cost: 3N channels predicted per evaluation (the planar phantom's 81 points: 243), and the
/// field downstream re-indexes when its points moved by its skin. Meant for clouds of hundreds
/// of points; a tracked body of thousands is SurfaceMotionPredictor's (6 channels).
///
/// Errors (std::invalid_argument naming the option): as SurfaceMotionPredictor's options
/// (timing, filter, blend), an empty reference.

#include <Eigen/Core>

#include "dac/systems/constraints/blended_motion_predictor.h"
#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/constraints/surface_motion_predictor.h"
#include "dac/systems/framework/leaf_system.h"

namespace dac::constraints {

/// The predictor's abstract state (public so tests and loggers can read it).
struct CloudMotionPredictorState {
  BlendedMotionPredictor filter;  ///< 3N channels
  PredictorFrameLog frames;
};

class CloudMotionPredictor final : public systems::LeafSystem {
 public:
  /// reference: the surface's N ≥ 1 points at rest (the output before the first frame; its
  /// frame name is the output's).
  explicit CloudMotionPredictor(PointCloud reference,
                                const SurfaceMotionPredictorOptions& options = {});

  const systems::InputPortOf<PointCloud>& get_measured_input_port() const { return measured_; }
  const systems::OutputPortOf<PointCloud>& get_cloud_output_port() const { return cloud_output_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_uncertainty_output_port() const {
    return uncertainty_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_status_output_port() const {
    return status_output_;
  }

  const SurfaceMotionPredictorOptions& options() const { return options_; }
  Eigen::Index num_points() const { return reference_.size(); }
  const CloudMotionPredictorState& GetState(const systems::Context& context) const;

 private:
  struct Prediction {
    PointCloud cloud;
    Eigen::Vector3d uncertainty = Eigen::Vector3d::Zero();
  };
  int DeclarePredictionCache();
  void Update(const systems::Context& context, systems::State* next) const;
  void CalcPrediction(const systems::Context& context, Prediction* out) const;
  void CalcStatus(const systems::Context& context, Eigen::VectorXd* status) const;

  PointCloud reference_;
  SurfaceMotionPredictorOptions options_;
  systems::InputPortOf<PointCloud> measured_;
  int prediction_cache_ = -1;
  systems::OutputPortOf<PointCloud> cloud_output_;
  systems::OutputPortOf<Eigen::VectorXd> uncertainty_output_;
  systems::OutputPortOf<Eigen::VectorXd> status_output_;
};

}  // namespace dac::constraints
