#pragma once
/// AddVisualizer — attaches the browser viewer's Visualizer to a diagram being built, from
/// outside the scenario that made it (as Drake's MeshcatVisualizer::AddToBuilder): one function
/// for a simulated experiment and for the deployment on the robot.
///
///   sources (output ports by name) → "viewer" (Visualizer)
///     robot_state, tool_position, field, engaged, level_set   required
///     user_force   optional: without it a zero vector[3] ("viewer_no_force")
///     true_field   optional: with it a ClearanceSensor ("viewer_clearance": the tool's distance
///                  to the true surface, signed by `surface_normal`) feeds the viewer's clearance
///
/// The sources are found by name either among a subsystem's outputs (VisualizerSources::Of, e.g.
/// an experiment Diagram added to an outer builder) or among the outputs the builder has exported
/// so far (VisualizerSources::ExportedBy, e.g. inside a scenario builder's extension hook). A
/// required source that is missing throws std::invalid_argument naming it and where it was looked
/// for. The added blocks have no event of their own besides the Visualizer's publish, so the
/// run's other blocks compute the same numbers with or without a viewer.

#include <string>

#include <Eigen/Core>

#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/visualization/visualizer.h"

namespace dac::visualization {

struct VisualizerSources {
  const systems::OutputPort* robot_state = nullptr;
  const systems::OutputPort* tool_position = nullptr;
  const systems::OutputPort* field = nullptr;
  const systems::OutputPort* engaged = nullptr;
  const systems::OutputPort* level_set = nullptr;
  const systems::OutputPort* user_force = nullptr;  ///< null: zero
  const systems::OutputPort* true_field = nullptr;  ///< null: no clearance
  std::string where;                                ///< for messages, e.g. "diagram 'lwr'"

  /// The outputs of `scene` with those names.
  static VisualizerSources Of(const systems::System& scene);
  /// The outputs `builder` has exported under those names so far.
  static VisualizerSources ExportedBy(const systems::DiagramBuilder& builder);
};

/// Adds and connects the Visualizer (and the blocks above) to `builder`; returns it. `options`'s
/// with_clearance_input is set from sources.true_field.
Visualizer& AddVisualizer(systems::DiagramBuilder& builder, const VisualizerSources& sources,
                          int num_joints, VisualizerOptions options = {},
                          const Eigen::Vector3d& surface_normal = Eigen::Vector3d::Zero());

}  // namespace dac::visualization
