// BuildPlanarScenario — the planar family's one builder: the surface option decides the blocks
// that make the controller's field (the known motion: marker → template → field, which is also the
// truth; the unknown one: actuator → phantom → 40 Hz sensor → field, and a separate true field)
// and the IF law (feed-forward, eq. 15, for the known motion only, whatever the config says);
// everything else is the same wiring. BuildPlanarKnownMotion / BuildPlanarUnknownMotion are the
// family's builder with their config translated (checked on the diagrams' DOT text).
#include "dac/diagrams/planar_scenario.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "dac/diagrams/planar_known_motion.h"
#include "dac/diagrams/planar_unknown_motion.h"
#include "dac/systems/control/implicit_function_task.h"

namespace dac::diagrams {
namespace {

using ::testing::ElementsAreArray;
using ::testing::HasSubstr;

std::vector<std::string> OutputNames(const systems::Diagram& diagram) {
  std::vector<std::string> names;
  for (int i = 0; i < diagram.num_output_ports(); ++i) {
    names.push_back(diagram.get_output_port(i).get_name());
  }
  return names;
}

bool UsesFeedForward(const systems::Diagram& diagram) {
  const auto& task = dynamic_cast<const control::ImplicitFunctionTask&>(
      diagram.GetSubsystemByName("implicit_function_task"));
  return task.law().parameters().use_feed_forward;
}

// Whether "field" and "true_field" are the same block's output: the same cached value.
bool TrueFieldIsTheControllersField(const systems::Diagram& diagram) {
  const auto context = diagram.CreateDefaultContext();
  return &diagram.GetOutputPort("field").Eval<constraints::ImplicitField>(*context) ==
         &diagram.GetOutputPort("true_field").Eval<constraints::ImplicitField>(*context);
}

TEST(PlanarScenario, KnownMotionMovesTheTemplateAndFeedsTheMotionForward) {
  PlanarScenarioConfig config = ToPlanarScenario(PlanarKnownMotionConfig::Default());
  config.implicit_function.use_feed_forward = false;  // the surface decides
  const ExperimentDiagram e = BuildPlanarScenario(config);
  const systems::Diagram& d = *e.diagram;
  EXPECT_EQ(d.get_name(), "planar_known_motion");
  for (const char* block : {"marker_motion", "surface", "field"}) {
    EXPECT_TRUE(d.HasSubsystemNamed(block)) << block;
  }
  for (const char* block : {"actuator", "phantom", "sensor", "true_field"}) {
    EXPECT_FALSE(d.HasSubsystemNamed(block)) << block;
  }
  EXPECT_THAT(OutputNames(d), ElementsAreArray(kExperimentOutputs));
  EXPECT_TRUE(UsesFeedForward(d));
  EXPECT_TRUE(TrueFieldIsTheControllersField(d));
}

TEST(PlanarScenario, UnknownMotionIsTheSampledPhantomWithoutFeedForward) {
  PlanarScenarioConfig config = ToPlanarScenario(PlanarUnknownMotionConfig::Default());
  config.implicit_function.use_feed_forward = true;  // the surface decides
  const ExperimentDiagram e = BuildPlanarScenario(config);
  const systems::Diagram& d = *e.diagram;
  EXPECT_EQ(d.get_name(), "planar_unknown_motion");
  for (const char* block : {"actuator", "phantom", "sensor", "field", "true_field"}) {
    EXPECT_TRUE(d.HasSubsystemNamed(block)) << block;
  }
  for (const char* block : {"marker_motion", "surface"}) {
    EXPECT_FALSE(d.HasSubsystemNamed(block)) << block;
  }
  EXPECT_THAT(OutputNames(d), ElementsAreArray(kExperimentOutputs));
  EXPECT_FALSE(UsesFeedForward(d));
  EXPECT_FALSE(TrueFieldIsTheControllersField(d));
}

TEST(PlanarScenario, BothSurfacesShareTheTaskWiring) {
  const ExperimentDiagram known =
      BuildPlanarScenario(ToPlanarScenario(PlanarKnownMotionConfig::Default()));
  const ExperimentDiagram unknown =
      BuildPlanarScenario(ToPlanarScenario(PlanarUnknownMotionConfig::Default()));
  for (const char* block :
       {"robot", "sampler", "implicit_function_task", "x_reference", "x_target", "x_task",
        "posture_target", "posture_task", "task_hierarchy", "torque_hold", "no_hand", "if_state"}) {
    EXPECT_TRUE(known.diagram->HasSubsystemNamed(block)) << block;
    EXPECT_TRUE(unknown.diagram->HasSubsystemNamed(block)) << block;
  }
  EXPECT_EQ(known.diagram->num_subsystems(), 15);
  EXPECT_EQ(unknown.diagram->num_subsystems(), 17);
}

TEST(PlanarScenario, TheScenarioBuildersAreTheFamilysBuilderWithTheirConfig) {
  EXPECT_EQ(BuildPlanarKnownMotion(PlanarKnownMotionConfig::Default()).diagram->GetGraphvizString(),
            BuildPlanarScenario(ToPlanarScenario(PlanarKnownMotionConfig::Default()))
                .diagram->GetGraphvizString());
  EXPECT_EQ(
      BuildPlanarUnknownMotion(PlanarUnknownMotionConfig::Default()).diagram->GetGraphvizString(),
      BuildPlanarScenario(ToPlanarScenario(PlanarUnknownMotionConfig::Default()))
          .diagram->GetGraphvizString());
}

TEST(PlanarScenario, AnUnreadableTemplateFileIsNamed) {
  PlanarKnownMotionConfig config = PlanarKnownMotionConfig::Default();
  config.template_file = "/nonexistent/surface.xyz";
  try {
    BuildPlanarKnownMotion(config);
    FAIL() << "a missing template file was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("planar_known_motion: 'template_file'"));
  }
}

}  // namespace
}  // namespace dac::diagrams
