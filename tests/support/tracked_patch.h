#pragma once
// TrackedPatch — a test source (not a mock): a tracker that captures a rigid body at `rate` and
// delivers each frame `latency` later, stamped with its capture time, the way SampledCloudSensor
// does — but refilling one cloud in place, so that ticks after the first frame allocate nothing
// (for the real-time allocation tests and benchmarks of the compensated field).
//
//   output  cloud (PointCloud: the body's points translated by amplitude · sin(2π f t_k) along
//           `axis`, timestamp t_k, the capture time)
//   state   abstract: the cloud, refilled by a periodic unrestricted update at latency + k/rate

#include <cmath>
#include <numbers>
#include <optional>
#include <utility>

#include <Eigen/Core>

#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/leaf_system.h"

namespace dac::test_support {

class TrackedPatch final : public systems::LeafSystem {
 public:
  TrackedPatch(constraints::PointCloud body, Eigen::Vector3d axis, double amplitude,
               double frequency_hz, double rate = 40.0, double latency = 0.0)
      : body_(std::move(body)),
        axis_(axis),
        amplitude_(amplitude),
        omega_(2 * std::numbers::pi * frequency_hz),
        rate_(rate),
        latency_(latency) {
    DeclareAbstractState<constraints::PointCloud>(constraints::PointCloud());
    DeclarePeriodicUnrestrictedUpdateEvent(
        1.0 / rate_, latency_, [this](const systems::Context& context, systems::State* next) {
          const double tk = std::round((context.get_time() - latency_) * rate_) / rate_;
          const Eigen::Vector3d shift = amplitude_ * std::sin(omega_ * tk) * axis_;
          auto& cloud = next->get_mutable_abstract_state<constraints::PointCloud>(0);
          cloud.Refill(static_cast<Eigen::Index>(body_.size()), false, false,
                       [&](Eigen::Matrix3Xd& p, Eigen::Matrix3Xd&, Eigen::Matrix3Xd&) {
                         p = body_.positions().colwise() + shift;
                       });
          cloud.set_timestamp(tk);
        });
    cloud_ = DeclareAbstractOutputPort<constraints::PointCloud>(
        "cloud", constraints::PointCloud(),
        [](const systems::Context& context, constraints::PointCloud* out) {
          *out = context.get_abstract_state<constraints::PointCloud>(0);
        },
        {systems::DependencyTicket::xa()});
  }
  const systems::OutputPortOf<constraints::PointCloud>& get_cloud_output_port() const {
    return *cloud_;
  }

 private:
  constraints::PointCloud body_;
  Eigen::Vector3d axis_;
  double amplitude_, omega_, rate_, latency_;
  std::optional<systems::OutputPortOf<constraints::PointCloud>> cloud_;
};

}  // namespace dac::test_support
