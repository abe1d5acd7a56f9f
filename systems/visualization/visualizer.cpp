#include "dac/systems/visualization/visualizer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dac::visualization {
namespace {

const VisualizerOptions& CheckOptions(const VisualizerOptions& options, int num_joints) {
  if (num_joints < 1) {
    throw std::invalid_argument("Visualizer: num_joints must be >= 1, is " +
                                std::to_string(num_joints));
  }
  if (!std::isfinite(options.publish_period) || options.publish_period <= 0.0) {
    throw std::invalid_argument(
        "Visualizer: options.publish_period must be positive and finite, is " +
        std::to_string(options.publish_period));
  }
  if (!std::isfinite(options.cloud_period) || options.cloud_period < 0.0) {
    throw std::invalid_argument("Visualizer: options.cloud_period must be >= 0 and finite, is " +
                                std::to_string(options.cloud_period));
  }
  if (options.frame_capacity < 2) {
    throw std::invalid_argument("Visualizer: options.frame_capacity must be >= 2, is " +
                                std::to_string(options.frame_capacity));
  }
  return options;
}

multibody::RobotState ModelState(int n) {
  return {Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
}

}  // namespace

double PublishPeriodForTick(double period, double tick) {
  if (!std::isfinite(period) || period <= 0.0 || !std::isfinite(tick) || tick <= 0.0) {
    throw std::invalid_argument("PublishPeriodForTick: period (" + std::to_string(period) +
                                ") and tick (" + std::to_string(tick) +
                                ") must be positive and finite");
  }
  return std::max(1.0, std::round(period / tick)) * tick;
}

Visualizer::Visualizer(int num_joints, const VisualizerOptions& options)
    : num_joints_(num_joints),
      options_(CheckOptions(options, num_joints)),
      channel_(std::make_shared<VisualizerChannel>(num_joints, options.frame_capacity,
                                                   options.max_cloud_points)),
      robot_state_(
          DeclareAbstractInputPort<multibody::RobotState>("robot_state", ModelState(num_joints))),
      tool_position_(DeclareVectorInputPort("tool_position", 3)),
      field_(DeclareAbstractInputPort<constraints::ImplicitField>("field",
                                                                  constraints::ImplicitField())),
      engaged_(DeclareVectorInputPort("engaged", 1)),
      user_force_(DeclareVectorInputPort("user_force", 3)),
      level_set_(DeclareVectorInputPort("level_set", 1)) {
  if (options_.with_clearance_input) {
    clearance_ = std::make_unique<systems::InputPortOf<Eigen::VectorXd>>(
        DeclareVectorInputPort("clearance", 1));
  }
  DeclarePeriodicPublishEvent(options_.publish_period, 0.0,
                              [this](const systems::Context& context) { Publish(context); });
}

const systems::InputPortOf<Eigen::VectorXd>& Visualizer::get_clearance_input_port() const {
  if (!clearance_) {
    throw std::logic_error("Visualizer '" + get_name() +
                           "' has no clearance input (VisualizerOptions::with_clearance_input)");
  }
  return *clearance_;
}

void Visualizer::ThrowWrongJointCount(long size) const {
  throw std::invalid_argument("Visualizer '" + get_name() + "': input robot_state has q of size " +
                              std::to_string(size) + ", the block has " +
                              std::to_string(num_joints_) + " joints");
}

void Visualizer::Publish(const systems::Context& context) const {
  const multibody::RobotState& state = robot_state_.Eval(context);
  if (state.q.size() != num_joints_) ThrowWrongJointCount(static_cast<long>(state.q.size()));
  const Eigen::Vector3d tool = EvalVectorInput(context, tool_position_).head<3>();
  const Eigen::Vector3d force = EvalVectorInput(context, user_force_).head<3>();
  const bool engaged = EvalVectorInput(context, engaged_)(0) > 0.5;
  const double level_set = EvalVectorInput(context, level_set_)(0);
  const double clearance = clearance_ ? EvalVectorInput(context, *clearance_)(0) : 0.0;
  const double t = context.get_time();
  // A changed cloud at most once per cloud_period of sim time (a rewound run writes at once);
  // 1e-9 s of slack: publish times k·p are not exact multiples of the period in binary.
  if (t < last_cloud_t_ || t >= last_cloud_t_ + options_.cloud_period - 1e-9) {
    if (channel_->WriteCloudIfChanged(t, field_.Eval(context))) last_cloud_t_ = t;
  }
  channel_->WriteFrame(t, state.q.data(), tool, force, engaged, level_set, clearance_ != nullptr,
                       clearance);
}

}  // namespace dac::visualization
