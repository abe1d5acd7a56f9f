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

struct PlanarKnownMotionConfig {
  ArmConfig arm;
  /// Points of the surface at rest (a point-cloud file: .xyz/.ply/mesh), in the pose where the
  /// marker is at marker_motion.bias. Default: package://dac/data/wave_template.xyz.
  std::string template_file;
  /// Each point moves as x_i(t) = p_i + marker(t) − marker.bias, marker(t) = a sin(2π f t + φ) + b.
  Sinusoid3 marker_motion;
  constraints::MarkerTemplateOptions markers;
  constraints::ImplicitFieldOptions field;
  control::ImplicitFunctionTaskLaw::Parameters implicit_function;  ///< eq. (15)
  XTaskConfig x_task;
  PostureConfig posture;
  control::TaskHierarchyOptions hierarchy;
  double controller_period = 1e-3;

  static PlanarKnownMotionConfig Default();
};

/// The family's options for this config (surface: KnownSurfaceMotion).
PlanarScenarioConfig ToPlanarScenario(const PlanarKnownMotionConfig& config);

ExperimentDiagram BuildPlanarKnownMotion(
    const PlanarKnownMotionConfig& config,
    const RobotChoice& robot_choice = RobotChoice::SimulatedPlant());

}  // namespace dac::diagrams
