#pragma once
/// BuildPlanarKnownMotion — the paper's second 2D simulation (§IV.A, Figs. 4–5): the constraint
/// points move on known sinusoids in x and y, and the controller uses that motion (eq. 15–16,
/// feed-forward of the surface's normal velocity and acceleration); the end effector's x follows
/// a sinusoid and the remaining freedom is pulled to the zero posture, as in the unknown case.
///
///   marker_motion (Sine, [x y z] of one marker, with its velocity)
///        → surface (MarkerTemplateSource: the template and its frame motion, translated with
///          the marker, with velocity and acceleration) → field (MetaballField with a
///          frame_motion input: the template's index is built once) → implicit_function_task
///   (the field is the truth here: it is exported as both "field" and "true_field")
///   x_reference → x_target → x_task; posture_target → posture_task;
///   task_hierarchy (IF → x → posture) → torque_hold → robot.torque; no_hand → robot.tool_force
///
/// The frame motion carries the marker's acceleration too, so ∂²f/∂t² of eq. (16) is complete
/// (without it the level set overshot by 16 %; with it 0.6 %).

#include "dac/diagrams/experiment_diagram.h"
#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/marker_template_source.h"
#include "dac/systems/control/implicit_function_task_law.h"
#include "dac/systems/control/task_hierarchy_solver.h"

namespace dac::diagrams {

struct PlanarKnownMotionConfig {
  ArmConfig arm;
  /// Points of the surface at rest (a point-cloud file: .xyz/.ply/mesh), in the pose where the
  /// marker is at marker_motion.bias.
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

ExperimentDiagram BuildPlanarKnownMotion(
    const PlanarKnownMotionConfig& config,
    const RobotChoice& robot_choice = RobotChoice::SimulatedPlant());

}  // namespace dac::diagrams
