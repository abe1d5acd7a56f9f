#include "dac/diagrams/planar_scenario.h"

#include "dac/diagrams/package_data.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/constraints/point_cloud_io.h"
#include "dac/systems/control/cartesian_task.h"
#include "dac/systems/control/field_at_tool_sampler.h"
#include "dac/systems/control/implicit_function_task.h"
#include "dac/systems/control/posture_task.h"
#include "dac/systems/control/task_hierarchy.h"
#include "dac/systems/primitives/constant_vector_source.h"
#include "dac/systems/primitives/demultiplexer.h"
#include "dac/systems/primitives/multiplexer.h"
#include "dac/systems/primitives/sine.h"
#include "dac/systems/primitives/zero_order_hold.h"

namespace dac::diagrams {

using systems::DiagramBuilder;

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// The surface's fields: the one the controller sees and the one over the true points.
struct SurfaceFields {
  const systems::OutputPortOf<constraints::ImplicitField>* field = nullptr;
  const systems::OutputPortOf<constraints::ImplicitField>* true_field = nullptr;
  /// The latency compensation's predictor status, when the field is compensated.
  const systems::OutputPortOf<Eigen::VectorXd>* compensation_status = nullptr;
};

constraints::PointCloud LoadTemplate(const KnownSurfaceMotion& s) {
  try {
    return LoadPointCloudData(s.template_file);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("planar_known_motion: 'template_file': ") + e.what());
  }
}

/// The known motion: one marker on sinusoids moves the template, with point velocities and
/// accelerations (eqs. 15–16). The field is the template's in its own frame, moved by the
/// markers' rigid motion, so its index is built once (MetaballField's frame_motion input); it
/// is the truth as well.
SurfaceFields AddKnownSurface(DiagramBuilder* b, const KnownSurfaceMotion& s,
                              const constraints::PointCloud& surface_template,
                              const constraints::ImplicitFieldOptions& field_options) {
  const Sinusoid3& m = s.marker_motion;
  auto* marker_motion = b->AddNamedSystem<systems::Sine>(
      "marker_motion", Eigen::VectorXd(m.amplitude), Eigen::VectorXd(kTwoPi * m.frequency_hz),
      Eigen::VectorXd(m.phase), Eigen::VectorXd(m.bias));
  constraints::MarkerTemplateOptions marker_options = s.markers;
  marker_options.velocity_input = true;
  marker_options.acceleration_input = true;
  auto* surface = b->AddNamedSystem<constraints::MarkerTemplateSource>(
      "surface", surface_template, Eigen::Matrix3Xd(m.bias), marker_options);
  b->Connect(marker_motion->get_value_output_port(), surface->get_markers_input_port());
  b->Connect(marker_motion->get_first_derivative_output_port(),
             surface->get_marker_velocities_input_port());
  b->Connect(marker_motion->get_second_derivative_output_port(),
             surface->get_marker_accelerations_input_port());
  auto* field = b->AddNamedSystem<constraints::MetaballField>("field", field_options,
                                                              /*with_frame_motion_input=*/true);
  b->Connect(surface->get_template_output_port(), field->get_cloud_input_port());
  b->Connect(surface->get_frame_motion_output_port(), field->get_frame_motion_input_port());
  return {&field->get_field_output_port(), &field->get_field_output_port()};
}

/// The unknown motion: the moving surface, and what the controller sees of it (the sensor's
/// samples, predicted to now when compensated); the true field is measurement only.
SurfaceFields AddUnknownSurface(DiagramBuilder* b, const UnknownSurfaceMotion& s,
                                const constraints::ImplicitFieldOptions& field_options) {
  const bool compensated = s.compensation.Enabled(s.sensor.latency);
  if (compensated && s.sensor.point_dropout > 0.0) {
    throw std::invalid_argument(
        "planar_unknown_motion: 'compensation.model' needs every point in every frame "
        "('sensor.point_dropout' = 0, got " +
        std::to_string(s.sensor.point_dropout) + "); set 'compensation.model: off'");
  }
  auto* actuator = b->AddNamedSystem<systems::Sine>("actuator", s.actuator.amplitude,
                                                    kTwoPi * s.actuator.frequency_hz,
                                                    s.actuator.phase, 1, s.actuator.bias);
  auto* phantom = b->AddNamedSystem<constraints::PhantomDynamics>("phantom", s.phantom);
  b->Connect(actuator->get_value_output_port(), phantom->get_actuator_input_port());
  auto* sensor = b->AddNamedSystem<constraints::SampledCloudSensor>("sensor", s.sensor);
  b->Connect(phantom->get_cloud_output_port(), sensor->get_cloud_input_port());
  auto* true_field = b->AddNamedSystem<constraints::MetaballField>("true_field", field_options);
  b->Connect(phantom->get_cloud_output_port(), true_field->get_cloud_input_port());
  if (compensated) {
    // The sensor samples the phantom's own points: its rest cloud is the reference. Each point
    // is filtered alone, so the filter's measurement σ is the sensor's noise on one coordinate
    // (added in quadrature: a filter that trusts 2 mm of noise to 10 µm drives the arm with the
    // noise's accelerations). No disengage level here (the IF task holds the tool on the
    // surface): T stays above 0.
    CompensationConfig compensation = s.compensation;
    compensation.predictor.filter.measurement_sigma =
        std::hypot(compensation.predictor.filter.measurement_sigma, s.sensor.noise_sigma);
    const CompensatedCloudField c = AddCompensatedCloudField(
        b, sensor->get_cloud_output_port(), constraints::PointCloud(phantom->rest_positions()),
        field_options, compensation, phantom->RestPoint(0.0, 0.0), s.phantom.normal.normalized(),
        0.0);
    return {&c.field->get_field_output_port(), &true_field->get_field_output_port(),
            &c.predictor->get_status_output_port()};
  }
  auto* field = b->AddNamedSystem<constraints::MetaballField>("field", field_options);
  b->Connect(sensor->get_cloud_output_port(), field->get_cloud_input_port());
  return {&field->get_field_output_port(), &true_field->get_field_output_port()};
}

}  // namespace

ExperimentDiagram BuildPlanarScenario(const PlanarScenarioConfig& c,
                                      const RobotChoice& robot_choice) {
  const auto* known = std::get_if<KnownSurfaceMotion>(&c.surface);
  const std::string name = known ? "planar_known_motion" : "planar_unknown_motion";

  multibody::RobotModel model = LoadArm(c.arm, name);
  const int n = model.num_joints();
  CheckSize(c.arm.initial_positions, n, "arm.initial_positions", false);
  CheckSize(c.posture.target, n, "posture.target", true);
  // The template file is read before any block is made: a bad file is the first error reported.
  const constraints::PointCloud surface_template =
      known ? LoadTemplate(*known) : constraints::PointCloud{};

  DiagramBuilder b;
  multibody::RobotSystem* robot = AddRobot(&b, robot_choice, model, c.arm.initial_positions);

  const SurfaceFields surface =
      known ? AddKnownSurface(&b, *known, surface_template, c.field)
            : AddUnknownSurface(&b, std::get<UnknownSurfaceMotion>(c.surface), c.field);

  // Tasks: IF (known motion: eq. 15 with feed-forward; unknown: eq. 17) → x → posture.
  control::ImplicitFunctionTaskLaw::Parameters if_parameters = c.implicit_function;
  if_parameters.use_feed_forward =
      known != nullptr || (surface.compensation_status != nullptr &&
                           std::get<UnknownSurfaceMotion>(c.surface).compensation.feed_forward);
  auto* if_task =
      b.AddNamedSystem<control::ImplicitFunctionTask>("implicit_function_task", n, if_parameters);
  auto* sampler = b.AddNamedSystem<control::FieldAtToolSampler>("sampler", n);
  b.Connect(robot->get_dynamics_output_port(), sampler->get_dynamics_input_port());
  b.Connect(*surface.field, sampler->get_field_input_port());
  b.Connect(robot->get_dynamics_output_port(), if_task->get_dynamics_input_port());
  b.Connect(sampler->get_field_at_tool_output_port(), if_task->get_field_at_tool_input_port());

  const XTaskConfig& x = c.x_task;
  auto* x_reference = b.AddNamedSystem<systems::Sine>(
      "x_reference", Eigen::Vector3d(x.amplitude, 0.0, 0.0),
      Eigen::Vector3d::Constant(kTwoPi * x.frequency_hz), Eigen::Vector3d::Constant(x.phase),
      Eigen::Vector3d(x.centre, 0.0, 0.0));
  auto* x_target = b.AddNamedSystem<systems::Multiplexer>("x_target", std::vector<int>{3, 3, 3});
  b.Connect(x_reference->get_value_output_port(), x_target->get_input_port(0));
  b.Connect(x_reference->get_first_derivative_output_port(), x_target->get_input_port(1));
  b.Connect(x_reference->get_second_derivative_output_port(), x_target->get_input_port(2));
  auto* x_task = b.AddNamedSystem<control::CartesianTask>(
      "x_task", n,
      control::CartesianTaskLaw::Parameters{.kp = x.kp, .kd = x.kd, .axes = {true, false, false}});
  b.Connect(robot->get_dynamics_output_port(), x_task->get_dynamics_input_port());
  b.Connect(x_target->get_output_port(), x_task->get_target_input_port());

  const Eigen::VectorXd q_des =
      c.posture.target.size() == n ? c.posture.target : Eigen::VectorXd::Zero(n);
  auto* posture_target = b.AddNamedSystem<systems::ConstantVectorSource>("posture_target", q_des);
  auto* posture = b.AddNamedSystem<control::PostureTask>(
      "posture_task", n,
      control::PostureTaskLaw::Parameters{.kp = c.posture.kp, .kd = c.posture.kd});
  b.Connect(robot->get_robot_state_output_port(), posture->get_robot_state_input_port());
  b.Connect(posture_target->get_output_port(), posture->get_q_desired_input_port());

  auto* hierarchy = b.AddNamedSystem<control::TaskHierarchy>(
      "task_hierarchy", n, std::vector<int>{1, 1, n}, c.hierarchy);
  b.Connect(robot->get_dynamics_output_port(), hierarchy->get_dynamics_input_port());
  b.Connect(if_task->get_task_output_port(), hierarchy->get_task_input_port(0));
  b.Connect(x_task->get_task_output_port(), hierarchy->get_task_input_port(1));
  b.Connect(posture->get_task_output_port(), hierarchy->get_task_input_port(2));

  // Sampled control: the torque is held for one controller period.
  auto* hold = b.AddNamedSystem<systems::ZeroOrderHold>("torque_hold", c.controller_period, n);
  b.Connect(hierarchy->get_torque_output_port(), hold->get_input_port());
  b.Connect(hold->get_output_port(), robot->get_torque_input_port());
  auto* no_hand =
      b.AddNamedSystem<systems::ConstantVectorSource>("no_hand", Eigen::Vector3d::Zero());
  b.Connect(no_hand->get_output_port(), robot->get_tool_force_input_port());

  // "engaged": the IF task's active flag (entry kActive of its state output).
  auto* if_state = b.AddNamedSystem<systems::Demultiplexer>(
      "if_state", std::vector<int>{control::ImplicitFunctionTask::kActive, 1,
                                   control::ImplicitFunctionTask::kStateSize -
                                       control::ImplicitFunctionTask::kActive - 1});
  b.Connect(if_task->get_state_output_port(), if_state->get_input_port());

  b.ExportOutput(robot->get_tool_position_output_port(), "tool_position");
  b.ExportOutput(x_reference->get_value_output_port(), "target_position");
  b.ExportOutput(no_hand->get_output_port(), "user_force");
  b.ExportOutput(if_state->get_output_port(1), "engaged");
  b.ExportOutput(sampler->get_level_set_output_port(), "level_set");
  b.ExportOutput(hold->get_output_port(), "torque");
  b.ExportOutput(*surface.true_field, "true_field");
  b.ExportOutput(*surface.field, "field");
  b.ExportOutput(robot->get_robot_state_output_port(), "robot_state");
  if (surface.compensation_status != nullptr) {
    b.ExportOutput(*surface.compensation_status, "compensation_status");
  }

  const double threshold = constraints::ImplicitField(c.field).threshold();
  // The tool comes from above the surface: the known template is a wave y(x) under the arm
  // (normal +y); the phantom moves along its own normal.
  const Eigen::Vector3d normal =
      known ? Eigen::Vector3d::UnitY()
            : std::get<UnknownSurfaceMotion>(c.surface).phantom.normal.normalized();
  return ExperimentDiagram{b.Build(name), std::move(model), threshold, normal};
}

}  // namespace dac::diagrams
