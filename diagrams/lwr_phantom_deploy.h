#pragma once
/// BuildLwrPhantomDeploy — the deployment variant of the LWR phantom experiment (lwr_phantom.h,
/// the paper's §III.D, §IV.B): the same hands-on controller over the same phantom template,
/// with the real robot and the real marker stream in place of the simulated plant, phantom and
/// operator. Nothing in it has continuous state or witness functions, so RealtimeExecutor can
/// step it (TickSource::kExternal: FriRobot's blocking receive paces every tick to the KRC).
///
///   markers (MarkerReceiver, UDP) → [compensated: predictor → field, margin → field.threshold,
///        eq. 15, as in lwr_phantom.h]
///   or markers → marker_positions (MarkerPositions: cloud → vector[3M])
///        → surface (MarkerTemplateSource: the phantom's rest surface and its rigid motion
///          fitted to the markers) → field (MetaballField of the template, indexed once, moved
///          by surface.frame_motion) → controller (HandsOnController, eq. 17 unpredicted,
///          no witnesses, mode update every FRI cycle)
///   controller.torque [+ torque_offset] → safety (SafetyMonitor: clamp, limits, stale cloud,
///        FRI faults) → robot.torque (FriRobot)
///   robot.dynamics, robot.robot_state → controller;  robot.q, robot.v → safety;
///   markers.age → safety.cloud_age;  robot.interface_state, robot.quality → safety (FriRobot)
///   zero (ConstantVectorSource) → robot.tool_force (ignored by FriRobot);  0 → safety.reset
///
/// The robot: FriRobot by default (FriRobotChoice), or any other multibody::RobotSystem
/// (RobotChoice). A block with continuous state (the simulated plant, for
/// comparing a hardware run with simulation under the Simulator) gets a ZeroOrderHold of one FRI
/// cycle between the safety monitor and its torque input, as the FRI link holds each command for
/// a cycle. The markers: the network (MarkerReceiver → MarkerPositions) by default, or a given
/// system whose output "markers" is vector[3M] (a replay of the same motion in simulation); its
/// cloud is then never stale (cloud_age fixed at 0).
///
/// Exported outputs: "compensation_status" (SurfaceMotionPredictor's status: frames, the
/// compensated age, σ) only when the markers are compensated; "tool_position" vector[3], "engaged"
/// vector[1], "level_set" vector[1], "last_switch" vector[3], "torque" vector[7] (what the robot is
/// sent: the safety monitor's output), "command" vector[7] (the controller's torque),
/// "robot_state", "field" (ImplicitField), "safety_mode" vector[1] (0 ok, 1 safe hold, 2 fault),
/// "cloud_age" vector[1]. Exported input "torque_offset" vector[7] only with
/// config.torque_offset_input (added to the controller's torque before the safety monitor: a
/// fault-injection hook for tests, e.g. a NaN).
///
/// The browser viewer is attached from outside, through `extend` (called with the builder once
/// every output above is exported, before Build): e.g. visualization::AddVisualizer on
/// VisualizerSources::ExportedBy(builder) (robot_state, tool_position, field, engaged,
/// level_set; a zero user_force), as experiments::ViewerAttachment does for dac_lwr_deploy.
///
/// There is no true surface on the robot, so the diagram has no "true_field" (the deploy log's
/// clearance is NaN) and no operator ("user_force" comes from the KRC's force estimate).

#include <functional>
#include <memory>

#include "dac/diagrams/lwr_phantom.h"
#include "dac/hardware/fri/fri_robot.h"
#include "dac/hardware/markers/marker_receiver.h"
#include "dac/hardware/safety/safety_monitor.h"

namespace dac::diagrams {

struct LwrPhantomDeployConfig {
  /// lwr4plus.urdf. initial_positions: only for a simulated stand-in (and dac_krc_emulator's --q0
  /// in the one-machine script); the real robot starts where it is.
  ArmConfig arm;
  constraints::PhantomOptions phantom;  ///< the template: the phantom's rest surface
  constraints::MarkerTemplateOptions markers;
  constraints::ImplicitFieldOptions field;
  control::HandsOnControllerOptions controller;  ///< use_witnesses and mode_update_period are set
  hardware::FriRobotConfig fri;                  ///< its cycle is the period of every block
  /// period set to fri.cycle. Default: no key and version 1 not accepted, so building the
  /// diagram throws until the caller sets marker_stream.key (the authenticated stream) or, on
  /// purpose, marker_stream.accept_unauthenticated (MarkerReceiver's "secure by default").
  hardware::MarkerReceiverConfig marker_stream;
  /// Latency compensation of the marker stream (surface_compensation.h): auto compensates when
  /// the stream's latency is known (a synchronised sender's capture times, or an assumed
  /// latency > 0); not with given markers.
  CompensationConfig compensation;
  double max_cloud_age = 0.1;        ///< s: older markers → safe hold
  bool torque_offset_input = false;  ///< export "torque_offset" (fault injection)
  /// Called by the safety monitor for each transition, from the real-time tick (must not block).
  std::function<void(const hardware::SafetyTransition&)> on_safety_transition;

  /// LwrPhantomConfig::Default()'s arm, phantom, markers, field and controller (eq. 17); FRI on
  /// 0.0.0.0:49938 with a 1 ms cycle, markers on 0.0.0.0:49950.
  static LwrPhantomDeployConfig Default();
};

struct LwrPhantomDeployDiagram {
  std::unique_ptr<systems::Diagram> diagram;
  multibody::RobotModel model;
  double threshold = 0.0;                              ///< T of the controller's field, eq. (3)
  const hardware::FriRobot* fri_robot = nullptr;       ///< null with a stand-in robot
  const hardware::MarkerReceiver* receiver = nullptr;  ///< null with given markers
  const hardware::SafetyMonitor* safety = nullptr;
  const control::HandsOnController* controller = nullptr;
  /// The latency compensation's predictor (its status: frames, the compensated age), when on.
  const constraints::SurfaceMotionPredictor* predictor = nullptr;
};

/// The latency the marker stream is known to have, as CompensationConfig::Enabled reads it: the
/// assumed latency with receive-time stamps, +inf for a synchronised sender's capture times.
double KnownLatency(const LwrPhantomDeployConfig& config);

/// The robot as FriRobot with this config.
RobotChoice FriRobotChoice(const hardware::FriRobotConfig& config);

/// `robot`: null = FriRobotChoice(config.fri). `markers`: null = the network (MarkerReceiver on
/// config.marker_stream); else a system with an output "markers" (or, without one, output 0) of
/// size 3M (M = the number of config.phantom.marker_offsets). Throws std::invalid_argument naming
/// the config key at fault. `extend`: blocks added from outside (the viewer), given the builder
/// with every output exported and the robot's model.
using DeployExtension =
    std::function<void(systems::DiagramBuilder& builder, const multibody::RobotModel& model)>;
LwrPhantomDeployDiagram BuildLwrPhantomDeploy(const LwrPhantomDeployConfig& config,
                                              const RobotChoice* robot = nullptr,
                                              std::unique_ptr<systems::System> markers = nullptr,
                                              const DeployExtension& extend = {});

}  // namespace dac::diagrams
