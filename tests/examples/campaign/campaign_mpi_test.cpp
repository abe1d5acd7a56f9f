// dac_campaign across the ranks of a real `mpirun -n N` on this machine (examples/campaign/
// mpi_engine.h): the same table as the local thread pool, run for run; every run once with the
// work spread over the ranks, a throwing run reported as a failed result naming its rank, every
// rank finalised; a bad spec stopping every rank before any run, without a hang; and a campaign
// whose runs all error failing the job.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "campaign_process.h"

namespace dac::experiments {
namespace {

using testing::Count;
using testing::ExamplePath;
using testing::MpiExec;
using testing::MpiRun;
using testing::OutputDir;
using testing::ReadFile;
using testing::RunProcess;
using testing::SplitLines;
using testing::TableWithoutTiming;
using testing::WriteText;

// 8 runs of the planar run with a 40 Hz sensor: noise, latency and the seed all change the
// figures, so a run given the wrong point or seed changes its row.
constexpr const char* kSpec = R"(name: tiny
scenario: planar_unknown
base: {run: {duration: 1.0}}
parameters:
  sensor.noise_sigma: {range: [0.0, 0.002]}
  sensor.latency: {values: [0.0, 0.01, 0.02]}
design: {type: latin_hypercube, points: 4}
seeds: 2
seed: 3
metrics: [min_clearance_m, level_set_rms_engaged, max_abs_torque_nm, first_engage_s]
)";

#define DAC_SKIP_WITHOUT_MPI() \
  if (MpiExec().empty()) GTEST_SKIP() << "built without MPI"

TEST(CampaignMpi, TwoAndThreeRanksGiveTheLocalTableRowForRow) {
  DAC_SKIP_WITHOUT_MPI();
  const auto dir = OutputDir("campaign_mpi_table");
  WriteText(dir / "tiny.yaml", kSpec);
  const std::string spec = (dir / "tiny.yaml").string();
  const std::string campaign = ExamplePath("dac_campaign") + " " + spec + " --no-plots --out ";

  const auto local = RunProcess(campaign + (dir / "local").string() + " --workers 2");
  ASSERT_EQ(local.exit_code, 0) << local.output;
  const auto expected = TableWithoutTiming(dir / "local" / "tiny.csv");
  ASSERT_EQ(expected.size(), 9u);  // header + 8 runs

  for (const auto& [ranks, threads] : {std::pair{2, 1}, std::pair{3, 2}}) {
    SCOPED_TRACE("mpirun -n " + std::to_string(ranks) + ", --workers " + std::to_string(threads));
    const std::string out = (dir / ("mpi" + std::to_string(ranks))).string();
    const auto mpi =
        RunProcess(MpiRun(ranks) + campaign + out + " --workers " + std::to_string(threads));
    ASSERT_EQ(mpi.exit_code, 0) << mpi.output;
    // One campaign over the ranks: rank 0 alone reports and writes, with every rank's workers.
    EXPECT_EQ(Count(mpi.output, "tiny: 8 runs now, 0 from the journal, 8/8 finished"), 1)
        << mpi.output;
    EXPECT_NE(mpi.output.find(std::to_string(ranks * threads) + " workers"), std::string::npos)
        << mpi.output;
    const auto got = TableWithoutTiming(std::filesystem::path(out) / "tiny.csv");
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(got[i], expected[i]) << "row " << i;
  }
}

// Rank 0 alone reads the journal: a campaign stopped after 3 runs goes on under mpirun with the
// other 5, spread over the ranks, to the same table.
TEST(CampaignMpi, ResumeUnderMpirunRunsOnlyWhatTheJournalLacks) {
  DAC_SKIP_WITHOUT_MPI();
  const auto dir = OutputDir("campaign_mpi_resume");
  WriteText(dir / "tiny.yaml", kSpec);
  const std::string campaign =
      ExamplePath("dac_campaign") + " " + (dir / "tiny.yaml").string() + " --no-plots --out ";
  const auto reference = RunProcess(campaign + (dir / "ref").string());
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const auto first = RunProcess(campaign + (dir / "out").string() + " --limit 3");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const auto rest = RunProcess(MpiRun(2) + campaign + (dir / "out").string() + " --resume");
  ASSERT_EQ(rest.exit_code, 0) << rest.output;
  EXPECT_EQ(Count(rest.output, "tiny: 5 runs now, 3 from the journal, 8/8 finished"), 1)
      << rest.output;
  EXPECT_EQ(testing::JournalRuns(dir / "out" / "tiny.journal").size(), 8u);
  EXPECT_EQ(TableWithoutTiming(dir / "out" / "tiny.csv"),
            TableWithoutTiming(dir / "ref" / "tiny.csv"));
}

// The engine itself, with runs of different cost of which some throw.
TEST(CampaignMpi, EveryRunOnceSpreadOverTheRanksFailuresNameTheRankAllFinalise) {
  DAC_SKIP_WITHOUT_MPI();
  constexpr int kRuns = 40;
  const auto r =
      RunProcess(MpiRun(3) + DAC_CAMPAIGN_MPI_PROBE + " " + std::to_string(kRuns) + " 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::set<std::size_t> seen;
  std::map<int, int> by_rank;
  for (const std::string& line : SplitLines(r.output)) {
    std::size_t index = 0;
    int ok = 0, rank = 0;
    char error[256] = {0};
    if (std::sscanf(line.c_str(), "result %zu %d %d %255[^\n]", &index, &ok, &rank, error) < 3) {
      continue;
    }
    EXPECT_TRUE(seen.insert(index).second) << "run " << index << " reported twice";
    if (index % 5 == 3) {
      EXPECT_EQ(ok, 0) << line;
      EXPECT_NE(std::string(error).find("injected fault at run " + std::to_string(index)),
                std::string::npos)
          << line;
      EXPECT_EQ(std::string(error).rfind("rank ", 0), 0u) << line;  // names the rank
    } else {
      EXPECT_EQ(ok, 1) << line;
      ++by_rank[rank];
    }
  }
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(kRuns)) << r.output;
  EXPECT_NE(r.output.find("root: 40 results, 3 workers"), std::string::npos) << r.output;
  // Rank 0 computes too, and the others get work.
  for (int rank = 0; rank < 3; ++rank)
    EXPECT_GT(by_rank[rank], 0) << "rank " << rank << "\n" << r.output;
  for (int rank = 0; rank < 3; ++rank) {
    EXPECT_NE(r.output.find("rank " + std::to_string(rank) + ": finalized 1"), std::string::npos)
        << r.output;
  }
}

// A launcher this MPI cannot talk to starts singletons (here: srun's variables without srun);
// each would run the whole campaign into the same files, so each stops before any run.
TEST(CampaignMpi, SingletonsOfALauncherMpiCannotReachStopBeforeAnyRun) {
  DAC_SKIP_WITHOUT_MPI();
  const auto dir = OutputDir("campaign_mpi_singleton");
  WriteText(dir / "tiny.yaml", kSpec);
  // No leak check under AddressSanitizer, as under MpiRun: the singleton's MPI_Init allocates
  // (OpenMPI, PMIx, hwloc) and the process exits with its error before MPI_Finalize.
  const auto r = RunProcess(
      "env SLURM_PROCID=0 SLURM_NTASKS=2 SLURM_STEP_NUM_TASKS=2 "
      "ASAN_OPTIONS=\"${ASAN_OPTIONS}:detect_leaks=0\" timeout 60 " +
      ExamplePath("dac_campaign") + " " + (dir / "tiny.yaml").string() + " --no-plots --out " +
      (dir / "out").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("launched as one of 2 processes, but MPI sees a job of 1"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "tiny.journal"));
}

// Every run errors (two joints for a seven-joint arm): the job fails with rank 0's count and
// first error, once, after the outputs.
TEST(CampaignMpi, EveryRunErroredFailsTheJobAfterTheOutputs) {
  DAC_SKIP_WITHOUT_MPI();
  const auto dir = OutputDir("campaign_mpi_all_errored");
  WriteText(dir / "errors.yaml",
            "name: errors\nscenario: lwr_phantom\nbase: {run: {duration: 0.3}}\nparameters:\n"
            "  arm.initial_positions: {values: [[0, 0], [0, 0, 0]]}\ndesign: {type: grid}\n"
            "metrics: [min_clearance_m]\n");
  const auto r =
      RunProcess(MpiRun(2) + ExamplePath("dac_campaign") + " " + (dir / "errors.yaml").string() +
                 " --no-plots --out " + (dir / "out").string());
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.exit_code, 124) << "timed out (a rank hung)\n" << r.output;
  EXPECT_EQ(Count(r.output, "dac_campaign: error: all 2 finished runs errored; the first, run 0: "),
            1)
      << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "errors.csv"));
}

struct BadSpec {
  const char* name;
  const char* text;
  const char* what;  // must appear in every rank's message
};

TEST(CampaignMpi, ABadSpecStopsEveryRankBeforeAnyRun) {
  DAC_SKIP_WITHOUT_MPI();
  const std::string common = "design: {type: random, points: 2}\n";
  const BadSpec cases[] = {
      {"unknown_key",
       "name: bad\nscenario: planar_unknown\nparameters:\n  sensor.latncy: {range: [0, 0.01]}\n",
       "sensor.latncy"},
      {"empty_range",
       "name: bad\nscenario: planar_unknown\nparameters:\n  sensor.latency: {range: [0.01, "
       "0.01]}\n",
       "parameters.sensor.latency"},
      {"empty_values",
       "name: bad\nscenario: planar_unknown\nparameters:\n  sensor.latency: {values: []}\n",
       "parameters.sensor.latency"},
      {"wrong_type",
       "name: bad\nscenario: planar_unknown\nparameters:\n  sensor.latency: {values: [fast]}\n",
       "sensor.latency"},
      {"unknown_scenario",
       "name: bad\nscenario: planar_unknwn\nparameters:\n  sensor.latency: {range: [0, 0.01]}\n",
       "planar_unknwn"},
  };
  for (const BadSpec& c : cases) {
    SCOPED_TRACE(c.name);
    const auto dir = OutputDir(std::string("campaign_mpi_bad_") + c.name);
    WriteText(dir / "bad.yaml", std::string(c.text) + common);
    const std::string command = ExamplePath("dac_campaign") + " " + (dir / "bad.yaml").string() +
                                " --no-plots --out " + (dir / "out").string();
    // As a user runs it: mpirun fails (and ends the job when the first rank exits), no hang.
    const auto r = RunProcess(MpiRun(2) + command);
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.exit_code, 124) << "timed out (a rank hung)\n" << r.output;
    EXPECT_GE(Count(r.output, c.what), 1) << r.output;
    EXPECT_EQ(r.output.find("runs to do"), std::string::npos) << r.output;
    // Every rank stops by itself: with the job left running after a failed rank, each rank's
    // own stderr (--output-filename) holds the message and its exit code 1.
    const auto each = RunProcess(
        MpiRun(2) + "--mca orte_abort_on_non_zero_status 0 --output-filename " +
        (dir / "ranks").string() + " sh -c '\"$0\" \"$@\"; echo \"exit code $?\" >&2' " + command);
    EXPECT_NE(each.exit_code, 124) << "timed out (a rank hung)\n" << each.output;
    for (int rank = 0; rank < 2; ++rank) {
      const std::string err =
          ReadFile(dir / "ranks" / "1" / ("rank." + std::to_string(rank)) / "stderr");
      EXPECT_NE(err.find("dac_campaign: error: "), std::string::npos)
          << "rank " << rank << ": " << err;
      EXPECT_NE(err.find(c.what), std::string::npos) << "rank " << rank << ": " << err;
      EXPECT_NE(err.find("bad.yaml"), std::string::npos) << "rank " << rank << ": " << err;
      EXPECT_NE(err.find("exit code 1"), std::string::npos) << "rank " << rank << ": " << err;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "bad.journal"));
  }
}

}  // namespace
}  // namespace dac::experiments
