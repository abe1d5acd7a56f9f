#pragma once
/// MarkerPositions — the tracked markers of MarkerReceiver's cloud as the vector a
/// constraints::MarkerTemplateSource takes (the paper's two Optotrak markers moving the
/// CT-registered phantom surface, §III.A, §III.D).
///
///   input    "cloud"    PointCloud: the visible markers of the newest frame, in packet order
///                       (MarkerReceiver's "cloud")
///   output   "markers"  vector[3M]: [x₀ y₀ z₀ x₁ …] (m) when the cloud holds exactly M points,
///                         else every entry NaN
///   state    none; direct feedthrough from the cloud.
///
/// Why all NaN: MarkerReceiver drops invisible markers, so with fewer (or more) than M points
/// the cloud no longer says which point is which marker. A non-finite entry makes
/// MarkerTemplateSource hold its last valid transform (the reference pose before any), which is
/// the right reaction to a hidden marker; before the first frame the cloud is empty, so the
/// template starts in its reference pose (and a SafetyMonitor watching the receiver's age holds
/// the robot meanwhile).
///
/// Allocates nothing after construction. Errors: num_markers < 1 throws std::invalid_argument.

#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/leaf_system.h"

namespace dac::hardware {

class MarkerPositions final : public systems::LeafSystem {
 public:
  explicit MarkerPositions(int num_markers);

  int num_markers() const { return m_; }
  const systems::InputPortOf<constraints::PointCloud>& get_cloud_input_port() const {
    return cloud_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_markers_output_port() const { return markers_; }

 private:
  void Calc(const systems::Context& context, Eigen::VectorXd* out) const;

  int m_ = 0;
  systems::InputPortOf<constraints::PointCloud> cloud_;
  systems::OutputPortOf<Eigen::VectorXd> markers_;
};

}  // namespace dac::hardware
