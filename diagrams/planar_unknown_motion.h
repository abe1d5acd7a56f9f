#pragma once
/// BuildPlanarUnknownMotion — the paper's first 2D simulation (§IV.A, Figs. 2–3): a planar
/// 3-link arm whose end effector is held on a moving surface that it sees only through a sensor
/// sampling at 40 Hz (unknown motion, eq. 17), while its x coordinate follows a sinusoid and the
/// remaining freedom is pulled to the zero posture.
///
/// The diagram is the planar family's with an UnknownSurfaceMotion (planar_scenario.h: blocks,
/// ports and wiring): actuator → phantom → sensor (40 Hz) → field, and phantom → true_field
/// (measurement only).

#include "dac/diagrams/planar_scenario.h"

namespace dac::diagrams {

struct PlanarUnknownMotionConfig {
  ArmConfig arm;                                  ///< planar3.urdf, gravity (0, −9.81, 0)
  constraints::PhantomOptions phantom;            ///< the surface: a row of points, normal +y
  Sinusoid1 actuator;                             ///< the phantom's actuator displacement (m)
  constraints::SampledCloudSensorOptions sensor;  ///< 40 Hz
  /// Latency compensation of the sampled surface: auto (on where sensor.latency > 0; the
  /// paper's runs have none), off, or a model (planar_scenario.h).
  CompensationConfig compensation;
  constraints::ImplicitFieldOptions field;
  control::ImplicitFunctionTaskLaw::Parameters implicit_function;  ///< eq. (17)
  XTaskConfig x_task;
  PostureConfig posture;
  control::TaskHierarchyOptions hierarchy;
  double controller_period = 1e-3;  ///< s: the torque's zero-order hold

  /// The scenario's defaults (the values the example runs with).
  static PlanarUnknownMotionConfig Default();
};

/// The family's options for this config (surface: UnknownSurfaceMotion).
PlanarScenarioConfig ToPlanarScenario(const PlanarUnknownMotionConfig& config);

ExperimentDiagram BuildPlanarUnknownMotion(
    const PlanarUnknownMotionConfig& config,
    const RobotChoice& robot_choice = RobotChoice::SimulatedPlant());

}  // namespace dac::diagrams
