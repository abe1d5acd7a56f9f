#pragma once
/// BuildLwrPhantom — the paper's hands-on experiment (§III.D, §IV.B, Figs. 6–7) in simulation:
/// a KUKA LWR 4+ under the two-state hands-on controller, a gel phantom whose surface moves
/// ≈ 1 cm at ≈ 0.45 Hz, and a simulated operator whose hand brings the tool to the surface,
/// pushes into it (up to 20 N), slides along it, then pulls away.
///
///   actuator (Sine) → phantom (PhantomDynamics: surface points with velocities, accelerations)
///   predicted   (eq. 15): phantom.cloud → field (MetaballField)
///   unpredicted (eq. 17): phantom.markers → surface (MarkerTemplateSource: the phantom's rest
///                         surface moved rigidly with the two markers) → sensor
///                         (SampledCloudSensor, 40 Hz, its latency) → field (MetaballField)
///     compensated (compensation: on, or auto — the default — with sensor.latency > 0): sensor →
///                         predictor
///                         (SurfaceMotionPredictor: the surface predicted from its capture time
///                         to now, with rates) → field, and predictor.uncertainty → margin
///                         (UncertaintyMargin) → field.threshold (surface_compensation.h); the
///                         controller then uses eq. (15) on the prediction
///   actuator → true_surface (PhantomDynamics, same dynamics, finer points) → true_field
///                         (measurement of the clearance only)
///   robot.dynamics, robot.robot_state, field → controller (HandsOnController: free ↔
///        constrained on the level set, witness-located) → torque_hold → robot.torque
///   hand_path (TrajectorySource [x; ẋ; ẍ] of the hand) → hand_target (Multiplexer) →
///        hand (OperatorHand, spring-damper saturated at max_force) → robot.tool_force
///
/// Exports the experiment ports (experiment_diagram.h): "engaged" is the controller's mode,
/// "target_position" the hand, "user_force" the hand's force.
///
/// The plant section (PlantConfig, plant_effects.h) makes the simulated arm differ from the
/// controller's model: the robot block comes from `robot_choice` given the plant's model (the
/// scenario's URDF with perturbed inertials, when asked), the controller then reads the nominal
/// model's dynamics ("controller_model"), and friction, torque noise and a jittered command hold
/// sit between the controller and robot.torque. With the defaults none of this is added.

#include <vector>

#include "dac/diagrams/experiment_diagram.h"
#include "dac/diagrams/plant_effects.h"
#include "dac/diagrams/surface_compensation.h"
#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/marker_template_source.h"
#include "dac/systems/constraints/phantom_dynamics.h"
#include "dac/systems/constraints/sampled_cloud_sensor.h"
#include "dac/systems/control/hands_on_controller.h"
#include "dac/systems/control/operator_hand_law.h"
#include "dac/systems/framework/option_fields.h"

namespace dac::diagrams {

/// The operator's hand: a path through waypoints, and the spring-damper to the tool.
struct HandConfig {
  std::vector<double> times;   ///< s, strictly increasing, ≥ 2
  Eigen::Matrix3Xd positions;  ///< hand position at each time (m)
  bool cubic = false;          ///< cubic spline with zero end velocities; else piecewise linear
  control::OperatorHandLaw::Parameters spring{
      .stiffness = 500.0, .damping = 50.0, .max_force = 20.0};
};

/// The fields of HandConfig, their ranges and rules (option_fields.h): waypoints as [[t, x, y,
/// z], ...], cubic, and the spring's stiffness, damping and max_force.
template <class V>
void VisitFields(V& v, HandConfig& h) {
  Eigen::MatrixXd waypoints(4, static_cast<Eigen::Index>(h.times.size()));
  for (Eigen::Index i = 0; i < waypoints.cols(); ++i) {
    waypoints(0, i) = h.times[static_cast<std::size_t>(i)];
    waypoints.block(1, i, 3, 1) = h.positions.col(i);
  }
  v.Matrix("waypoints", waypoints, 4);
  v.Check(waypoints.cols() >= 2, "waypoints", "needs at least 2 waypoints [t, x, y, z]");
  for (Eigen::Index i = 1; i < waypoints.cols(); ++i) {
    v.Check(waypoints(0, i) > waypoints(0, i - 1), "waypoints",
            "times must increase strictly (waypoint " + std::to_string(i) + ")");
  }
  h.times.clear();
  for (Eigen::Index i = 0; i < waypoints.cols(); ++i) h.times.push_back(waypoints(0, i));
  h.positions = waypoints.bottomRows(3);
  v.Boolean("cubic", h.cubic);
  VisitFields(v, h.spring);
}

struct LwrPhantomConfig {
  ArmConfig arm;  ///< lwr4plus.urdf, gravity (0, 0, −9.81)
  constraints::PhantomOptions phantom;
  Sinusoid1 actuator;            ///< ≈ 1 cm at 0.45 Hz
  double truth_spacing = 0.002;  ///< point spacing of the true surface used for the clearance (m)
  bool predicted = false;        ///< true: eq. (15) on the phantom's motion; false: eq. (17)
  constraints::MarkerTemplateOptions markers;
  constraints::SampledCloudSensorOptions sensor;
  /// Latency compensation of the sensed surface (unpredicted only; by default wherever
  /// sensor.latency > 0); needs corresponding points (sensor.point_dropout = 0).
  CompensationConfig compensation;
  constraints::ImplicitFieldOptions field;
  control::HandsOnControllerOptions controller;
  HandConfig hand;
  double controller_period = 1e-3;
  PlantConfig plant;  ///< model mismatch and drive effects of the simulated arm; default: none

  static LwrPhantomConfig Default();
};

/// `robot_choice` makes the robot from the plant's model; for plant.dynamics = kSimbody it must
/// not make a MultibodyPlant (PlantRobotChoice(config.plant), plant_effects.h, makes the right
/// one).
ExperimentDiagram BuildLwrPhantom(const LwrPhantomConfig& config,
                                  const RobotChoice& robot_choice = RobotChoice::SimulatedPlant());

}  // namespace dac::diagrams
