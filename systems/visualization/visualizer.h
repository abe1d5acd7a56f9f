#pragma once
/// Visualizer — the block that takes a running experiment's state out of the loop for a viewer.
///
///   inputs:  "robot_state"    multibody::RobotState (q of size num_joints)
///            "tool_position"  vector[3]  tool point (m)
///            "field"          constraints::ImplicitField: its points are the cloud shown, its
///                             zero level the constraint surface (the ViewerFeed extracts it)
///            "engaged"        vector[1]  > 0.5 while the constraint task is on
///            "user_force"     vector[3]  operator's force on the tool (N)
///            "level_set"      vector[1]  f at the tool point
///            "clearance"      vector[1]  only with VisualizerOptions::with_clearance_input (the
///                             framework rejects an unconnected input, so an absent clearance is
///                             an absent port); frames then carry no clearance
///   outputs: none
///   state:   none
///
///   A periodic publish event (period options.publish_period, offset 0: frames at 0, p, 2p, …,
///   under the Simulator and the RealtimeExecutor alike) copies the inputs into the block's
///   VisualizerChannel, and the field's points when they changed (VisualizerChannel::
///   WriteCloudIfChanged), at most once per options.cloud_period of sim time (a 40 Hz sensor's
///   cloud is not copied 30 times a second for a viewer that shows 10; the feed then reads each
///   before the channel's two cloud buffers are overwritten, even when it lags). That is all it
///   does: no allocation, no lock, no system call, so it can run in the real-time tick; the
///   ViewerFeed thread does the rest. Under the RealtimeExecutor the period must be a whole number
///   of ticks (1/30 s is not at 1 kHz: see PublishPeriodForTick).
///
/// One context publishes into the channel (single producer): do not run two contexts of one
/// Visualizer at once. Non-finite inputs are copied as they are (the feed reports them).
/// Errors: a robot_state whose q is not of size num_joints throws std::invalid_argument from the
/// publish, naming the block and both sizes; bad options throw std::invalid_argument at
/// construction, naming the option.

#include <cstddef>
#include <limits>
#include <memory>

#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_state.h"
#include "dac/systems/visualization/visualizer_channel.h"

namespace dac::visualization {

struct VisualizerOptions {
  double publish_period = 1.0 / 30.0;  ///< s, > 0
  std::size_t frame_capacity = 256;    ///< frames the channel holds for the feed, ≥ 2
  std::size_t max_cloud_points = 100'000;
  double cloud_period = 0.1;  ///< s of sim time, >= 0: the shortest time between clouds written
  bool with_clearance_input = false;
};

/// `period` rounded to the nearest whole number (≥ 1) of `tick`s: a publish period the
/// RealtimeExecutor accepts (1/30 s at a 1 ms tick: 0.033 s). Throws std::invalid_argument for
/// a non-positive or non-finite argument.
double PublishPeriodForTick(double period, double tick);

class Visualizer final : public systems::LeafSystem {
 public:
  Visualizer(int num_joints, const VisualizerOptions& options = {});

  const systems::InputPortOf<multibody::RobotState>& get_robot_state_input_port() const {
    return robot_state_;
  }
  const systems::InputPortOf<Eigen::VectorXd>& get_tool_position_input_port() const {
    return tool_position_;
  }
  const systems::InputPortOf<constraints::ImplicitField>& get_field_input_port() const {
    return field_;
  }
  const systems::InputPortOf<Eigen::VectorXd>& get_engaged_input_port() const { return engaged_; }
  const systems::InputPortOf<Eigen::VectorXd>& get_user_force_input_port() const {
    return user_force_;
  }
  const systems::InputPortOf<Eigen::VectorXd>& get_level_set_input_port() const {
    return level_set_;
  }
  /// Only with options.with_clearance_input; otherwise throws std::logic_error naming the block.
  const systems::InputPortOf<Eigen::VectorXd>& get_clearance_input_port() const;

  int num_joints() const { return num_joints_; }
  const VisualizerOptions& options() const { return options_; }
  /// The channel the publishes write into: hand it to a ViewerFeed.
  const std::shared_ptr<VisualizerChannel>& channel() const { return channel_; }

 private:
  void Publish(const systems::Context& context) const;
  [[noreturn]] void ThrowWrongJointCount(long size) const;

  int num_joints_;
  VisualizerOptions options_;
  std::shared_ptr<VisualizerChannel> channel_;
  systems::InputPortOf<multibody::RobotState> robot_state_;
  systems::InputPortOf<Eigen::VectorXd> tool_position_;
  systems::InputPortOf<constraints::ImplicitField> field_;
  systems::InputPortOf<Eigen::VectorXd> engaged_;
  systems::InputPortOf<Eigen::VectorXd> user_force_;
  systems::InputPortOf<Eigen::VectorXd> level_set_;
  std::unique_ptr<systems::InputPortOf<Eigen::VectorXd>> clearance_;
  // Producer side of the channel (one publishing context, see above): when a cloud was last
  // written.
  mutable double last_cloud_t_ = -std::numeric_limits<double>::infinity();
};

}  // namespace dac::visualization
