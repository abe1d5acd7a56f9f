// dac_campaign killed with SIGKILL at a random instant, then run again with --resume: the table is
// the uninterrupted run's, row for row, and no run finished before the kill is run again (the
// journal holds every run exactly once, and the resumed process ran exactly the rest).
//
// The kill instants are drawn from gtest's random seed, printed; rerun one with
// --gtest_random_seed=<seed>.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <thread>

#include "campaign_process.h"

namespace dac::experiments {
namespace {

using testing::ExamplePath;
using testing::JournalRuns;
using testing::OutputDir;
using testing::ReadFile;
using testing::RunProcess;
using testing::Spawn;
using testing::TableWithoutTiming;
using testing::Wait;
using testing::WriteText;

// 48 runs of a 2 s planar run (≈ 10 ms each): about half a second on 2 workers.
constexpr const char* kSpec = R"(name: resume
scenario: planar_unknown
base: {run: {duration: 2.0}}
parameters:
  sensor.noise_sigma: {range: [0.0, 0.002]}
  sensor.latency: {range: [0.0, 0.03]}
design: {type: latin_hypercube, points: 24}
seeds: 2
seed: 11
metrics: [min_clearance_m, level_set_rms_engaged, max_abs_torque_nm, first_engage_s]
)";
constexpr std::size_t kRuns = 48;

std::size_t CountIndices(const std::vector<std::string>& runs, std::set<std::string>* indices) {
  for (const std::string& line : runs) {
    const auto at = line.find("\"index\":");
    if (at == std::string::npos) continue;
    indices->insert(line.substr(at + 8, line.find_first_of(",}", at) - at - 8));
  }
  return indices->size();
}

TEST(CampaignResume, KillNineAtRandomInstantsThenResumeGivesTheUninterruptedTable) {
  const auto dir = OutputDir("campaign_resume");
  WriteText(dir / "resume.yaml", kSpec);
  const std::string program = ExamplePath("dac_campaign");
  const std::vector<std::string> args = {program, (dir / "resume.yaml").string(), "--no-plots",
                                         "--workers", "2"};

  // The uninterrupted run, timed to place the kills.
  const auto start = std::chrono::steady_clock::now();
  const auto reference = RunProcess(program + " " + (dir / "resume.yaml").string() +
                                    " --no-plots --workers 2 --out " + (dir / "ref").string());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const auto expected = TableWithoutTiming(dir / "ref" / "resume.csv");
  ASSERT_EQ(expected.size(), kRuns + 1);

  const unsigned seed = static_cast<unsigned>(::testing::UnitTest::GetInstance()->random_seed());
  std::printf("kill instants from seed %u (rerun: --gtest_random_seed=%u); uninterrupted %.2f s\n",
              seed, seed, seconds);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> fraction(0.05, 0.95);
  int killed_mid_campaign = 0;
  for (int attempt = 0; attempt < 5; ++attempt) {
    const double delay = fraction(random) * seconds;
    SCOPED_TRACE("attempt " + std::to_string(attempt) + ": kill -9 after " + std::to_string(delay) +
                 " s");
    const auto out = dir / ("run" + std::to_string(attempt));
    std::filesystem::create_directories(out);
    std::vector<std::string> first = args;
    first.insert(first.end(), {"--out", out.string()});
    const pid_t pid = Spawn(first, out / "first.log");
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    kill(pid, SIGKILL);
    const int status = Wait(pid);
    const auto journal = out / "resume.journal";
    const std::size_t done = std::filesystem::exists(journal) ? JournalRuns(journal).size() : 0;
    std::printf("attempt %d: killed after %.3f s (%s), %zu of %zu runs in the journal\n", attempt,
                delay, status == -SIGKILL ? "by SIGKILL" : "had finished", done, kRuns);
    if (status == -SIGKILL && done < kRuns) ++killed_mid_campaign;

    const auto resumed = RunProcess(program + " " + (dir / "resume.yaml").string() +
                                    " --no-plots --workers 2 --resume --out " + out.string());
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    // The resumed process ran exactly the runs the journal did not hold.
    EXPECT_NE(resumed.output.find(std::to_string(kRuns - done) + " runs now, " +
                                  std::to_string(done) + " from the journal"),
              std::string::npos)
        << resumed.output;
    const auto runs = JournalRuns(journal);
    std::set<std::string> indices;
    EXPECT_EQ(runs.size(), kRuns) << "a finished run was run again, or one is missing";
    EXPECT_EQ(CountIndices(runs, &indices), kRuns);
    const auto got = TableWithoutTiming(out / "resume.csv");
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(got[i], expected[i]) << "row " << i;
  }
  // At least one kill must have landed mid-campaign, or the test checked nothing.
  EXPECT_GT(killed_mid_campaign, 0);
}

}  // namespace
}  // namespace dac::experiments
