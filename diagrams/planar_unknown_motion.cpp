#include "dac/diagrams/planar_unknown_motion.h"

#include <cmath>
#include <numbers>

#include "dac/systems/constraints/metaball_field.h"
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

PlanarUnknownMotionConfig PlanarUnknownMotionConfig::Default() {
  PlanarUnknownMotionConfig c;
  c.arm.urdf = ModelsDir() + "/planar3.urdf";
  c.arm.gravity = Eigen::Vector3d(0.0, -9.81, 0.0);
  // End effector 3.5 cm above the surface row at x = 0.7 (inside the field's reach R).
  c.arm.initial_positions = Eigen::Vector3d(0.42158702, -0.96586819, -0.88363418);
  // The surface: a row of points along x (0.2 … 1.0 m) at y = −0.3, moving along +y; its middle
  // moves most (PhantomDynamics' deformation shape).
  c.phantom.shape = constraints::PhantomShape::kRectangle;
  c.phantom.centre = Eigen::Vector3d(0.6, -0.3, 0.0);
  c.phantom.normal = Eigen::Vector3d::UnitY();
  c.phantom.half_width = 0.4;
  c.phantom.half_length = 0.001;  // one row (in z = 0)
  c.phantom.spacing = 0.01;
  c.phantom.rim_fraction = 0.3;
  c.phantom.marker_offsets = {Eigen::Vector2d(0.0, 0.0)};
  c.actuator = {.amplitude = 0.02, .frequency_hz = 0.5, .phase = 0.0, .bias = 0.0};
  c.sensor.rate = 40.0;
  c.field.radius = 0.05;
  c.field.r_min = 0.025;
  // The moving surfaces are re-indexed only after they moved 0.1 R (queries: ~1.3x candidates).
  c.field.skin = 0.1;
  // Kd = 2√Kp: critical (e = f/‖J_f J‖). Stiff, so each 40 Hz update's error decays within the
  // frame (ω = 100 rad/s: (1 + ωt) e^{−ωt} = 0.29 after 25 ms).
  c.implicit_function = {.kp = 10000.0, .kd = 200.0, .use_feed_forward = false};
  c.x_task = XTaskConfig{};
  c.posture = PostureConfig{};
  c.hierarchy = {.compensate_gravity = true, .compensate_coriolis = true};
  return c;
}

ExperimentDiagram BuildPlanarUnknownMotion(const PlanarUnknownMotionConfig& c,
                                           const RobotChoice& robot_choice) {
  multibody::RobotModel model = LoadArm(c.arm, "planar_unknown_motion");
  const int n = model.num_joints();
  CheckSize(c.arm.initial_positions, n, "arm.initial_positions", false);
  CheckSize(c.posture.target, n, "posture.target", true);
  const double two_pi = 2.0 * std::numbers::pi;

  DiagramBuilder b;
  multibody::RobotSystem* robot = AddRobot(&b, robot_choice, model, c.arm.initial_positions);

  // The moving surface, and what the controller sees of it.
  auto* actuator = b.AddNamedSystem<systems::Sine>("actuator", c.actuator.amplitude,
                                                   two_pi * c.actuator.frequency_hz,
                                                   c.actuator.phase, 1, c.actuator.bias);
  auto* phantom = b.AddNamedSystem<constraints::PhantomDynamics>("phantom", c.phantom);
  b.Connect(actuator->get_value_output_port(), phantom->get_actuator_input_port());
  auto* sensor = b.AddNamedSystem<constraints::SampledCloudSensor>("sensor", c.sensor);
  b.Connect(phantom->get_cloud_output_port(), sensor->get_cloud_input_port());
  auto* field = b.AddNamedSystem<constraints::MetaballField>("field", c.field);
  b.Connect(sensor->get_cloud_output_port(), field->get_cloud_input_port());
  auto* true_field = b.AddNamedSystem<constraints::MetaballField>("true_field", c.field);
  b.Connect(phantom->get_cloud_output_port(), true_field->get_cloud_input_port());

  // Tasks: IF (unknown motion, eq. 17) → x → posture.
  control::ImplicitFunctionTaskLaw::Parameters if_parameters = c.implicit_function;
  if_parameters.use_feed_forward = false;
  auto* if_task =
      b.AddNamedSystem<control::ImplicitFunctionTask>("implicit_function_task", n, if_parameters);
  auto* sampler = b.AddNamedSystem<control::FieldAtToolSampler>("sampler", n);
  b.Connect(robot->get_dynamics_output_port(), sampler->get_dynamics_input_port());
  b.Connect(field->get_field_output_port(), sampler->get_field_input_port());
  b.Connect(robot->get_dynamics_output_port(), if_task->get_dynamics_input_port());
  b.Connect(sampler->get_field_at_tool_output_port(), if_task->get_field_at_tool_input_port());

  const XTaskConfig& x = c.x_task;
  auto* x_reference = b.AddNamedSystem<systems::Sine>(
      "x_reference", Eigen::Vector3d(x.amplitude, 0.0, 0.0),
      Eigen::Vector3d::Constant(two_pi * x.frequency_hz), Eigen::Vector3d::Constant(x.phase),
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
  b.ExportOutput(true_field->get_field_output_port(), "true_field");
  b.ExportOutput(field->get_field_output_port(), "field");
  b.ExportOutput(robot->get_robot_state_output_port(), "robot_state");

  const double threshold = constraints::ImplicitField(c.field).threshold();
  return ExperimentDiagram{b.Build("planar_unknown_motion"), std::move(model), threshold};
}

}  // namespace dac::diagrams
