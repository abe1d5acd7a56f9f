// The three experiment examples stop on a bad config (unknown key, wrong type, physically
// meaningless value) with exit code 1 and a message naming the file and the key.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "example_process.h"

namespace dac::experiments {
namespace {

using testing::ExamplePath;
using testing::OutputDir;
using testing::RunProcess;

struct Case {
  const char* example;
  const char* file;  // name, its extension chooses the format
  const char* text;
  const char* key;   // must appear, quoted, in the message
  const char* what;  // and this
};

void ExpectRejected(const Case& c) {
  // One folder per case: ctest runs the cases in parallel.
  const auto dir = OutputDir(std::string("bad_config_") + c.example + "_" + c.key);
  const auto path = dir / c.file;
  std::ofstream(path) << c.text;
  const auto r = RunProcess(ExamplePath(c.example) + " --no-plots --duration 0.01 --out " +
                            (dir / "out").string() + " --config " + path.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(std::string("'") + c.key + "'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(c.what), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(c.file), std::string::npos) << r.output;  // names the file
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "planar_unknown.csv"));
}

TEST(BadConfig, UnknownKeyIsRejectedNamingIt) {
  ExpectRejected(
      {"dac_planar_unknown", "c.yaml", "field:\n  radiu: 0.05\n", "field.radiu", "unknown key"});
  ExpectRejected({"dac_planar_known", "c.json", R"({"x_task": {"amplitud": 0.1}})",
                  "x_task.amplitud", "unknown key"});
  ExpectRejected(
      {"dac_lwr_phantom", "c.yaml", "hand:\n  max_forse: 20\n", "hand.max_forse", "unknown key"});
}

TEST(BadConfig, WrongTypeIsRejectedNamingTheKey) {
  ExpectRejected({"dac_planar_unknown", "c.json", R"({"sensor": {"rate": "fast"}})", "sensor.rate",
                  "must be a number"});
  ExpectRejected({"dac_planar_known", "c.yaml", "arm:\n  initial_positions: 3\n",
                  "arm.initial_positions", "must be a list"});
  ExpectRejected(
      {"dac_lwr_phantom", "c.yaml", "predicted: yes please\n", "predicted", "true or false"});
}

TEST(BadConfig, PhysicallyMeaninglessValueIsRejectedNamingTheKey) {
  ExpectRejected(
      {"dac_planar_unknown", "c.yaml", "field:\n  radius: -0.05\n", "field.radius", "> 0"});
  ExpectRejected(
      {"dac_planar_known", "c.json", R"({"run": {"duration": 0}})", "run.duration", "> 0"});
  ExpectRejected({"dac_lwr_phantom", "c.yaml",
                  "controller:\n  f_engage: 0.1\n  f_disengage: 0.05\n", "controller.f_disengage",
                  "greater than f_engage"});
  ExpectRejected({"dac_lwr_phantom", "c.json", R"({"sensor": {"frame_dropout": 1.5}})",
                  "sensor.frame_dropout", "in [0, 1]"});
  ExpectRejected({"dac_lwr_phantom", "c.json", R"({"field": {"r_min": 0.03}})", "field.r_min",
                  "smaller than radius"});
  // The sampled surface's compensation: a model it does not have, and points it cannot follow.
  ExpectRejected({"dac_planar_unknown", "c.yaml", "compensation:\n  model: kalman\n",
                  "compensation.model", "quasi_periodic"});
  ExpectRejected({"dac_planar_unknown", "c.yaml", "sensor: {latency: 0.05, point_dropout: 0.1}\n",
                  "compensation", "'sensor.point_dropout' must be 0"});
  ExpectRejected({"dac_planar_unknown", "c.yaml", "compensation: {max_margin: 0}\n",
                  "compensation.max_margin", "> 0"});
}

// The effective config a run writes (DIR/<name>.config.json, empty lists for "the default"
// included) is a valid --config: the second run accepts it and writes the same file back.
TEST(BadConfig, TheWrittenConfigIsAcceptedBackUnchanged) {
  for (const char* example : {"dac_planar_unknown", "dac_planar_known", "dac_lwr_phantom"}) {
    const std::string name = std::string(example).substr(4);  // dac_<name>
    const auto dir = OutputDir(std::string("config_round_trip_") + example);
    const std::string common = " --no-plots --duration 0.01 --out ";
    const auto first = RunProcess(ExamplePath(example) + common + (dir / "a").string());
    ASSERT_EQ(first.exit_code, 0) << first.output;
    const auto written = dir / "a" / (name + ".config.json");
    const auto second = RunProcess(ExamplePath(example) + common + (dir / "b").string() +
                                   " --config " + written.string());
    ASSERT_EQ(second.exit_code, 0) << second.output;
    std::ifstream a(written), b(dir / "b" / (name + ".config.json"));
    const std::string text_a((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
    const std::string text_b((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
    EXPECT_FALSE(text_a.empty()) << written;
    EXPECT_EQ(text_a, text_b) << example;
  }
}

TEST(BadConfig, BadCommandLineValuesAreRejected) {
  const auto r = RunProcess(ExamplePath("dac_planar_known") + " --duration -1 --no-plots");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--duration"), std::string::npos) << r.output;
  const auto p = RunProcess(ExamplePath("dac_lwr_phantom") + " --predicted --unpredicted");
  EXPECT_NE(p.exit_code, 0) << p.output;
}

}  // namespace
}  // namespace dac::experiments
