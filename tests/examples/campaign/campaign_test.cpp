// Tiny campaigns of the LWR scenario (0.3 s and 5 s runs): identical tables for 1 and 2 workers, a
// run that fails at build time is recorded while the others finish, a resume after a journal torn
// mid-line redoes no finished run, a worst run's config reruns with dac_lwr_phantom to the same
// metric, a planar run reports what its example reports, and the program's --dry-run and refusal
// of a bad spec.
#include "dac/diagrams/campaign/campaign.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>

#include "dac/diagrams/experiments/run_summary.h"
#include "examples/example_process.h"

namespace dac::campaign {
namespace {

namespace fs = std::filesystem;
using experiments::testing::OutputDir;

const char* kSpec = R"(name: tiny
scenario: lwr_phantom
base: {run: {duration: 0.3, snapshot_times: [0.1]}}
parameters:
  sensor.latency: {range: [0.0, 0.05]}
  hand.max_force: {values: [10, 30]}
design: {type: latin_hypercube, points: 3}
seeds: 2
seed: 5
metrics: [min_clearance_m, penetration, max_abs_torque_nm, realtime_factor]
)";

Campaign Make(const std::string& yaml = kSpec) {
  return Campaign(ParseSpec(experiments::ParseConfigText(yaml, "yaml", "tiny.yaml")));
}

CampaignOptions Options(const fs::path& out) {
  CampaignOptions o;
  o.out = out;
  o.no_plots = true;
  return o;
}

std::vector<std::vector<std::string>> ReadCsv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// The table without its timing columns (wall_time_s, realtime_factor).
std::vector<std::vector<std::string>> Untimed(const fs::path& path) {
  auto rows = ReadCsv(path);
  if (rows.empty()) return rows;
  std::vector<std::size_t> keep;
  for (std::size_t c = 0; c < rows[0].size(); ++c) {
    if (rows[0][c] != "wall_time_s" && rows[0][c] != "realtime_factor") keep.push_back(c);
  }
  for (auto& row : rows) {
    std::vector<std::string> kept;
    for (std::size_t c : keep) kept.push_back(c < row.size() ? row[c] : "");
    row = kept;
  }
  return rows;
}

// Runs campaign `c` on 2 workers into `out`, then its worst run alone with the example program
// (`scenario`: dac_<scenario> --config DIR/<name>_worst/run_<i>.json). Returns the campaign's
// summary entry of that run and the example's summary.
struct WorstRerun {
  nlohmann::json worst;
  nlohmann::json example;
};
WorstRerun RunAndRerunWorst(const Campaign& c, const std::string& scenario, const fs::path& out) {
  const auto engine = MakeLocalEngine(2);
  RunCampaign(c, *engine, Options(out));
  const auto summary = experiments::ReadJson((out / "tiny.summary.json").string());
  WorstRerun r;
  r.worst = summary["worst"][0];
  const fs::path rerun = out / "rerun";
  const auto p = experiments::testing::RunProcess(
      experiments::testing::ExamplePath("dac_" + scenario) + " --no-plots --config " +
      r.worst["config"].get<std::string>() + " --out " + rerun.string());
  EXPECT_EQ(p.exit_code, 0) << p.output;
  if (p.exit_code == 0)
    r.example = experiments::ReadJson((rerun / (scenario + ".summary.json")).string());
  return r;
}

TEST(Campaign, OneAndTwoWorkersGiveTheSameTableRowForRow) {
  const Campaign c = Make();
  ASSERT_EQ(c.num_runs(), 6u);
  const fs::path a = OutputDir("campaign_workers_1"), b = OutputDir("campaign_workers_2");
  const auto one = MakeLocalEngine(1), two = MakeLocalEngine(2);
  const CampaignReport ra = RunCampaign(c, *one, Options(a));
  const CampaignReport rb = RunCampaign(c, *two, Options(b));
  EXPECT_EQ(ra.ran, 6u);
  EXPECT_TRUE(rb.complete);
  EXPECT_EQ(rb.errors, 0u);
  const auto ta = Untimed(a / "tiny.csv");
  ASSERT_EQ(ta.size(), 7u);
  EXPECT_EQ(ta, Untimed(b / "tiny.csv"));
  for (std::size_t i = 1; i < ta.size(); ++i) EXPECT_EQ(ta[i][0], std::to_string(i - 1));
  // Replicates differ in their seed; the sensor's seed is the table's.
  EXPECT_NE(ta[1][3], ta[2][3]);
  const auto config = c.RunConfig(1);
  EXPECT_EQ(std::to_string(config["sensor"]["seed"].get<std::uint64_t>()), ta[2][3]);
  EXPECT_EQ(config["plant"]["seed"], config["sensor"]["seed"]);  // every seed key, as --seed
  const auto summary = experiments::ReadJson((a / "tiny.summary.json").string());
  EXPECT_EQ(summary["runs"]["ok"].get<int>(), 6);
  EXPECT_TRUE(summary["influence"].contains("sensor.latency"));
  EXPECT_EQ(summary["metrics"]["min_clearance_m"]["count"].get<int>(), 6);
  EXPECT_EQ(summary["worst"].size(), 5u);
}

TEST(Campaign, ARunThatFailsToBuildIsRecordedAndTheOthersFinish) {
  // Two joints for a seven-joint arm: the builder rejects it (arm.initial_positions).
  const std::string yaml = R"(name: broken
scenario: lwr_phantom
base: {run: {duration: 0.3}}
parameters:
  arm.initial_positions: {values: [[0, 0.6, 0, -1.2, 0, 1.1, 0], [0, 0]]}
design: {type: grid}
metrics: [min_clearance_m]
)";
  const Campaign c = Make(yaml);
  const fs::path out = OutputDir("campaign_failing_run");
  const auto engine = MakeLocalEngine(2);
  const CampaignReport r = RunCampaign(c, *engine, Options(out));
  EXPECT_EQ(r.total, 2u);
  EXPECT_EQ(r.errors, 1u);
  EXPECT_EQ(r.ok, 1u);
  const auto rows = ReadCsv(out / "broken.csv");
  ASSERT_EQ(rows.size(), 3u);
  const std::string table = [&] {
    std::ifstream in(out / "broken.csv");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  EXPECT_NE(table.find("arm.initial_positions"), std::string::npos);
  EXPECT_NE(table.find("7 joints"), std::string::npos) << table;
}

TEST(Campaign, InjectedFaultsAreRecordedAsFailuresWithTheirText) {
  const Campaign c = Make();
  const fs::path out = OutputDir("campaign_injected");
  const auto engine = MakeLocalEngine(2);
  const CampaignReport r = RunCampaign(c, *engine, Options(out), [&](std::size_t i) {
    if (i == 3) return RunResult::Failed(i, "Simulator: injected", 4);
    return c.Run(i);
  });
  EXPECT_EQ(r.errors, 1u);
  EXPECT_EQ(r.ok, 5u);
  const auto summary = experiments::ReadJson((out / "tiny.summary.json").string());
  EXPECT_EQ(summary["errors"][0]["run"].get<int>(), 3);
  EXPECT_EQ(summary["worst"][0]["run"].get<int>(), 3);  // an errored run is the worst
}

TEST(Campaign, ResumeAfterATornJournalRedoesNoFinishedRun) {
  const Campaign c = Make();
  const fs::path out = OutputDir("campaign_resume");
  const auto engine = MakeLocalEngine(2);
  CampaignOptions first = Options(out);
  first.limit = 4;
  EXPECT_EQ(RunCampaign(c, *engine, first).ran, 4u);
  // Kill mid-write: cut the last line in half.
  const fs::path journal = out / "tiny.journal";
  const auto size = fs::file_size(journal);
  fs::resize_file(journal, size - 20);

  // Without --resume the journal is refused, before any run.
  std::atomic<int> runs{0};
  const RunFunction counting = [&](std::size_t i) {
    ++runs;
    return c.Run(i);
  };
  EXPECT_THROW(RunCampaign(c, *engine, Options(out), counting), std::runtime_error);
  EXPECT_EQ(runs.load(), 0);

  CampaignOptions resume = Options(out);
  resume.resume = true;
  std::vector<std::size_t> redone;
  std::mutex m;
  const CampaignReport r = RunCampaign(c, *engine, resume, [&](std::size_t i) {
    {
      const std::lock_guard<std::mutex> lock(m);
      redone.push_back(i);
    }
    return c.Run(i);
  });
  EXPECT_EQ(r.resumed, 3u);
  EXPECT_EQ(r.ran, 3u);  // the torn run and the two never started
  EXPECT_TRUE(r.complete);
  std::sort(redone.begin(), redone.end());
  // The finished runs were the first four handed out minus the torn last line.
  EXPECT_EQ(redone.size(), 3u);

  const fs::path fresh = OutputDir("campaign_resume_reference");
  RunCampaign(c, *engine, Options(fresh));
  EXPECT_EQ(Untimed(out / "tiny.csv"), Untimed(fresh / "tiny.csv"));

  // A second resume has nothing to do.
  EXPECT_EQ(RunCampaign(c, *engine, resume, counting).ran, 0u);
  EXPECT_EQ(runs.load(), 0);
}

TEST(Campaign, AWorstRunsConfigRerunsWithTheExampleToTheSameMetric) {
  // Long enough (5 s) to reach the surface (first engage ≈ 4.3 s), where the latency matters.
  const Campaign c = Make(R"(name: tiny
scenario: lwr_phantom
base: {run: {duration: 5, snapshot_times: [1]}}
parameters:
  sensor.latency: {values: [0.0, 0.05]}
design: {type: grid}
metrics: [min_clearance_m]
worst: 1
)");
  const fs::path out = OutputDir("campaign_worst");
  const WorstRerun r = RunAndRerunWorst(c, "lwr_phantom", out);
  ASSERT_FALSE(r.example.is_null());
  const auto& worst = r.worst;
  const auto& s = r.example;
  // The same run to the integrator's accuracy: the example also records its replay page, whose
  // publish instants move the integrator's step boundaries (≈ 5e-6 relative here).
  const double expected = worst["min_clearance_m"].get<double>();
  EXPECT_NEAR(s["min_clearance_m"].get<double>(), expected, 1e-4 * std::fabs(expected));
  // ... and not any run's: the runs of the campaign differ by far more than that.
  const auto table = ReadCsv(out / "tiny.csv");
  const int run = worst["run"].get<int>();
  for (std::size_t i = 1; i < table.size(); ++i) {
    if (table[i][0] == std::to_string(run)) continue;
    EXPECT_GT(std::fabs(std::stod(table[i][5]) - expected), 1e-2 * expected) << table[i][0];
  }
}

// A campaign run of each planar scenario reports what its example reports, metric for metric,
// including which metrics it reports at all (null in the example's summary: NaN in the table).
TEST(Campaign, APlanarRunReportsWhatItsExampleReports) {
  for (const std::string scenario : {"planar_known", "planar_unknown"}) {
    SCOPED_TRACE(scenario);
    const Campaign c = Make("name: tiny\nscenario: " + scenario +
                            "\nbase: {run: {duration: 2, snapshot_times: [1]}}\n"
                            "parameters:\n  x_task.amplitude: {values: [0.08, 0.1]}\n"
                            "design: {type: grid}\n"
                            "metrics: [min_clearance_m, tracking_rms_m, settling_time_s, "
                            "overshoot_frac, "
                            "level_set_rms_engaged, max_abs_torque_nm]\n"
                            "worst: 1\n");
    const fs::path out = OutputDir("campaign_" + scenario);
    const WorstRerun rerun = RunAndRerunWorst(c, scenario, out);
    ASSERT_FALSE(rerun.example.is_null());
    const auto& worst = rerun.worst;
    const auto& s = rerun.example;
    const auto table = ReadCsv(out / "tiny.csv");
    const auto& header = table[0];
    const auto row = std::find_if(table.begin() + 1, table.end(), [&](const auto& r) {
      return r[0] == std::to_string(worst["run"].get<int>());
    });
    ASSERT_NE(row, table.end());
    for (const std::string metric :
         {"min_clearance_m", "tracking_rms_m", "settling_time_s", "overshoot_frac",
          "level_set_rms_engaged", "max_abs_torque_nm"}) {
      SCOPED_TRACE(metric);
      const auto column = std::find(header.begin(), header.end(), metric) - header.begin();
      const std::string cell = (*row)[static_cast<std::size_t>(column)];
      if (s[metric].is_null()) {
        EXPECT_EQ(cell, "nan");
      } else {
        ASSERT_NE(cell, "nan");
        const double expected = s[metric].get<double>();
        EXPECT_NEAR(std::stod(cell), expected, 1e-4 * std::fabs(expected) + 1e-12);
      }
    }
  }
}

TEST(Campaign, ProgramDryRunPrintsTheSizeAndABadSpecStopsBeforeAnyRun) {
  const fs::path out = OutputDir("campaign_program");
  {
    std::ofstream(out / "tiny.yaml") << kSpec;
    std::ofstream(out / "bad.yaml") << std::string(kSpec) + "design_points: 3\n";
  }
  const std::string program = std::string(DAC_BINARY_DIR) + "/bin/dac_campaign ";
  const auto dry = experiments::testing::RunProcess(program + (out / "tiny.yaml").string() +
                                                    " --dry-run --out " + (out / "o").string());
  EXPECT_EQ(dry.exit_code, 0) << dry.output;
  EXPECT_NE(dry.output.find("3 points x 2 seeds = 6 runs"), std::string::npos) << dry.output;
  EXPECT_NE(dry.output.find("1 run built (every file opened)"), std::string::npos) << dry.output;
  EXPECT_FALSE(fs::exists(out / "o"));
  const auto bad = experiments::testing::RunProcess(program + (out / "bad.yaml").string() +
                                                    " --out " + (out / "o").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("'design_points'"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(out / "o" / "tiny.journal"));
}

// --dry-run builds the first run of every distinct combination of the non-numeric values: a
// file that a run would fail to open stops it, naming the run, the key and the file, before any
// run and without an output folder.
TEST(Campaign, ProgramDryRunOpensEveryFileARunReads) {
  const fs::path out = OutputDir("campaign_dry_run_files");
  const std::string urdf = std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/lwr4plus.urdf";
  struct Case {
    const char* name;
    std::string yaml;
    std::vector<std::string> expected;  // in the message
  };
  const std::vector<Case> cases = {
      // Grid (arm.urdf, sensor.latency), the last key fastest: points 0, 1 the good URDF, point
      // 2 the first with the missing one; 2 seeds, so run 4.
      {"urdf_value",
       "name: files\nscenario: lwr_phantom\nparameters:\n  arm.urdf: {values: [" + urdf +
           ", /no/such.urdf]}\n  sensor.latency: {range: [0, 0.05]}\n"
           "design: {type: grid, levels: 2}\nseeds: 2\nmetrics: [min_clearance_m]\n",
       {"files.yaml (point 2: arm.urdf = \"/no/such.urdf\"", "run 4 does not build",
        "'arm.urdf' = '/no/such.urdf'", "cannot open '/no/such.urdf'"}},
      // A file in base: every run reads it, run 0 names it.
      {"template_in_base",
       "name: files\nscenario: planar_known\nbase: {template_file: /no/such/template.csv}\n"
       "parameters:\n  x_task.amplitude: {values: [0.08, 0.1]}\ndesign: {type: grid}\n"
       "metrics: [min_clearance_m]\n",
       {"run 0 does not build", "'template_file'", "/no/such/template.csv"}},
  };
  const std::string program = std::string(DAC_BINARY_DIR) + "/bin/dac_campaign ";
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::ofstream(out / "files.yaml") << c.yaml;
    const auto dry = experiments::testing::RunProcess(program + (out / "files.yaml").string() +
                                                      " --dry-run --out " + (out / "o").string());
    EXPECT_EQ(dry.exit_code, 1) << dry.output;
    for (const std::string& e : c.expected) {
      EXPECT_NE(dry.output.find(e), std::string::npos) << e << "\n" << dry.output;
    }
    EXPECT_EQ(dry.output.find("valid;"), std::string::npos) << dry.output;
    EXPECT_FALSE(fs::exists(out / "o"));
  }
}

// The program's exit status: a campaign whose runs all error measured nothing (exit 1, after its
// outputs, with the count and the first error); one whose runs partly error ran (exit 0, the
// errors counted).
TEST(Campaign, ProgramExitsNonZeroWhenEveryRunErrorsAndZeroWhenSomeDo) {
  const fs::path out = OutputDir("campaign_all_errored");
  const std::string good = "[0, 0.6, 0, -1.2, 0, 1.1, 0]";
  // Two or three joints for a seven-joint arm: the builder rejects them (arm.initial_positions).
  const auto spec = [](const std::string& values) {
    return "name: errors\nscenario: lwr_phantom\nbase: {run: {duration: 0.3}}\nparameters:\n"
           "  arm.initial_positions: {values: " +
           values + "}\ndesign: {type: grid}\nmetrics: [min_clearance_m]\n";
  };
  const std::string program = std::string(DAC_BINARY_DIR) + "/bin/dac_campaign ";
  std::ofstream(out / "all.yaml") << spec("[[0, 0], [0, 0, 0]]");
  const auto all = experiments::testing::RunProcess(program + (out / "all.yaml").string() +
                                                    " --no-plots --out " + (out / "all").string());
  EXPECT_EQ(all.exit_code, 1) << all.output;
  EXPECT_NE(all.output.find("dac_campaign: error: all 2 finished runs errored; the first, run 0: "
                            "'arm.initial_positions' has 2 entries"),
            std::string::npos)
      << all.output;
  EXPECT_EQ(ReadCsv(out / "all" / "errors.csv").size(), 3u);  // the outputs are written first

  std::ofstream(out / "some.yaml") << spec("[" + good + ", [0, 0]]");
  const auto some = experiments::testing::RunProcess(
      program + (out / "some.yaml").string() + " --no-plots --out " + (out / "some").string());
  EXPECT_EQ(some.exit_code, 0) << some.output;
  EXPECT_NE(some.output.find("2/2 finished (1 errors,"), std::string::npos) << some.output;
}

}  // namespace
}  // namespace dac::campaign
