#include "dac/diagrams/lwr_phantom_deploy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "dac/hardware/markers/marker_positions.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/primitives/adder.h"
#include "dac/systems/primitives/constant_vector_source.h"
#include "dac/systems/primitives/zero_order_hold.h"

namespace dac::diagrams {

using systems::DiagramBuilder;

double KnownLatency(const LwrPhantomDeployConfig& c) {
  switch (c.marker_stream.timestamp) {
    case hardware::MarkerTimestamp::kSynchronisedClock:
      return std::numeric_limits<double>::infinity();  // measured frame by frame
    case hardware::MarkerTimestamp::kReceiveTime:
      return c.marker_stream.assumed_latency;
    case hardware::MarkerTimestamp::kSenderTime:
      break;
  }
  return 0.0;  // another clock's times: not a latency
}

LwrPhantomDeployConfig LwrPhantomDeployConfig::Default() {
  const LwrPhantomConfig sim = LwrPhantomConfig::Default();
  LwrPhantomDeployConfig c;
  c.arm = sim.arm;
  c.phantom = sim.phantom;
  c.markers = sim.markers;
  c.field = sim.field;
  // No skin on the robot: the field's index is built once over the template (the markers move
  // it as a frame motion), so a skin would only enlarge the index radius.
  c.field.skin = 0.0;
  c.controller = sim.controller;
  c.controller.implicit_function.use_feed_forward = false;  // eq. (17): the markers only
  // Softer than the simulation's (Kp 5000, Kd 141; posture Kd 5): through the FRI loop (one
  // cycle of delay, q̇ from finite differences) those gains let the wrist (joint 7) oscillate at
  // engagement in about half the emulator runs, up to a KRC limit stop. Kd = 2√Kp still. That
  // was with an emulator lacking the armature this model has (a wrist ~500x lighter than the
  // controller's). Against a matching emulator (--armature-estimate) the simulation's gains ran
  // cleanly 4 times in 4 (run_on_one_machine.sh, 10 s: engaged level-set RMS 0.21 vs 0.80 with
  // these); the softer ones stay the default for the real arm, whose rotor inertia is estimated.
  c.controller.implicit_function.kp = 1500.0;
  c.controller.implicit_function.kd = 77.0;
  c.controller.posture.kd = 2.0;
  c.fri = hardware::FriRobotConfig{};
  c.marker_stream = hardware::MarkerReceiverConfig{};
  return c;
}

RobotChoice FriRobotChoice(const hardware::FriRobotConfig& config) {
  RobotChoice choice;
  choice.description = "KUKA LWR 4+ over FRI (FriRobot)";
  choice.make = [config](const multibody::RobotModel& model, const Eigen::VectorXd&) {
    return std::make_unique<hardware::FriRobot>(model, config);
  };
  return choice;
}

namespace {

// The handles the deploy diagram returns, filled in as its parts are added.
struct DeployBlocks {
  const hardware::FriRobot* fri_robot = nullptr;
  const hardware::MarkerReceiver* receiver = nullptr;
  const constraints::SurfaceMotionPredictor* predictor = nullptr;
  const hardware::SafetyMonitor* safety = nullptr;
  const control::HandsOnController* controller = nullptr;
};

// Where the markers come from: a given source (tests, replays; its cloud always fresh) or the
// MarkerReceiver on the tracker's UDP stream. `markers` stays null when compensated: the
// predictor takes the receiver's capture-stamped cloud instead.
struct MarkerInput {
  const systems::OutputPort* markers = nullptr;
  const systems::OutputPort* cloud_age = nullptr;
  /// The receiver's stream has a latency to compensate (a given source has none).
  bool compensated = false;
};

MarkerInput AddMarkerInput(DiagramBuilder* b, const LwrPhantomDeployConfig& c, int m,
                           std::unique_ptr<systems::System> given_markers, DeployBlocks* out) {
  MarkerInput in;
  if (given_markers) {
    const bool named = given_markers->HasOutputPort("markers");
    if (given_markers->num_output_ports() < 1 ||
        (named ? given_markers->GetOutputPort("markers") : given_markers->get_output_port(0))
                .size() != 3 * m) {
      throw std::invalid_argument(
          "lwr_phantom_deploy: the given marker source '" + given_markers->get_name() +
          "' needs an output 'markers' (or output 0) of size " + std::to_string(3 * m) +
          " (3 per entry of 'phantom.marker_offsets')");
    }
    given_markers->set_name("markers");
    systems::System* source = b->AddSystem(std::move(given_markers));
    in.markers = named ? &source->GetOutputPort("markers") : &source->get_output_port(0);
    auto* fresh = b->AddNamedSystem<systems::ConstantVectorSource>("cloud_always_fresh",
                                                                   Eigen::VectorXd::Zero(1));
    in.cloud_age = &fresh->get_output_port().port();
    return in;
  }
  hardware::MarkerReceiverConfig mc = c.marker_stream;
  mc.period = c.fri.cycle;
  auto* receiver = b->AddNamedSystem<hardware::MarkerReceiver>("markers", mc);
  out->receiver = receiver;
  in.compensated = c.compensation.Enabled(KnownLatency(c));
  if (!in.compensated) {
    auto* positions = b->AddNamedSystem<hardware::MarkerPositions>("marker_positions", m);
    b->Connect(receiver->get_cloud_output_port(), positions->get_cloud_input_port());
    in.markers = &positions->get_markers_output_port().port();
  }
  in.cloud_age = &receiver->get_age_output_port().port();
  return in;
}

// The phantom's rest surface moved with the markers: the markers' fit moving the template's
// field, or (compensated) the surface predicted to now from the receiver's cloud.
const systems::OutputPortOf<constraints::ImplicitField>& AddSurfaceField(
    DiagramBuilder* b, const LwrPhantomDeployConfig& c, const MarkerInput& in, DeployBlocks* out) {
  const constraints::PhantomDynamics phantom(c.phantom);  // the template's geometry only
  const Eigen::Matrix3Xd& reference = phantom.marker_rest_positions();
  const constraints::PointCloud rest(phantom.rest_positions());
  if (in.compensated) {
    // surface_compensation.h; the frame check on whole FRI cycles (the executor runs events on
    // its tick grid).
    CompensationConfig compensation_config = c.compensation;
    double& check = compensation_config.predictor.update_period;
    check = c.fri.cycle * std::max(1.0, std::round(check / c.fri.cycle));
    const CompensatedField compensation = AddCompensatedField(
        b, out->receiver->get_cloud_output_port(), rest, reference, c.field, compensation_config,
        phantom.RestPoint(0.0, 0.0), c.phantom.normal.normalized(), c.controller.disengage_level);
    out->predictor = compensation.predictor;
    b->ExportOutput(compensation.predictor->get_status_output_port(), "compensation_status");
    return compensation.field->get_field_output_port();
  }
  constraints::MarkerTemplateOptions marker_options = c.markers;
  marker_options.velocity_input = false;
  marker_options.acceleration_input = false;
  auto* surface = b->AddNamedSystem<constraints::MarkerTemplateSource>("surface", rest, reference,
                                                                       marker_options);
  b->Connect(*in.markers, surface->get_markers_input_port());
  // The field of the template in its own frame, moved by the markers' fit: its index is built
  // once, not re-built at every FRI cycle for the moved cloud (MetaballField's frame_motion).
  auto* field = b->AddNamedSystem<constraints::MetaballField>("field", c.field,
                                                              /*with_frame_motion_input=*/true);
  b->Connect(surface->get_template_output_port(), field->get_cloud_input_port());
  b->Connect(surface->get_frame_motion_output_port(), field->get_frame_motion_input_port());
  return field->get_field_output_port();
}

// The safety monitor between the controller's command (with the test's torque offset, if asked)
// and the robot; a simulated stand-in gets each command held for one cycle, as the FRI link
// does. Exports "command" and "torque".
void AddSafety(DiagramBuilder* b, const LwrPhantomDeployConfig& c,
               const multibody::RobotModel& model, multibody::RobotSystem* robot,
               const systems::OutputPort& cloud_age, DeployBlocks* out) {
  const int n = model.num_joints();
  hardware::SafetyMonitorConfig sc = hardware::SafetyMonitorConfig::FromModel(model);
  sc.max_cloud_age = c.max_cloud_age;
  sc.period = c.fri.cycle;
  sc.watch_cloud = true;
  sc.watch_fri = out->fri_robot != nullptr;
  sc.on_transition = c.on_safety_transition;
  auto* safety = b->AddNamedSystem<hardware::SafetyMonitor>("safety", sc);
  out->safety = safety;
  const systems::OutputPort* command = &out->controller->get_torque_output_port().port();
  if (c.torque_offset_input) {
    auto* injection = b->AddNamedSystem<systems::Adder>("torque_injection", 2, n);
    b->Connect(*command, injection->get_input_port(0));
    b->ExportInput(injection->get_input_port(1), "torque_offset");
    command = &injection->get_output_port().port();
  }
  b->Connect(*command, safety->get_torque_input_port());
  b->Connect(robot->get_positions_output_port(), safety->get_q_input_port());
  b->Connect(robot->get_velocities_output_port(), safety->get_v_input_port());
  auto* no_reset =
      b->AddNamedSystem<systems::ConstantVectorSource>("no_reset", Eigen::VectorXd::Zero(1));
  b->Connect(no_reset->get_output_port(), safety->get_reset_input_port());
  b->Connect(cloud_age, safety->get_cloud_age_input_port());
  if (out->fri_robot != nullptr) {
    b->Connect(out->fri_robot->get_interface_state_output_port(),
               safety->get_interface_state_input_port());
    b->Connect(out->fri_robot->get_quality_output_port(), safety->get_quality_input_port());
  }
  if (robot->num_continuous_states() > 0) {
    auto* hold = b->AddNamedSystem<systems::ZeroOrderHold>("torque_hold", c.fri.cycle, n);
    b->Connect(safety->get_safe_torque_output_port(), hold->get_input_port());
    b->Connect(hold->get_output_port(), robot->get_torque_input_port());
    b->ExportOutput(hold->get_output_port(), "torque");
  } else {
    b->Connect(safety->get_safe_torque_output_port(), robot->get_torque_input_port());
    b->ExportOutput(safety->get_safe_torque_output_port(), "torque");
  }
  b->ExportOutput(*command, "command");
}

}  // namespace

LwrPhantomDeployDiagram BuildLwrPhantomDeploy(const LwrPhantomDeployConfig& c,
                                              const RobotChoice* robot_choice,
                                              std::unique_ptr<systems::System> given_markers,
                                              const DeployExtension& extend) {
  multibody::RobotModel model = LoadArm(c.arm, "lwr_phantom_deploy");
  const int n = model.num_joints();
  CheckSize(c.arm.initial_positions, n, "arm.initial_positions", true);
  CheckSize(c.controller.posture_target, n, "controller.posture_target", true);
  const int m = static_cast<int>(c.phantom.marker_offsets.size());
  if (m < 1) throw std::invalid_argument("lwr_phantom_deploy: 'phantom.marker_offsets' is empty");
  const double cycle = c.fri.cycle;

  DeployBlocks out;
  DiagramBuilder b;
  const RobotChoice fri_choice = FriRobotChoice(c.fri);
  const RobotChoice& choice = robot_choice != nullptr ? *robot_choice : fri_choice;
  Eigen::VectorXd q0 = c.arm.initial_positions;
  if (q0.size() == 0) q0 = Eigen::VectorXd::Zero(n);
  multibody::RobotSystem* robot = AddRobot(&b, choice, model, q0);
  out.fri_robot = dynamic_cast<const hardware::FriRobot*>(robot);
  auto* no_force =
      b.AddNamedSystem<systems::ConstantVectorSource>("no_tool_force", Eigen::Vector3d::Zero());
  b.Connect(no_force->get_output_port(), robot->get_tool_force_input_port());

  const MarkerInput markers = AddMarkerInput(&b, c, m, std::move(given_markers), &out);
  const auto& field = AddSurfaceField(&b, c, markers, &out);

  // The hands-on controller (eq. 20 / 21), its mode decided once per FRI cycle.
  control::HandsOnControllerOptions co = c.controller;
  co.implicit_function.use_feed_forward = out.predictor != nullptr && c.compensation.feed_forward;
  co.use_witnesses = false;
  co.mode_update_period = cycle;
  auto* controller = b.AddNamedSystem<control::HandsOnController>("controller", n, co);
  out.controller = controller;
  b.Connect(robot->get_dynamics_output_port(), controller->get_dynamics_input_port());
  b.Connect(robot->get_robot_state_output_port(), controller->get_robot_state_input_port());
  b.Connect(field, controller->get_field_input_port());

  AddSafety(&b, c, model, robot, *markers.cloud_age, &out);

  b.ExportOutput(robot->get_tool_position_output_port(), "tool_position");
  b.ExportOutput(controller->get_mode_output_port(), "engaged");
  b.ExportOutput(controller->get_level_set_output_port(), "level_set");
  b.ExportOutput(controller->get_last_switch_output_port(), "last_switch");
  b.ExportOutput(robot->get_robot_state_output_port(), "robot_state");
  b.ExportOutput(field, "field");
  b.ExportOutput(out.safety->get_mode_output_port(), "safety_mode");
  b.ExportOutput(*markers.cloud_age, "cloud_age");
  if (extend) extend(b, model);

  const double threshold = constraints::ImplicitField(c.field).threshold();
  return LwrPhantomDeployDiagram{b.Build("lwr_phantom_deploy"),
                                 std::move(model),
                                 threshold,
                                 out.fri_robot,
                                 out.receiver,
                                 out.safety,
                                 out.controller,
                                 out.predictor};
}

}  // namespace dac::diagrams
