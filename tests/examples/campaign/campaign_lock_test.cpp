// A campaign owns its folder (dac/systems/analysis/campaign/folder_lock.h): real dac_campaign
// processes on one --out. Two started together: one runs, the other is refused naming the first's
// pid, and the journal stays valid JSON lines. After a kill -9 the lock is gone with its process
// and
// --resume takes it. Under mpirun, rank 0 alone takes it, and when it cannot every rank stops by
// itself with that error.
//
// The holder is kept holding with SIGSTOP (a real campaign, frozen mid-run, then let go with
// SIGCONT), so that the second campaign meets the lock however the machine schedules them.
#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "campaign_process.h"
#include "dac/systems/analysis/campaign/folder_lock.h"

namespace dac::experiments {
namespace {

namespace fs = std::filesystem;
using testing::ExamplePath;
using testing::JournalRuns;
using testing::MpiExec;
using testing::MpiRun;
using testing::OutputDir;
using testing::ReadFile;
using testing::RunProcess;
using testing::Spawn;
using testing::TableWithoutTiming;
using testing::Wait;
using testing::WriteText;

// 48 runs of a 1 s planar run (a few ms each).
constexpr const char* kSpec = R"(name: lock
scenario: planar_unknown
base: {run: {duration: 1.0}}
parameters:
  sensor.noise_sigma: {range: [0.0, 0.002]}
  sensor.latency: {range: [0.0, 0.03]}
design: {type: latin_hypercube, points: 24}
seeds: 2
seed: 11
metrics: [min_clearance_m, level_set_rms_engaged, max_abs_torque_nm, first_engage_s]
)";
constexpr std::size_t kRuns = 48;

std::vector<std::string> Campaign(const fs::path& dir, const fs::path& out) {
  return {ExamplePath("dac_campaign"),
          (dir / "lock.yaml").string(),
          "--no-plots",
          "--workers",
          "1",
          "--resume",
          "--out",
          out.string()};
}

std::string Command(const std::vector<std::string>& argv) {
  std::string command;
  for (const auto& a : argv) command += (command.empty() ? "" : " ") + a;
  return command;
}

// The pid the lock file of `out` names, once it names one of `pids` (0 if none of them lives
// long enough to write it: every one of them has exited).
pid_t WaitForHolder(const fs::path& out, const std::vector<pid_t>& pids) {
  const fs::path file = out / ".campaign.lock";
  for (int polls = 0; polls < 60000; ++polls) {  // a minute at most: only a bound on a hang
    if (fs::exists(file)) {
      const auto holder = nlohmann::json::parse(ReadFile(file), nullptr, false);
      if (holder.is_object() && holder.contains("pid")) {
        const auto pid = holder["pid"].get<pid_t>();
        for (pid_t p : pids) {
          if (p == pid) return pid;
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return 0;
}

// Every line of the journal is one JSON object; the run lines name each of the kRuns runs once.
void ExpectValidCompleteJournal(const fs::path& journal) {
  const std::string text = ReadFile(journal);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  std::set<std::size_t> indices;
  std::size_t line_number = 0;
  for (const std::string& line : testing::SplitLines(text)) {
    ++line_number;
    const auto j = nlohmann::json::parse(line, nullptr, false);
    ASSERT_TRUE(j.is_object()) << journal << " line " << line_number << ": " << line;
    if (line_number == 1) continue;  // the header
    ASSERT_TRUE(j.contains("index")) << line;
    EXPECT_TRUE(indices.insert(j["index"].get<std::size_t>()).second) << "run twice: " << line;
  }
  EXPECT_EQ(indices.size(), kRuns);
  EXPECT_EQ(JournalRuns(journal).size(), kRuns);
}

// The lock belongs to the open file: a second FolderLock of the same process is refused (naming
// this process) until the first lets go. A line that is not the holder's (here overwritten with
// text) is reported as such, the lock still held.
TEST(CampaignLock, ASecondHolderInOneProcessIsRefusedUntilTheFirstLetsGo) {
  const auto dir = OutputDir("campaign_lock_in_process");
  const auto refusal = [&] {
    try {
      campaign::FolderLock second(dir);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("taken");
  };
  {
    const campaign::FolderLock first(dir);
    EXPECT_NE(refusal().find("is in use by another campaign, pid " + std::to_string(getpid())),
              std::string::npos)
        << refusal();
    WriteText(dir / ".campaign.lock", "not a holder's line");
    EXPECT_NE(
        refusal().find("a process that has not written its details into '" +
                       (dir / ".campaign.lock").string() + "' (it holds: 'not a holder's line')"),
        std::string::npos)
        << refusal();
  }
  EXPECT_EQ(refusal(), "taken");
}

TEST(CampaignLock, TwoCampaignsStartedTogetherOnOneFolderOneRunsTheOtherNamesIt) {
  const auto dir = OutputDir("campaign_lock_together");
  WriteText(dir / "lock.yaml", kSpec);
  const auto reference = RunProcess(Command(Campaign(dir, dir / "ref")));
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  for (int attempt = 0; attempt < 3; ++attempt) {
    SCOPED_TRACE("attempt " + std::to_string(attempt));
    const fs::path out = dir / ("out" + std::to_string(attempt));
    fs::create_directories(out);
    const pid_t a = Spawn(Campaign(dir, out), out / "a.log");
    const pid_t b = Spawn(Campaign(dir, out), out / "b.log");
    const pid_t holder = WaitForHolder(out, {a, b});
    ASSERT_NE(holder, 0) << ReadFile(out / "a.log") << ReadFile(out / "b.log");
    kill(holder, SIGSTOP);  // hold the folder while the other one tries
    const pid_t other = holder == a ? b : a;
    const fs::path other_log = out / (other == a ? "a.log" : "b.log");
    const int other_exit = Wait(other);
    kill(holder, SIGCONT);
    const int holder_exit = Wait(holder);
    const std::string refused = ReadFile(other_log);
    EXPECT_EQ(holder_exit, 0) << ReadFile(out / (holder == a ? "a.log" : "b.log"));
    EXPECT_EQ(other_exit, 1) << refused;
    EXPECT_NE(
        refused.find("is in use by another campaign, pid " + std::to_string(holder) + " on host "),
        std::string::npos)
        << refused;
    EXPECT_NE(refused.find("dac_campaign " + (dir / "lock.yaml").string()), std::string::npos)
        << "the holder's command line\n"
        << refused;
    EXPECT_EQ(refused.find("runs to do"), std::string::npos) << refused;
    ExpectValidCompleteJournal(out / "lock.journal");
    EXPECT_EQ(TableWithoutTiming(out / "lock.csv"), TableWithoutTiming(dir / "ref" / "lock.csv"));
  }
}

TEST(CampaignLock, AfterKillNineResumeTakesTheLockAndCompletes) {
  const auto dir = OutputDir("campaign_lock_kill");
  WriteText(dir / "lock.yaml", kSpec);
  const auto reference = RunProcess(Command(Campaign(dir, dir / "ref")));
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const fs::path out = dir / "out";
  fs::create_directories(out);
  const pid_t first = Spawn(Campaign(dir, out), out / "first.log");
  ASSERT_EQ(WaitForHolder(out, {first}), first) << ReadFile(out / "first.log");
  // Mid-campaign: once its journal holds a run (of 48).
  for (int polls = 0; polls < 60000 && JournalRuns(out / "lock.journal").empty(); ++polls) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  kill(first, SIGKILL);
  ASSERT_EQ(Wait(first), -SIGKILL);
  // The file still names the dead process; its lock died with it.
  EXPECT_NE(ReadFile(out / ".campaign.lock").find("\"pid\":" + std::to_string(first)),
            std::string::npos);
  const std::size_t done = JournalRuns(out / "lock.journal").size();
  EXPECT_GT(done, 0u);
  EXPECT_LT(done, kRuns);
  const pid_t resumed = Spawn(Campaign(dir, out), out / "resumed.log");
  const int resumed_exit = Wait(resumed);
  const std::string log = ReadFile(out / "resumed.log");
  ASSERT_EQ(resumed_exit, 0) << log;
  EXPECT_NE(log.find(std::to_string(kRuns - done) + " runs now, " + std::to_string(done) +
                     " from the journal, 48/48 finished"),
            std::string::npos)
      << log;
  EXPECT_NE(ReadFile(out / ".campaign.lock").find("\"pid\":" + std::to_string(resumed)),
            std::string::npos);
  ExpectValidCompleteJournal(out / "lock.journal");
  EXPECT_EQ(TableWithoutTiming(out / "lock.csv"), TableWithoutTiming(dir / "ref" / "lock.csv"));
}

// Rank 0 takes the lock before any rank writes; it cannot (a local campaign holds the folder),
// so every rank stops by itself, naming the holder: each rank's own stderr holds the error and
// its exit code 1 (the job is left running after a failed rank, so a rank that waited for rank 0
// instead would hang until the timeout).
TEST(CampaignLock, UnderMpirunEveryRankStopsWhenRankZeroCannotTakeTheFolder) {
  if (MpiExec().empty()) GTEST_SKIP() << "built without MPI";
  const auto dir = OutputDir("campaign_lock_mpi");
  WriteText(dir / "lock.yaml", kSpec);
  const fs::path out = dir / "out";
  fs::create_directories(out);
  const pid_t holder = Spawn(Campaign(dir, out), out / "holder.log");
  ASSERT_EQ(WaitForHolder(out, {holder}), holder) << ReadFile(out / "holder.log");
  kill(holder, SIGSTOP);
  // As a user runs it: mpirun fails, no hang.
  const auto job = RunProcess(MpiRun(2) + Command(Campaign(dir, out)));
  const auto each =
      RunProcess(MpiRun(2) + "--mca orte_abort_on_non_zero_status 0 --output-filename " +
                 (dir / "ranks").string() + " sh -c '\"$0\" \"$@\"; echo \"exit code $?\" >&2' " +
                 Command(Campaign(dir, out)));
  kill(holder, SIGCONT);
  const int holder_exit = Wait(holder);
  const std::string named = "is in use by another campaign, pid " + std::to_string(holder);
  EXPECT_NE(job.exit_code, 0) << job.output;
  EXPECT_NE(job.exit_code, 124) << "timed out (a rank hung)\n" << job.output;
  EXPECT_NE(job.output.find(named), std::string::npos) << job.output;
  EXPECT_NE(each.exit_code, 124) << "timed out (a rank hung)\n" << each.output;
  for (int rank = 0; rank < 2; ++rank) {
    const std::string err =
        ReadFile(dir / "ranks" / "1" / ("rank." + std::to_string(rank)) / "stderr");
    EXPECT_NE(err.find("dac_campaign: error: "), std::string::npos)
        << "rank " << rank << ": " << err;
    EXPECT_NE(err.find(named), std::string::npos) << "rank " << rank << ": " << err;
    EXPECT_NE(err.find("exit code 1"), std::string::npos) << "rank " << rank << ": " << err;
  }
  EXPECT_NE(ReadFile(dir / "ranks" / "1" / "rank.1" / "stderr")
                .find("MPI rank 1 of 2: rank 0 stopped before any run: "),
            std::string::npos);
  EXPECT_EQ(job.output.find("runs to do"), std::string::npos) << job.output;
  EXPECT_EQ(each.output.find("runs to do"), std::string::npos) << each.output;
  EXPECT_EQ(holder_exit, 0) << ReadFile(out / "holder.log");
  ExpectValidCompleteJournal(out / "lock.journal");
}

}  // namespace
}  // namespace dac::experiments
