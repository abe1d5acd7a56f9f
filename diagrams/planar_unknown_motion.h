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

/// The family's arm and controller (planar_scenario.h: planar3.urdf, gravity (0, −9.81, 0))
/// with a surface of unknown motion: phantom (a row of points, normal +y), actuator, sensor
/// (40 Hz), compensation (auto: on where sensor.latency > 0; the paper's runs have none).
struct PlanarUnknownMotionConfig : PlanarControllerConfig, UnknownSurfaceMotion {
  /// The scenario's defaults (the values the example runs with).
  static PlanarUnknownMotionConfig Default();
};

/// The family's options for this config (surface: UnknownSurfaceMotion).
PlanarScenarioConfig ToPlanarScenario(const PlanarUnknownMotionConfig& config);

ExperimentDiagram BuildPlanarUnknownMotion(
    const PlanarUnknownMotionConfig& config,
    const RobotChoice& robot_choice = RobotChoice::SimulatedPlant());

}  // namespace dac::diagrams
