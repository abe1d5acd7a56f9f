#pragma once
/// BuildPlanarKnownMotion — the paper's second 2D simulation (§IV.A, Figs. 4–5): the constraint
/// points move on known sinusoids in x and y, and the controller uses that motion (eq. 15–16,
/// feed-forward of the surface's normal velocity and acceleration); the end effector's x follows
/// a sinusoid and the remaining freedom is pulled to the zero posture, as in the unknown case.
///
/// The diagram is the planar family's with a KnownSurfaceMotion (planar_scenario.h: blocks,
/// ports and wiring): marker_motion → surface (the template and its frame motion) → field,
/// exported as both "field" and "true_field".
///
/// The frame motion carries the marker's acceleration too, so ∂²f/∂t² of eq. (16) is complete:
/// without it the level set overshoots by 16 %, with it by 0.6 %.

#include "dac/diagrams/planar_scenario.h"

namespace dac::diagrams {

/// The family's arm and controller (planar_scenario.h) with a known surface motion:
/// template_file (default package://dac/data/wave_template.xyz), marker_motion, markers.
struct PlanarKnownMotionConfig : PlanarControllerConfig, KnownSurfaceMotion {
  static PlanarKnownMotionConfig Default();
};

/// The family's options for this config (surface: KnownSurfaceMotion).
PlanarScenarioConfig ToPlanarScenario(const PlanarKnownMotionConfig& config);

ExperimentDiagram BuildPlanarKnownMotion(
    const PlanarKnownMotionConfig& config,
    const RobotChoice& robot_choice = RobotChoice::SimulatedPlant());

}  // namespace dac::diagrams
