#include "dac/diagrams/lwr_phantom.h"

#include <numbers>
#include <stdexcept>

#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/control/operator_hand.h"
#include "dac/systems/primitives/multiplexer.h"
#include "dac/systems/primitives/sine.h"
#include "dac/systems/primitives/trajectory_source.h"

namespace dac::diagrams {

using systems::DiagramBuilder;

LwrPhantomConfig LwrPhantomConfig::Default() {
  LwrPhantomConfig c;
  c.arm.urdf = "package://dac/models/lwr4plus.urdf";
  c.arm.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  // Tool pointing down at (−0.564, 0, 0.457), 4–6 cm above the phantom's constraint surface.
  c.arm.initial_positions.resize(7);
  c.arm.initial_positions << 0.0, 0.5, 0.0, -1.4, 0.0, 1.2, 0.0;
  const double x0 = -0.5640705413095696, z0 = 0.45701755195806704;

  // Rotor inertia of the harmonic drives (an estimate, see Lwr4PlusArmatureEstimate): without it
  // the wrist's A(7,7) ≈ 9e-5 kg m² makes the simulated arm needlessly stiff to integrate.
  c.arm.armature = multibody::Lwr4PlusArmatureEstimate();

  // A 16 cm × 16 cm gel patch 4 mm point spacing; its centre moves 1 cm, its rim 0.6 cm
  // (rim_fraction), so the surface tilts a little as it moves.
  c.phantom.shape = constraints::PhantomShape::kRectangle;
  c.phantom.centre = Eigen::Vector3d(x0, 0.0, 0.39);
  c.phantom.normal = Eigen::Vector3d::UnitZ();
  c.phantom.half_width = 0.08;
  c.phantom.half_length = 0.08;
  c.phantom.spacing = 0.004;
  c.phantom.rim_fraction = 0.6;
  c.actuator = {.amplitude = 0.01, .frequency_hz = 0.45, .phase = 0.0, .bias = 0.0};
  c.truth_spacing = 0.003;  // clearance overestimated by at most s²/(4d) ≈ 0.2 mm at d = 1 cm
  c.predicted = false;
  c.markers.hold_period = 0.01;
  c.sensor.rate = 40.0;
  c.sensor.noise_sigma = 0.0002;
  c.field.radius = 0.02;
  c.field.r_min = 0.01;
  // The moving surfaces are re-indexed only after they moved 0.1 R (queries: ~1.3x candidates).
  c.field.skin = 0.1;

  const double T = constraints::ImplicitField(c.field).threshold();
  c.controller.engage_level = 0.25 * T;
  c.controller.disengage_level = 0.5 * T;
  // Kd = 2√Kp (critical, e = f/‖J_f J‖). Stiff enough that a 20 N push sinks the tool about
  // 1.5 mm into the zero set (the true surface is ≈ 13 mm below it), soft enough that a 20 N
  // pull lifts it past f_disengage (≈ 0.7 mm above it), as the paper's user did.
  c.controller.implicit_function = {.kp = 5000.0, .kd = 141.0, .use_feed_forward = false};
  c.controller.cartesian = {.kp = 0.0, .kd = 0.0, .axes = {true, true, true}};
  c.controller.tangent = {.kp = 0.0, .kd = 0.0};
  c.controller.posture = {.kp = 0.0, .kd = 5.0};
  c.controller.hierarchy = {.compensate_gravity = true, .compensate_coriolis = false};
  c.controller.use_witnesses = true;
  c.controller.mode_update_period = 1e-3;

  // The operator (timeline after Figs. 6-7): down to the surface (engages near 4 s), push 2 cm
  // below it (the spring saturates at 20 N), slide 2 cm in x, then in y, and back, ease off to a
  // light touch, then pull away (disengages near 25.5 s; the paper's at 26.15 s).
  c.hand.times = {0.0, 0.5, 4.0, 6.0, 11.0, 16.0, 21.0, 23.5, 25.5, 27.0, 30.0};
  c.hand.positions.resize(3, 11);
  c.hand.positions << x0, x0, x0, x0, x0 + 0.02, x0 + 0.02, x0, x0, x0, x0, x0,  //
      0, 0, 0, 0, 0, 0.02, 0, 0, 0, 0, 0,                                        //
      z0, z0, 0.40, 0.383, 0.383, 0.383, 0.383, 0.39, 0.39, 0.47, 0.47;
  c.hand.cubic = false;
  c.hand.spring = {.stiffness = 1000.0, .damping = 60.0, .max_force = 20.0};
  return c;
}

namespace {

void CheckLwrPhantomSizes(const LwrPhantomConfig& c, int n) {
  CheckSize(c.arm.initial_positions, n, "arm.initial_positions", false);
  CheckSize(c.controller.posture_target, n, "controller.posture_target", true);
  if (static_cast<Eigen::Index>(c.hand.times.size()) != c.hand.positions.cols()) {
    throw std::invalid_argument("lwr_phantom: 'hand.positions' has " +
                                std::to_string(c.hand.positions.cols()) + " waypoints, " +
                                "'hand.times' has " + std::to_string(c.hand.times.size()));
  }
}

struct PhantomBlocks {
  constraints::PhantomDynamics* phantom = nullptr;
  constraints::MetaballField* true_field = nullptr;
};

// The phantom and its true surface (same dynamics and actuator, finer points).
PhantomBlocks AddPhantomAndTruth(DiagramBuilder* b, const LwrPhantomConfig& c) {
  const double two_pi = 2.0 * std::numbers::pi;
  auto* actuator = b->AddNamedSystem<systems::Sine>("actuator", c.actuator.amplitude,
                                                    two_pi * c.actuator.frequency_hz,
                                                    c.actuator.phase, 1, c.actuator.bias);
  auto* phantom = b->AddNamedSystem<constraints::PhantomDynamics>("phantom", c.phantom);
  b->Connect(actuator->get_value_output_port(), phantom->get_actuator_input_port());
  constraints::PhantomOptions truth_options = c.phantom;
  truth_options.spacing = c.truth_spacing;
  auto* true_surface =
      b->AddNamedSystem<constraints::PhantomDynamics>("true_surface", truth_options);
  b->Connect(actuator->get_value_output_port(), true_surface->get_actuator_input_port());
  auto* true_field = b->AddNamedSystem<constraints::MetaballField>("true_field", c.field);
  b->Connect(true_surface->get_cloud_output_port(), true_field->get_cloud_input_port());
  return {phantom, true_field};
}

// The field of the sensed points, a metaball field of `cloud`.
const systems::OutputPortOf<constraints::ImplicitField>* AddMetaballField(
    DiagramBuilder* b, const LwrPhantomConfig& c,
    const systems::OutputPortOf<constraints::PointCloud>& cloud) {
  auto* field = b->AddNamedSystem<constraints::MetaballField>("field", c.field);
  b->Connect(cloud, field->get_cloud_input_port());
  return &field->get_field_output_port();
}

// What the controller sees: the phantom's cloud directly (predicted), or its markers through the
// template and the sampled sensor, compensated for the sensor's latency when `compensated`.
const systems::OutputPortOf<constraints::ImplicitField>* AddControllerField(
    DiagramBuilder* b, const LwrPhantomConfig& c, const constraints::PhantomDynamics& phantom,
    bool compensated) {
  if (compensated && c.sensor.point_dropout > 0.0) {
    throw std::invalid_argument(
        "lwr_phantom: 'compensation.model' needs the sensor's points to correspond to the "
        "template's ('sensor.point_dropout' = 0, got " +
        std::to_string(c.sensor.point_dropout) + "); set 'compensation.model: off'");
  }
  if (c.predicted) return AddMetaballField(b, c, phantom.get_cloud_output_port());
  const Eigen::Matrix3Xd& reference = phantom.marker_rest_positions();
  constraints::MarkerTemplateOptions marker_options = c.markers;
  marker_options.velocity_input = false;
  const constraints::PointCloud rest(phantom.rest_positions());
  auto* surface = b->AddNamedSystem<constraints::MarkerTemplateSource>("surface", rest, reference,
                                                                       marker_options);
  b->Connect(phantom.get_markers_output_port(), surface->get_markers_input_port());
  auto* sensor = b->AddNamedSystem<constraints::SampledCloudSensor>("sensor", c.sensor);
  b->Connect(surface->get_cloud_output_port(), sensor->get_cloud_input_port());
  if (!compensated) return AddMetaballField(b, c, sensor->get_cloud_output_port());
  // The sensor's points are the template's, moved: the template is its own reference.
  const CompensatedField compensation = AddCompensatedField(
      b, sensor->get_cloud_output_port(), rest, rest.positions(), c.field, c.compensation,
      phantom.RestPoint(0.0, 0.0), c.phantom.normal.normalized(), c.controller.disengage_level);
  return &compensation.field->get_field_output_port();
}

struct HandBlocks {
  systems::TrajectorySource* path = nullptr;
  control::OperatorHand* hand = nullptr;
};

// The operator's hand: its path's value and derivatives drive the spring that pushes the tool.
HandBlocks AddOperatorHand(DiagramBuilder* b, const LwrPhantomConfig& c,
                           multibody::RobotSystem* robot) {
  auto* hand_path = b->AddNamedSystem<systems::TrajectorySource>(
      "hand_path", c.hand.times, Eigen::MatrixXd(c.hand.positions),
      c.hand.cubic ? systems::TrajectoryInterpolation::kCubicClamped
                   : systems::TrajectoryInterpolation::kPiecewiseLinear);
  auto* hand_target =
      b->AddNamedSystem<systems::Multiplexer>("hand_target", std::vector<int>{3, 3, 3});
  b->Connect(hand_path->get_value_output_port(), hand_target->get_input_port(0));
  b->Connect(hand_path->get_first_derivative_output_port(), hand_target->get_input_port(1));
  b->Connect(hand_path->get_second_derivative_output_port(), hand_target->get_input_port(2));
  auto* hand = b->AddNamedSystem<control::OperatorHand>("hand", c.hand.spring, 9);
  b->Connect(robot->get_dynamics_output_port(), hand->get_dynamics_input_port());
  b->Connect(hand_target->get_output_port(), hand->get_hand_target_input_port());
  b->Connect(hand->get_force_output_port(), robot->get_tool_force_input_port());
  return {hand_path, hand};
}

}  // namespace

ExperimentDiagram BuildLwrPhantom(const LwrPhantomConfig& c, const RobotChoice& robot_choice) {
  multibody::RobotModel model = LoadArm(c.arm, "lwr_phantom");
  const int n = model.num_joints();
  CheckLwrPhantomSizes(c, n);

  CheckPlantConfig(c.plant, n, c.controller_period, "lwr_phantom");

  DiagramBuilder b;
  const multibody::RobotModel plant_model = LoadPlantModel(c.arm, c.plant, model, "lwr_phantom");
  CheckPlantRobot(c.plant, robot_choice, "lwr_phantom");
  multibody::RobotSystem* robot = AddRobot(&b, robot_choice, plant_model, c.arm.initial_positions);

  const PhantomBlocks phantom = AddPhantomAndTruth(&b, c);
  const bool compensated = !c.predicted && c.compensation.Enabled(c.sensor.latency);
  const systems::OutputPortOf<constraints::ImplicitField>* field_output =
      AddControllerField(&b, c, *phantom.phantom, compensated);

  // The hands-on controller (eq. 20 / 21), sampled at the controller period.
  control::HandsOnControllerOptions controller_options = c.controller;
  controller_options.implicit_function.use_feed_forward =
      c.predicted || (compensated && c.compensation.feed_forward);
  auto* controller =
      b.AddNamedSystem<control::HandsOnController>("controller", n, controller_options);
  b.Connect(AddControllerDynamics(&b, c.plant, model, robot),
            controller->get_dynamics_input_port());
  b.Connect(robot->get_robot_state_output_port(), controller->get_robot_state_input_port());
  b.Connect(*field_output, controller->get_field_input_port());
  // torque_hold → robot.torque, with the plant's torque effects when on (plant_effects.h).
  const systems::OutputPortOf<Eigen::VectorXd> delivered_torque = AddPlantTorquePath(
      &b, c.plant, controller->get_torque_output_port(), c.controller_period, robot);

  const HandBlocks hand = AddOperatorHand(&b, c, robot);

  b.ExportOutput(robot->get_tool_position_output_port(), "tool_position");
  b.ExportOutput(hand.path->get_value_output_port(), "target_position");
  b.ExportOutput(hand.hand->get_force_output_port(), "user_force");
  b.ExportOutput(controller->get_mode_output_port(), "engaged");
  b.ExportOutput(controller->get_level_set_output_port(), "level_set");
  b.ExportOutput(controller->get_last_switch_output_port(), "last_switch");
  b.ExportOutput(delivered_torque, "torque");
  b.ExportOutput(phantom.true_field->get_field_output_port(), "true_field");
  b.ExportOutput(*field_output, "field");
  b.ExportOutput(robot->get_robot_state_output_port(), "robot_state");

  const double threshold = constraints::ImplicitField(c.field).threshold();
  return ExperimentDiagram{b.Build(c.predicted ? "lwr_phantom_predicted" : "lwr_phantom"),
                           std::move(model), threshold, c.phantom.normal.normalized()};
}

}  // namespace dac::diagrams
