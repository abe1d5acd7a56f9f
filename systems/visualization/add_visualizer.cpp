#include "dac/systems/visualization/add_visualizer.h"

#include <stdexcept>
#include <string_view>

#include "dac/systems/constraints/clearance_sensor.h"
#include "dac/systems/primitives/constant_vector_source.h"

namespace dac::visualization {

namespace {

template <class Find>
VisualizerSources FindSources(Find&& find, std::string where) {
  VisualizerSources s;
  s.robot_state = find("robot_state");
  s.tool_position = find("tool_position");
  s.field = find("field");
  s.engaged = find("engaged");
  s.level_set = find("level_set");
  s.user_force = find("user_force");
  s.true_field = find("true_field");
  s.where = std::move(where);
  return s;
}

const systems::OutputPort& Required(const systems::OutputPort* port, std::string_view name,
                                    const VisualizerSources& sources) {
  if (port == nullptr) {
    throw std::invalid_argument("AddVisualizer: no output '" + std::string(name) + "' in " +
                                sources.where +
                                " (the viewer needs robot_state, tool_position, field, engaged "
                                "and level_set)");
  }
  return *port;
}

}  // namespace

VisualizerSources VisualizerSources::Of(const systems::System& scene) {
  return FindSources(
      [&scene](std::string_view name) {
        return scene.HasOutputPort(name) ? &scene.GetOutputPort(name) : nullptr;
      },
      "the outputs of '" + scene.get_name() + "'");
}

VisualizerSources VisualizerSources::ExportedBy(const systems::DiagramBuilder& builder) {
  return FindSources([&builder](std::string_view name) { return builder.FindExportedOutput(name); },
                     "the builder's exported outputs");
}

Visualizer& AddVisualizer(systems::DiagramBuilder& builder, const VisualizerSources& sources,
                          int num_joints, VisualizerOptions options,
                          const Eigen::Vector3d& surface_normal) {
  const auto& robot_state = Required(sources.robot_state, "robot_state", sources);
  const auto& tool_position = Required(sources.tool_position, "tool_position", sources);
  const auto& field = Required(sources.field, "field", sources);
  const auto& engaged = Required(sources.engaged, "engaged", sources);
  const auto& level_set = Required(sources.level_set, "level_set", sources);
  options.with_clearance_input = sources.true_field != nullptr;
  auto* viewer = builder.AddNamedSystem<Visualizer>("viewer", num_joints, options);
  builder.Connect(robot_state, viewer->get_robot_state_input_port());
  builder.Connect(tool_position, viewer->get_tool_position_input_port());
  builder.Connect(field, viewer->get_field_input_port());
  builder.Connect(engaged, viewer->get_engaged_input_port());
  builder.Connect(level_set, viewer->get_level_set_input_port());
  if (sources.user_force != nullptr) {
    builder.Connect(*sources.user_force, viewer->get_user_force_input_port());
  } else {
    auto* zero = builder.AddNamedSystem<systems::ConstantVectorSource>(
        "viewer_no_force", Eigen::VectorXd(Eigen::Vector3d::Zero()));
    builder.Connect(zero->get_output_port(), viewer->get_user_force_input_port());
  }
  if (sources.true_field != nullptr) {
    // Evaluated only by the viewer's publishes: no event, no integrator stop of its own.
    auto* clearance =
        builder.AddNamedSystem<constraints::ClearanceSensor>("viewer_clearance", surface_normal);
    builder.Connect(*sources.true_field, clearance->get_true_field_input_port());
    builder.Connect(tool_position, clearance->get_tool_position_input_port());
    builder.Connect(clearance->get_clearance_output_port(), viewer->get_clearance_input_port());
  }
  return *viewer;
}

}  // namespace dac::visualization
