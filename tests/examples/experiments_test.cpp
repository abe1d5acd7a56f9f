// The paper's experiments, run as the user runs them (the example executables), checked from the
// CSV and the summary they write against what §IV reports (with the scenarios' default configs):
//   known motion (Figs. 4-5)    the level set settles to |f| < 1 % of T, overshoot under 5 %
//   unknown motion (Figs. 2-3)  after every 40 Hz sensor update the level-set error decays, and
//                               x tracks its sinusoid with RMS <= 1 mm
//   LWR phantom (Figs. 6-7)     engage and disengage at the level-set thresholds, the tool never
//                               reaches the true tissue surface (even under the 20 N push), and
//                               the engaged level-set error is smaller with the known motion
//                               (eq. 15) than with the 40 Hz markers (eq. 17)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dac/diagrams/experiments/run_log.h"
#include "example_process.h"

namespace dac::experiments {
namespace {

using testing::ExamplePath;
using testing::OutputDir;
using testing::RunProcess;

struct ExampleRun {
  RunLog log;
  nlohmann::json summary;
};

ExampleRun RunExample(const std::string& example, const std::string& name, const std::string& args,
                      const std::string& test) {
  const auto dir = OutputDir(test);
  const auto r =
      RunProcess(ExamplePath(example) + " --no-plots --out " + dir.string() + " " + args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  ExampleRun run;
  run.log = RunLog::ReadCsv(dir / (name + ".csv"));
  std::ifstream(dir / (name + ".summary.json")) >> run.summary;
  return run;
}

TEST(ExampleProcess, WritesTheDiagramPictureItRendersMeanwhileAndSaysWhereItsTimeWent) {
  // The diagram's picture is rendered by `dot` while the run simulates; the process still ends
  // with it written (a PNG), and the summary gives the wall time of each phase.
  const auto dir = OutputDir("process_phases");
  const auto r = RunProcess(ExamplePath("dac_planar_unknown") +
                            " --no-plots --duration 0.5 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("process phases (s): build_and_simulate"), std::string::npos) << r.output;
  ExampleRun run;
  std::ifstream(dir / "planar_unknown.summary.json") >> run.summary;
  std::ifstream png(dir / "planar_unknown_diagram.png", std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(dir / "planar_unknown.dot"), 100u);
  const nlohmann::json& phases = run.summary["process_phases_s"];
  for (const char* phase :
       {"build_and_simulate_s", "replay_s", "log_and_summary_s", "diagram_wait_s"}) {
    ASSERT_TRUE(phases.contains(phase)) << phase;
    EXPECT_GE(phases[phase].get<double>(), 0.0) << phase;
  }
  // The simulation is a part of its phase.
  EXPECT_GE(phases["build_and_simulate_s"].get<double>(), run.summary["wall_time_s"].get<double>());
}

TEST(PlanarKnownMotion, LevelSetSettlesBelowOnePercentOfTWithoutOvershoot) {
  const ExampleRun run =
      RunExample("dac_planar_known", "planar_known", "--duration 2", "known_motion");
  const double threshold = run.summary["threshold"].get<double>();
  EXPECT_LT(run.summary["overshoot_frac"].get<double>(), 0.05);
  const double settling = run.summary["settling_time_s"].get<double>();
  EXPECT_GT(settling, 0.0);
  EXPECT_LT(settling, 1.0);
  const std::vector<double> t = run.log.Column("t"), f = run.log.Column("level_set");
  ASSERT_GT(t.size(), 100u);
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] > settling) {
      ASSERT_LT(std::abs(f[k]), 0.01 * threshold) << "t = " << t[k];
    }
  }
  EXPECT_GT(run.summary["min_clearance_m"].get<double>(), 0.0);
}

TEST(PlanarUnknownMotion, ErrorDecaysAfterEachSensorUpdateAndXTracksTheSinusoid) {
  const ExampleRun run =
      RunExample("dac_planar_unknown", "planar_unknown", "--duration 3", "unknown_motion");
  const double threshold = run.summary["threshold"].get<double>();
  const std::vector<double> t = run.log.Column("t"), f = run.log.Column("level_set");
  const std::vector<double> x = run.log.Column("ee_x"), x_des = run.log.Column("ee_x_des");
  auto at = [&](double time) {
    std::size_t best = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (std::abs(t[k] - time) < std::abs(t[best] - time)) best = k;
    }
    return f[best];
  };
  // Frames of the 40 Hz sensor after the approach (0.5 s): early in the frame (just after the new
  // cloud) against late in it (just before the next one).
  int frames = 0;
  for (int k = 20; (k + 1) * 0.025 <= 3.0; ++k) {
    const double early = at(k * 0.025 + 0.0025), late = at(k * 0.025 + 0.0225);
    EXPECT_TRUE(std::abs(late) < std::abs(early) || std::abs(late) < 0.01 * threshold)
        << "frame at t = " << k * 0.025 << ": |f| " << std::abs(early) << " -> " << std::abs(late);
    ++frames;
  }
  EXPECT_GT(frames, 90);
  double sum = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) sum += (x[k] - x_des[k]) * (x[k] - x_des[k]);
  EXPECT_LE(std::sqrt(sum / static_cast<double>(x.size())), 1e-3);
  EXPECT_LE(run.summary["tracking_rms_m"].get<double>(), 1e-3);
}

// One 30 s run of each kind: the operator's script engages near 4 s and pulls away near 25.5 s.
// The markers' run as the paper's (eq. 17 on the last frame: the default, the tracker has no
// latency), the same with the latency compensation switched on, and the known motion (eq. 15).
class LwrPhantom : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto on = OutputDir("lwr_compensation_on") / "on.yaml";
    std::ofstream(on) << "compensation: {model: constant_acceleration}\n";
    unpredicted_ = new ExampleRun(RunExample("dac_lwr_phantom", "lwr_phantom",
                                             "--duration 30 --unpredicted", "lwr_unpredicted"));
    compensated_ = new ExampleRun(RunExample("dac_lwr_phantom", "lwr_phantom",
                                             "--duration 30 --unpredicted --config " + on.string(),
                                             "lwr_compensated"));
    predicted_ = new ExampleRun(
        RunExample("dac_lwr_phantom", "lwr_phantom", "--duration 30 --predicted", "lwr_predicted"));
  }
  static void TearDownTestSuite() {
    delete unpredicted_;
    delete compensated_;
    delete predicted_;
  }
  static ExampleRun* unpredicted_;
  static ExampleRun* compensated_;
  static ExampleRun* predicted_;
};
ExampleRun* LwrPhantom::unpredicted_ = nullptr;
ExampleRun* LwrPhantom::compensated_ = nullptr;
ExampleRun* LwrPhantom::predicted_ = nullptr;

TEST_F(LwrPhantom, EngagesAndDisengagesAtTheLevelSetThresholds) {
  for (const ExampleRun* run : {unpredicted_, predicted_}) {
    const nlohmann::json& s = run->summary;
    const double threshold = s["threshold"].get<double>();
    const double f_engage = 0.25 * threshold, f_disengage = 0.5 * threshold;  // the defaults
    ASSERT_GE(s["engage_times_s"].size(), 1u);
    ASSERT_GE(s["disengage_times_s"].size(), 1u);
    const double first_engage = s["engage_times_s"][0].get<double>();
    const double last_disengage = s["disengage_times_s"].back().get<double>();
    EXPECT_GT(first_engage, 2.0);
    EXPECT_LT(first_engage, 6.0);  // while the hand comes down (0.5-4 s)
    EXPECT_GT(last_disengage, 23.0);
    EXPECT_LT(last_disengage, 28.0);  // while the hand pulls away (25.5-27 s)
    // A switch happens at the threshold (the witness locates it), or, when the 40 Hz field
    // jumped across it, at the controller tick after that sensor frame (within 1 ms), past it.
    auto check = [&](const char* times_key, const char* levels_key, double level_threshold,
                     double side) {
      for (std::size_t i = 0; i < s[levels_key].size(); ++i) {
        const double level = s[levels_key][i].get<double>();
        const double time = s[times_key][i].get<double>();
        if (std::abs(level - level_threshold) <= 1e-3 * threshold) continue;
        EXPECT_GT(side * (level - level_threshold), 0.0) << levels_key << " at t = " << time;
        const double since_frame = time - std::floor(time * 40.0 + 1e-9) / 40.0;
        EXPECT_LE(since_frame, 1e-3 + 1e-6) << levels_key << " " << level << " at t = " << time;
      }
    };
    check("engage_times_s", "engage_levels", f_engage, -1.0);
    check("disengage_times_s", "disengage_levels", f_disengage, +1.0);
    // Engaged from the first engagement to the last disengagement but for short releases.
    const std::vector<double> t = run->log.Column("t"), engaged = run->log.Column("engaged");
    int inside = 0, engaged_inside = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] > first_engage + 0.1 && t[k] < last_disengage - 0.1) {
        ++inside;
        engaged_inside += engaged[k] > 0.5 ? 1 : 0;
      }
    }
    EXPECT_GT(engaged_inside, 0.98 * inside);
  }
}

TEST_F(LwrPhantom, ToolNeverReachesTheTrueSurfaceEvenUnderTheTwentyNewtonPush) {
  for (const ExampleRun* run : {unpredicted_, compensated_, predicted_}) {
    EXPECT_GT(run->summary["min_clearance_m"].get<double>(), 0.0);
    const std::vector<double> clearance = run->log.Column("clearance");
    const std::vector<double> force = run->log.Column("user_force");
    double max_force = 0.0;
    for (std::size_t k = 0; k < clearance.size(); ++k) {
      ASSERT_GT(clearance[k], 0.0) << "row " << k;
      max_force = std::max(max_force, force[k]);
    }
    EXPECT_NEAR(max_force, 20.0, 0.5);  // the push reached the operator's 20 N
  }
}

TEST_F(LwrPhantom, KnownMotionTracksTheSurfaceBetterThanTheMarkers) {
  const double predicted = predicted_->summary["level_set_rms_engaged"].get<double>();
  const double unpredicted = unpredicted_->summary["level_set_rms_engaged"].get<double>();
  EXPECT_LT(predicted, unpredicted);
}

TEST_F(LwrPhantom, CompensationTracksTheSurfaceAsTheKnownMotionDoesAndKeepsTheFigures) {
  const nlohmann::json& on = compensated_->summary;
  const nlohmann::json& off = unpredicted_->summary;
  // The predicted surface with eq. (15)'s feed-forward: the level set as steady as with the known
  // motion (0.16 vs 0.28; the markers' eq. 17 alone: 0.76).
  EXPECT_LT(on["level_set_rms_engaged"].get<double>(),
            predicted_->summary["level_set_rms_engaged"].get<double>());
  EXPECT_LT(on["level_set_rms_engaged"].get<double>(),
            0.5 * off["level_set_rms_engaged"].get<double>());
  // The flagship's figures: the engage within 50 ms of the paper's markers run, the clearance
  // to the true surface at least 9 mm, one release and while the hand pulls away (25.5-27 s:
  // 25.80 s; the markers' run escapes on its lag at 25.63 s, the known motion at 26.90 s). The
  // mode switch reads the level against the nominal threshold: with the margin's moving
  // threshold instead, the steadier constraint held the 20 N pull-away to the end.
  ASSERT_EQ(on["engage_times_s"].size(), 1u);
  EXPECT_NEAR(on["engage_times_s"][0].get<double>(), off["engage_times_s"][0].get<double>(), 0.05);
  EXPECT_GE(on["min_clearance_m"].get<double>(), 0.009);
  ASSERT_EQ(on["disengage_times_s"].size(), 1u);
  EXPECT_GT(on["disengage_times_s"][0].get<double>(), 25.5);
  EXPECT_LT(on["disengage_times_s"][0].get<double>(), 27.0);
}

}  // namespace
}  // namespace dac::experiments
