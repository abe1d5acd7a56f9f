// MakeLocalEngine: every pending index runs exactly once, the sink is never entered by two
// threads at once, a throwing run becomes a failed result, a throwing sink stops the pool, and the
// workers go on with their runs while the sink works.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "dac/systems/analysis/campaign/engine.h"

namespace dac::campaign {
namespace {

TEST(CampaignLocalEngine, EachIndexOnceAndTheSinkSerialised) {
  for (int workers : {1, 2, 4}) {
    const auto engine = MakeLocalEngine(workers);
    EXPECT_EQ(engine->workers(), workers);
    std::vector<std::size_t> pending;
    for (std::size_t i = 0; i < 40; ++i) pending.push_back(3 * i + 1);
    std::atomic<int> inside{0};
    bool overlapped = false;
    std::map<std::size_t, int> seen;
    engine->Run(
        pending,
        [](std::size_t index) {
          // Uneven costs, so the queue's order and the finish order differ.
          std::this_thread::sleep_for(std::chrono::microseconds(100 * (index % 7)));
          return RunResult::Ok(index, {static_cast<double>(index) * 2});
        },
        [&](const RunResult& r) {
          if (inside.fetch_add(1) != 0) overlapped = true;
          std::this_thread::sleep_for(std::chrono::microseconds(50));
          ++seen[r.index];
          EXPECT_EQ(r.values[0], static_cast<double>(r.index) * 2);
          inside.fetch_sub(1);
        });
    EXPECT_FALSE(overlapped);
    ASSERT_EQ(seen.size(), pending.size()) << workers;
    for (std::size_t i : pending) EXPECT_EQ(seen[i], 1) << i;
  }
}

TEST(CampaignLocalEngine, DefaultIsOneWorkerPerCore) {
  EXPECT_EQ(MakeLocalEngine(0)->workers(),
            std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  EXPECT_THROW(MakeLocalEngine(-1), std::invalid_argument);
}

TEST(CampaignLocalEngine, AThrowingRunIsAFailedResultAndTheOthersFinish) {
  const auto engine = MakeLocalEngine(2);
  std::map<std::size_t, RunResult> got;
  engine->Run(
      {0, 1, 2, 3},
      [](std::size_t i) -> RunResult {
        if (i == 2) throw std::runtime_error("boom at 2");
        return RunResult::Ok(i);
      },
      [&](const RunResult& r) { got[r.index] = r; });
  ASSERT_EQ(got.size(), 4u);
  EXPECT_FALSE(got[2].ok);
  EXPECT_EQ(got[2].error, "boom at 2");
  EXPECT_TRUE(got[3].ok);
}

TEST(CampaignLocalEngine, AThrowingSinkStopsThePoolAndIsRethrown) {
  const auto engine = MakeLocalEngine(2);
  std::atomic<int> started{0};
  std::vector<std::size_t> pending(100);
  for (std::size_t i = 0; i < pending.size(); ++i) pending[i] = i;
  EXPECT_THROW(engine->Run(
                   pending,
                   [&](std::size_t i) {
                     ++started;
                     return RunResult::Ok(i);
                   },
                   [](const RunResult&) { throw std::runtime_error("disk full"); }),
               std::runtime_error);
  EXPECT_LE(started.load(), 4);  // at most one more run per worker after the failure
}

// A campaign's sink writes and fsyncs the journal: no worker waits for it. While the sink still
// holds the first result, the workers finish further runs (with one worker, the second run).
TEST(CampaignLocalEngine, TheWorkersGoOnWhileTheSinkWorks) {
  for (int workers : {1, 2}) {
    SCOPED_TRACE(std::to_string(workers) + " workers");
    const auto engine = MakeLocalEngine(workers);
    std::mutex mutex;
    std::condition_variable changed;
    int finished = 0, finished_meanwhile = 0;
    bool first = true, went_on = false;
    engine->Run(
        {0, 1, 2, 3},
        [&](std::size_t i) {
          {
            const std::lock_guard lock(mutex);
            ++finished;
          }
          changed.notify_all();
          return RunResult::Ok(i);
        },
        [&](const RunResult&) {
          if (!first) return;
          first = false;
          std::unique_lock lock(mutex);
          // 10 s: only a bound on the wait where the workers do wait for the sink.
          went_on = changed.wait_for(lock, std::chrono::seconds(10),
                                     [&] { return finished >= workers + 1; });
          finished_meanwhile = finished;
        });
    EXPECT_TRUE(went_on) << "runs finished while the sink held the first result: "
                         << finished_meanwhile;
  }
}

}  // namespace
}  // namespace dac::campaign
