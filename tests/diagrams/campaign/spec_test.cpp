// CampaignSpec (ParseSpec) and Campaign's validation: every bad spec stops before any run,
// with a message naming the spec file and the key at fault.
#include "dac/diagrams/campaign/spec.h"

#include <gtest/gtest.h>

#include "dac/diagrams/campaign/campaign.h"

namespace dac::campaign {
namespace {

const char* kGood = R"(name: study
scenario: planar_known
base: {run: {duration: 0.5}}
parameters:
  x_task.amplitude: {range: [0.05, 0.1]}
  field.radius: {values: [0.05, 0.06]}
design: {type: latin_hypercube, points: 4}
seeds: 2
seed: 7
metrics: [min_clearance_m, penetration]
failure: {metric: min_clearance_m, below: 0.001}
)";

experiments::ConfigTree Tree(const std::string& yaml) {
  return experiments::ParseConfigText(yaml, "yaml", "spec.yaml");
}

// Replaces the line starting with `prefix` in kGood by `line` (or removes it if empty).
std::string With(const std::string& prefix, const std::string& line,
                 const std::string& text = kGood) {
  std::string out;
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    const std::string l = text.substr(begin, end - begin);
    if (l.rfind(prefix, 0) == 0) {
      if (!line.empty()) out += line + "\n";
    } else {
      out += l + "\n";
    }
    begin = end + 1;
  }
  return out;
}

// Parses and validates (no run); returns the error message ("" if none).
std::string ErrorOf(const std::string& yaml) {
  try {
    const Campaign c(ParseSpec(Tree(yaml)));
    return "";
  } catch (const experiments::ConfigError& e) {
    return e.what();
  }
}

void ExpectError(const std::string& yaml, const std::string& key, const std::string& words) {
  const std::string e = ErrorOf(yaml);
  ASSERT_FALSE(e.empty()) << "accepted:\n" << yaml;
  EXPECT_NE(e.find("spec.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'" + key + "'"), std::string::npos) << e;
  EXPECT_NE(e.find(words), std::string::npos) << e;
}

TEST(CampaignSpec, GoodSpecParsesWithItsValues) {
  const Campaign c(ParseSpec(Tree(kGood)));
  EXPECT_EQ(c.spec().name, "study");
  EXPECT_EQ(c.design().size(), 4u);
  EXPECT_EQ(c.num_runs(), 8u);
  EXPECT_EQ(c.spec().metrics, (std::vector<std::string>{"min_clearance_m", "penetration"}));
  EXPECT_FALSE(c.spec().parameters[0].integer);
}

TEST(CampaignSpec, DefaultMetricsAndFailureRule) {
  const CampaignSpec s = ParseSpec(Tree(With("failure", "", With("metrics", ""))));
  EXPECT_EQ(s.metrics, DefaultMetrics());
  EXPECT_EQ(s.failure.metric, "min_clearance_m");
  EXPECT_TRUE(s.failure.below);
}

TEST(CampaignSpec, StructuralErrorsNameTheKey) {
  ExpectError(std::string(kGood) + "colour: red\n", "colour", "unknown key");
  ExpectError(With("name", ""), "name", "is required");
  ExpectError(With("name", "name: a/b"), "name", "file stem");
  ExpectError(With("scenario", "scenario: moon_landing"), "scenario", "unknown scenario");
  ExpectError(With("  x_task", "  x_task.amplitude: {range: []}"),
              "parameters.x_task.amplitude.range", "empty");
  ExpectError(With("  x_task", "  x_task.amplitude: {range: [0.1, 0.05]}"),
              "parameters.x_task.amplitude.range", "greater than upper");
  ExpectError(With("  x_task", "  x_task.amplitude: {range: [0.1, 0.1]}"),
              "parameters.x_task.amplitude.range", "empty");
  ExpectError(With("  x_task", "  x_task.amplitude: {range: [0.1, fast]}"),
              "parameters.x_task.amplitude.range[1]", "must be a number");
  ExpectError(With("  field", "  field.radius: {values: []}"), "parameters.field.radius.values",
              "empty list");
  ExpectError(With("  field", "  field.radius: {range: [0.05, 0.06], values: [0.05]}"),
              "parameters.field.radius", "exactly one");
  ExpectError(With("design", "design: {type: sobol, points: 4}"), "design.type", "must be one of");
  ExpectError(With("design", "design: {type: random, points: 0}"), "design.points", ">= 1");
  ExpectError(With("design", "design: {type: random, points: 2.5}"), "design.points",
              "must be an integer");
  ExpectError(With("design", "design: {type: grid}"), "parameters.x_task.amplitude",
              "needs levels");
  ExpectError(With("seeds", "seeds: 0"), "seeds", ">= 1");
  ExpectError(With("seeds", "seeds: 1.5"), "seeds", "must be an integer");
  ExpectError(With("metrics", "metrics: [min_clearance_m, happiness]"), "metrics[1]",
              "unknown metric");
  ExpectError(With("failure", "failure: {metric: time_inside_s, below: 0}"), "failure.metric",
              "not one of the campaign's metrics");
  ExpectError(std::string(kGood) + "map: [field.radius]\n", "map", "two parameter keys");
  ExpectError(std::string(kGood) + "map: [field.radius, hand.max_force]\n", "map[1]",
              "is not a parameter");
  ExpectError(std::string(kGood) + "map: [field.radius, field.radius]\n", "map", "two different");
}

TEST(CampaignSpec, MapNamesTheFailureMapsAxes) {
  const CampaignSpec s =
      ParseSpec(Tree(std::string(kGood) + "map: [x_task.amplitude, field.radius]\n"));
  EXPECT_EQ(s.map, (std::vector<std::string>{"x_task.amplitude", "field.radius"}));
  EXPECT_TRUE(ParseSpec(Tree(kGood)).map.empty());
}

TEST(CampaignSpec, ScenarioErrorsFromTheDryRunNameTheConfigKey) {
  // A key the scenario does not have.
  ExpectError(With("  field", "  field.radiuss: {values: [0.05]}"), "field.radiuss", "unknown key");
  // Values out of the key's range or of the wrong type, on some point of the design.
  ExpectError(With("  field", "  field.radius: {values: [0.05, -1]}"), "field.radius",
              "must be > 0");
  ExpectError(With("  field", "  field.radius: {values: [0.05, wide]}"), "field.radius",
              "must be a number");
  // A base key the scenario does not have, with its line in the spec.
  ExpectError(With("base", "base: {run: {durations: 0.5}}"), "run.durations", "line 3");
}

TEST(CampaignSpec, SeedKeyAsParameterIsRefused) {
  const std::string yaml = R"(name: s
scenario: planar_unknown
parameters:
  sensor.seed: {values: [1, 2]}
design: {type: random, points: 2}
)";
  const std::string e = ErrorOf(yaml);
  EXPECT_NE(e.find("'parameters.sensor.seed'"), std::string::npos) << e;
  EXPECT_NE(e.find("set by the campaign"), std::string::npos) << e;
}

}  // namespace
}  // namespace dac::campaign
