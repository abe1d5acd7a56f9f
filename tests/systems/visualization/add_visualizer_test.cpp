// AddVisualizer: the viewer attached from outside a scene, found by the scene's output names
// (a subsystem's outputs, or what a builder has exported so far): frames are exact copies of the
// scene's outputs, the optional user_force is zero when the scene has none, the clearance comes
// from the scene's true_field when it has one (and only then), a missing source is named.
#include "dac/systems/visualization/add_visualizer.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/constraints/clearance_sensor.h"
#include "visualization_test_support.h"

namespace dac::visualization {
namespace {

using test::Ramp;

struct SceneParts {
  bool user_force = true;
  bool true_field = true;
  bool level_set = true;
};

/// The blocks of a scene added to `b` and exported under the viewer's names: robot_state (q =
/// 0.1·(i+1)·t), tool_position (1·(1,2,3)t), user_force (2·(1,2,3)t), level_set (3t), engaged
/// (t > 0.5), field and true_field (a still blob at the origin).
void AddScene(systems::DiagramBuilder& b, int n, const SceneParts& parts) {
  auto* state = b.AddNamedSystem<test::RampState>("state", n);
  auto* tool = b.AddNamedSystem<Ramp>("tool", 3, 1.0);
  auto* engaged = b.AddNamedSystem<Ramp>("engaged", 1, 1.0);
  auto* field = b.AddNamedSystem<test::SteppedField>("field", test::BlobField(), 1e9, 0.0);
  b.ExportOutput(state->get_output_port(), "robot_state");
  b.ExportOutput(tool->get_output_port(), "tool_position");
  b.ExportOutput(engaged->get_output_port(), "engaged");
  b.ExportOutput(field->get_output_port(), "field");
  if (parts.true_field) b.ExportOutput(field->get_output_port(), "true_field");
  if (parts.level_set) {
    b.ExportOutput(b.AddNamedSystem<Ramp>("level", 1, 3.0)->get_output_port(), "level_set");
  }
  if (parts.user_force) {
    b.ExportOutput(b.AddNamedSystem<Ramp>("force", 3, 2.0)->get_output_port(), "user_force");
  }
}

std::unique_ptr<systems::Diagram> Scene(int n, const SceneParts& parts) {
  systems::DiagramBuilder b;
  AddScene(b, n, parts);
  return b.Build("scene");
}

std::vector<VisualizerFrame> SimulateFrames(const systems::Diagram& diagram,
                                            const Visualizer& viewer, double t) {
  systems::Simulator simulator(diagram);
  simulator.AdvanceTo(t);
  std::vector<VisualizerFrame> frames;
  VisualizerFrame f;
  while (viewer.channel()->TryTakeFrame(&f)) frames.push_back(f);
  return frames;
}

void ExpectCopiesOfTheScene(const std::vector<VisualizerFrame>& frames, double period,
                            bool with_force, bool with_clearance) {
  ASSERT_FALSE(frames.empty());
  const Eigen::Vector3d normal(-1.0, 0.0, 0.0);  // the tool (x ≥ 0) is "through": d < 0
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const VisualizerFrame& f = frames[k];
    const double t = static_cast<double>(k) * period;
    ASSERT_EQ(f.t, t) << k;
    Eigen::Vector3d tool;
    for (int i = 0; i < 3; ++i) {
      tool[i] = Ramp::Value(1.0, i, t);
      EXPECT_EQ(f.tool[i], tool[i]) << k;
      EXPECT_EQ(f.force[i], with_force ? Ramp::Value(2.0, i, t) : 0.0) << k;
      EXPECT_EQ(f.q[i], Ramp::Value(0.1, i, t)) << k;
    }
    EXPECT_EQ(f.level_set, Ramp::Value(3.0, 0, t)) << k;
    EXPECT_EQ(f.engaged, t > 0.5) << k;
    EXPECT_EQ(f.has_clearance, with_clearance) << k;
    if (with_clearance) {
      const auto expected = constraints::MeasureClearance(test::BlobField(), tool, normal);
      EXPECT_EQ(f.clearance, expected.signed_distance) << k;
    }
  }
}

TEST(AddVisualizer, ConnectsASubsystemsOutputsByName) {
  systems::DiagramBuilder outer;
  const auto* scene = outer.AddSystem(Scene(3, {}));
  VisualizerOptions options;
  options.publish_period = 0.1;
  const Visualizer& viewer = AddVisualizer(outer, VisualizerSources::Of(*scene), 3, options,
                                           Eigen::Vector3d(-2.0, 0.0, 0.0));
  const auto diagram = outer.Build("with_viewer");
  ExpectCopiesOfTheScene(SimulateFrames(*diagram, viewer, 0.95), 0.1, true, true);
}

TEST(AddVisualizer, ConnectsWhatABuilderHasExportedSoFar) {
  systems::DiagramBuilder b;
  AddScene(b, 3, {.user_force = false, .true_field = false});
  VisualizerOptions options;
  options.publish_period = 0.1;
  options.with_clearance_input = true;  // overridden: there is no true_field
  const Visualizer& viewer = AddVisualizer(b, VisualizerSources::ExportedBy(b), 3, options);
  const auto diagram = b.Build("deploy_like");
  ExpectCopiesOfTheScene(SimulateFrames(*diagram, viewer, 0.95), 0.1, false, false);
}

TEST(AddVisualizer, AMissingSourceIsNamedWithWhereItWasLookedFor) {
  systems::DiagramBuilder outer;
  const auto* scene = outer.AddSystem(Scene(2, {.level_set = false}));
  EXPECT_THROW(
      {
        try {
          AddVisualizer(outer, VisualizerSources::Of(*scene), 2);
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(),
                       "AddVisualizer: no output 'level_set' in the outputs of 'scene' (the "
                       "viewer needs robot_state, tool_position, field, engaged and level_set)");
          throw;
        }
      },
      std::invalid_argument);
  systems::DiagramBuilder b;
  EXPECT_THROW(AddVisualizer(b, VisualizerSources::ExportedBy(b), 2), std::invalid_argument);
}

}  // namespace
}  // namespace dac::visualization
