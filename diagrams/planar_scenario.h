#pragma once
/// BuildPlanarScenario — the paper's 2D simulations (§IV.A): a planar 3-link arm whose end
/// effector is held on a moving surface by the implicit-function (IF) task, while its x
/// coordinate follows a sinusoid and the remaining freedom is pulled to a posture. The two
/// scenarios of the family differ only in how the controller knows the surface:
///
///   KnownSurfaceMotion (Figs. 4–5, eq. 15–16 with feed-forward of the surface's normal velocity
///   and acceleration): diagram "planar_known_motion"
///     marker_motion (Sine, [x y z] of one marker, with its velocity and acceleration)
///          → surface (MarkerTemplateSource: the template and its frame motion)
///          → field (MetaballField with a frame_motion input: the template's index is built
///            once, not at every tick); the field is the truth here: exported as both "field"
///            and "true_field"
///   UnknownSurfaceMotion (Figs. 2–3, eq. 17): diagram "planar_unknown_motion"
///     actuator (Sine) → phantom (PhantomDynamics: the moving surface, a row of points in z = 0)
///          phantom.cloud → sensor (SampledCloudSensor, 40 Hz) → field (MetaballField)
///          phantom.cloud → true_field (MetaballField; measurement only)
///     compensated (compensation: on, or auto — the default — with sensor.latency > 0):
///          sensor → predictor (CloudMotionPredictor) → field, predictor → margin → field's
///          threshold (AddCompensatedCloudField); eq. 15 with the prediction's rates as
///          feed-forward (compensation.feed_forward); exports "compensation_status"
///
/// and, for both:
///   robot.dynamics, field → sampler (FieldAtToolSampler) → implicit_function_task
///   x_reference (Sine) → x_target (Multiplexer [x; ẋ; ẍ]) → x_task (CartesianTask, x axis)
///   posture_target → posture_task (PostureTask)
///   task_hierarchy (TaskHierarchy: IF → x → posture, eq. 19–20) → torque_hold (ZeroOrderHold,
///        controller period) → robot.torque;  no_hand (zero) → robot.tool_force
///   if_state (Demultiplexer of the IF task's state) → "engaged"
///
/// The robot is `robot_choice` (the simulated plant by default). Exports the experiment ports of
/// experiment_diagram.h.

#include <string>
#include <variant>

#include "dac/diagrams/experiment_diagram.h"
#include "dac/diagrams/surface_compensation.h"
#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/marker_template_source.h"
#include "dac/systems/constraints/phantom_dynamics.h"
#include "dac/systems/constraints/sampled_cloud_sensor.h"
#include "dac/systems/control/implicit_function_task_law.h"
#include "dac/systems/control/task_hierarchy_solver.h"

namespace dac::diagrams {

/// The surface's motion is known to the controller (eq. 15–16): the points of a template move
/// with one marker on sinusoids, x_i(t) = p_i + marker(t) − marker.bias, and the field carries
/// their velocity and acceleration (∂f/∂t, ∂²f/∂t² of eq. 16).
struct KnownSurfaceMotion {
  /// Points of the surface at rest (a point-cloud file: .xyz/.ply/mesh), in the pose where the
  /// marker is at marker_motion.bias.
  std::string template_file;
  /// marker(t) = a sin(2π f t + φ) + b.
  Sinusoid3 marker_motion;
  /// velocity_input and acceleration_input are set by the builder (the feed-forward needs both).
  constraints::MarkerTemplateOptions markers;
};

/// The surface's motion is unknown to the controller (eq. 17): a phantom moved by an actuator,
/// seen only through a sensor that samples its points.
struct UnknownSurfaceMotion {
  constraints::PhantomOptions phantom;            ///< the surface: a row of points
  Sinusoid1 actuator;                             ///< the phantom's actuator displacement (m)
  constraints::SampledCloudSensorOptions sensor;  ///< e.g. 40 Hz
  /// Latency compensation of the sampled surface (by default wherever sensor.latency > 0);
  /// needs every point in every frame (sensor.point_dropout = 0).
  CompensationConfig compensation;
};

/// What every scenario of the family has besides its surface: the arm and the controller.
struct PlanarControllerConfig {
  ArmConfig arm;
  constraints::ImplicitFieldOptions field;
  /// eq. (15) or (17); use_feed_forward is set by the builder from `surface` (on for the known
  /// motion, off for the unknown one).
  control::ImplicitFunctionTaskLaw::Parameters implicit_function;
  XTaskConfig x_task;
  PostureConfig posture;
  control::TaskHierarchyOptions hierarchy;
  double controller_period = 1e-3;  ///< s: the torque's zero-order hold
};

struct PlanarScenarioConfig : PlanarControllerConfig {
  std::variant<KnownSurfaceMotion, UnknownSurfaceMotion> surface;
};

/// Builds the diagram of the planar family. Throws std::invalid_argument naming the config key
/// (arm.urdf, arm.initial_positions, posture.target, template_file) or the option a block
/// rejects.
ExperimentDiagram BuildPlanarScenario(
    const PlanarScenarioConfig& config,
    const RobotChoice& robot_choice = RobotChoice::SimulatedPlant());

}  // namespace dac::diagrams
