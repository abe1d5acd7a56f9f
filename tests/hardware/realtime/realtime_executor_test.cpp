// RealtimeExecutor: what it refuses, that it ticks at its period (counts with loose bounds, never
// times), that the discrete state follows the ticks, stopping, statistics, the real-time setup
// and the exception path. The "hardware" of the hardware-driven test is a real pipe written by
// another thread (the block blocks on read(), as FriRobot blocks on its socket).
#include "dac/hardware/realtime/realtime_executor.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "counter_diagram.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/primitives/integrator.h"

namespace dac::hardware {
namespace {

using namespace std::chrono_literals;
using systems::Context;
using systems::DiscreteValues;
using systems::State;

RealtimeExecutorConfig Config(TickSource source, std::chrono::nanoseconds period = 1ms) {
  RealtimeExecutorConfig c;
  c.tick_source = source;
  c.period = period;
  c.realtime = RealtimeConfig::kIgnore;  // tests share a loaded 2-core machine
  return c;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// Counts its discrete updates; throws once its time reaches `throw_at`.
class Thrower final : public systems::LeafSystem {
 public:
  Thrower(double period, double throw_at) {
    DeclareDiscreteState(1);
    DeclarePeriodicDiscreteUpdateEvent(
        period, 0.0, [throw_at](const Context& c, DiscreteValues* next) {
          if (c.get_time() >= throw_at - 1e-12) throw std::runtime_error("boom");
          next->get_mutable_vector(0)[0] = c.get_discrete_state(0)[0] + 1;
        });
  }
};

/// A "hardware" block: its unrestricted update blocks on read() of one byte from a pipe and keeps
/// the number of bytes read and the last byte in its discrete state.
class PipeReader final : public systems::LeafSystem {
 public:
  PipeReader(int fd, double period) {
    DeclareDiscreteState(2);
    DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, [fd](const Context& c, State* next) {
      unsigned char byte = 0;
      if (::read(fd, &byte, 1) != 1) throw std::runtime_error("PipeReader: read failed");
      auto& x = next->get_mutable_discrete_state(0);
      x[0] = c.get_discrete_state(0)[0] + 1;
      x[1] = byte;
    });
  }
};

TEST(RealtimeExecutor, RefusesContinuousStateNamingTheSubsystems) {
  systems::DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<systems::Integrator>("plant", 3);
  auto* phantom = builder.AddNamedSystem<systems::Integrator>("phantom", 1);
  builder.ExportInput(plant->get_input_port(), "torque");
  builder.ExportInput(phantom->get_input_port(), "push");
  builder.AddNamedSystem<Thrower>("controller", 0.001, 1.0);
  auto diagram = builder.Build("scene");
  try {
    RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kClock));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_TRUE(Contains(what, "'plant' (3 continuous states)")) << what;
    EXPECT_TRUE(Contains(what, "'phantom' (1 continuous state)")) << what;
    EXPECT_FALSE(Contains(what, "controller")) << what;
    EXPECT_TRUE(Contains(what, "'scene'")) << what;
  }
}

TEST(RealtimeExecutor, RefusesAnEventPeriodThatIsNotAWholeNumberOfTicks) {
  auto diagram = test::MakeCounterDiagram(0.0015);
  try {
    RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kClock));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "'hold'")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "0.0015")) << e.what();
  }
  auto ok = test::MakeCounterDiagram(0.003);  // three ticks: fine
  EXPECT_NO_THROW(RealtimeExecutor(*ok, nullptr, Config(TickSource::kClock)));
}

TEST(RealtimeExecutor, RefusesABadConfigNamingTheField) {
  auto diagram = test::MakeCounterDiagram(0.001);
  RealtimeExecutorConfig c = Config(TickSource::kClock);
  c.period = 0ns;
  try {
    RealtimeExecutor executor(*diagram, nullptr, c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "period")) << e.what();
  }
  c = Config(TickSource::kClock);
  c.priority = 100;
  EXPECT_THROW(RealtimeExecutor(*diagram, nullptr, c), std::invalid_argument);
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kClock));
  EXPECT_THROW(executor.Run(-1.0), std::invalid_argument);
}

TEST(RealtimeExecutor, AnInputWithoutValueThrowsFromInitialize) {
  systems::DiagramBuilder builder;
  auto* hold = builder.AddNamedSystem<systems::ZeroOrderHold>("hold", 0.001, 1);
  builder.ExportInput(hold->get_input_port(), "u");
  auto diagram = builder.Build("open");
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kClock));
  try {
    executor.Initialize();
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_TRUE(Contains(e.what(), "hold")) << e.what();
  }
}

TEST(RealtimeExecutor, ClockTicksAtThePeriodAndTheStateFollowsTheTicks) {
  auto diagram = test::MakeCounterDiagram(0.001);
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kClock));
  EXPECT_EQ(executor.Run(0.2), ExecutorStatus::kReachedDuration);
  const RealtimeStatistics& s = executor.statistics();
  const std::string why = "ticks " + std::to_string(s.ticks) + ", skipped " +
                          std::to_string(s.skipped_deadlines) + ", overruns " +
                          std::to_string(s.overruns) + ", max latency " +
                          std::to_string(s.wake_latency.max_ns()) + " ns";
  // 200 deadlines of 1 ms: each either ran or was skipped after an overrun. Never more ticks than
  // deadlines; the lower bound is loose on purpose: this VM stalls for up to ~100 ms at times
  // (cyclictest saw 101 ms here), and the deadlines a stall covers are skipped, not run.
  EXPECT_EQ(s.ticks + s.skipped_deadlines, 200) << why;
  EXPECT_GE(s.ticks, 20) << why;
  EXPECT_LE(s.ticks, 200) << why;
  if (s.overruns == 0) {
    EXPECT_EQ(s.skipped_deadlines, 0);  // only an overrun skips
  }
  // One hold update per tick run (a skipped deadline's update runs once at the next tick).
  EXPECT_DOUBLE_EQ(test::Count(*diagram, executor.get_context()), static_cast<double>(s.ticks));
  EXPECT_EQ(executor.next_tick(), 200);
  // y = 2 × count
  EXPECT_DOUBLE_EQ(diagram->get_output_port(0).Eval(executor.get_context())[0], 2.0 * s.ticks);
}

TEST(RealtimeExecutor, FreeRunRunsEveryTickAndTimeIsTicksTimesPeriod) {
  auto diagram = test::MakeCounterDiagram(0.002);  // every other tick
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kExternal));
  EXPECT_EQ(executor.Run(1.0), ExecutorStatus::kReachedDuration);
  EXPECT_EQ(executor.statistics().ticks, 1000);
  EXPECT_EQ(executor.statistics().overruns, 0);
  EXPECT_EQ(executor.statistics().skipped_deadlines, 0);
  EXPECT_DOUBLE_EQ(test::Count(*diagram, executor.get_context()), 500.0);
  EXPECT_NEAR(executor.get_context().get_time(), 0.999, 1e-12);
  // A second Run continues where the first stopped.
  executor.Run(0.01);
  EXPECT_EQ(executor.next_tick(), 1010);
  EXPECT_DOUBLE_EQ(test::Count(*diagram, executor.get_context()), 505.0);
}

TEST(RealtimeExecutor, HardwareDrivenTicksFollowTheBlockingBlock) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  systems::DiagramBuilder builder;
  builder.AddNamedSystem<PipeReader>("robot", fds[0], 0.001);
  auto diagram = builder.Build("hardware_loop");
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kExternal));
  std::thread hardware([fd = fds[1]] {
    for (int k = 0; k < 50; ++k) {
      std::this_thread::sleep_for(1ms);
      const unsigned char byte = static_cast<unsigned char>(k);
      if (::write(fd, &byte, 1) != 1) return;
    }
  });
  EXPECT_EQ(executor.Run(0.05), ExecutorStatus::kReachedDuration);
  hardware.join();
  ::close(fds[0]);
  ::close(fds[1]);
  const auto& x = executor.get_context().get_subcontext(0).get_discrete_state(0);
  EXPECT_EQ(executor.statistics().ticks, 50);
  EXPECT_DOUBLE_EQ(x[0], 50.0);  // one measurement per tick
  EXPECT_DOUBLE_EQ(x[1], 49.0);  // the last one
}

TEST(RealtimeExecutor, StopFromAnotherThreadEndsAnUnboundedRun) {
  auto diagram = test::MakeCounterDiagram(0.001);
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kClock));
  std::thread stopper([&executor] {
    std::this_thread::sleep_for(50ms);
    executor.Stop();
  });
  EXPECT_EQ(executor.Run(std::numeric_limits<double>::infinity()), ExecutorStatus::kStopRequested);
  stopper.join();
  const std::int64_t ticks = executor.statistics().ticks;
  EXPECT_DOUBLE_EQ(test::Count(*diagram, executor.get_context()), static_cast<double>(ticks));
  // The request was cleared: the next Run runs.
  EXPECT_EQ(executor.Run(0.005), ExecutorStatus::kReachedDuration);
  EXPECT_GT(executor.statistics().ticks, ticks);
}

TEST(RealtimeExecutor, TheMonitorSeesEveryTickAndCanStop) {
  auto diagram = test::MakeCounterDiagram(0.001);
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kExternal));
  std::vector<std::int64_t> seen;
  seen.reserve(100);
  executor.set_monitor([&](const TickInfo& info, const Context& context) {
    seen.push_back(info.tick);
    EXPECT_DOUBLE_EQ(info.time, context.get_time());
    EXPECT_DOUBLE_EQ(test::Count(*diagram, context), static_cast<double>(info.tick + 1));
    return info.tick == 9 ? TickAction::kStop : TickAction::kContinue;
  });
  EXPECT_EQ(executor.Run(1.0), ExecutorStatus::kMonitorStopped);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(executor.statistics().ticks, 10);
}

TEST(RealtimeExecutor, StatisticsAreConsistent) {
  auto diagram = test::MakeCounterDiagram(0.001);
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kClock));
  TickInfo first, last;
  bool have_first = false;
  executor.set_monitor([&](const TickInfo& info, const Context&) {
    if (!have_first) first = info;
    have_first = true;
    last = info;
    return TickAction::kContinue;
  });
  executor.Run(0.1);
  const RealtimeStatistics& s = executor.statistics();
  ASSERT_GT(s.ticks, 1);
  for (const DurationHistogram* h : {&s.wake_latency, &s.compute_time}) {
    EXPECT_EQ(h->total(), static_cast<std::uint64_t>(s.ticks));
    std::uint64_t sum = h->overflow();
    for (auto c : h->counts()) sum += c;
    EXPECT_EQ(sum, h->total());
    EXPECT_LE(h->Percentile(0.5), h->Percentile(0.99));
    EXPECT_LE(h->Percentile(0.99), h->max_ns());
    EXPECT_LE(h->min_ns(), h->max_ns());
  }
  EXPECT_EQ(s.period.total(), static_cast<std::uint64_t>(s.ticks - 1));
  // The measured periods add up to the last wake minus the first: the deadlines in between plus
  // the difference of the two wake-up latencies (all in whole nanoseconds).
  const double sum_of_periods = s.period.mean_ns() * static_cast<double>(s.period.total());
  const double expected = static_cast<double>((last.tick - first.tick) * 1'000'000 +
                                              last.wake_latency_ns - first.wake_latency_ns);
  EXPECT_NEAR(sum_of_periods, expected, 1.0);
  executor.ResetStatistics();
  EXPECT_EQ(executor.statistics().ticks, 0);
  EXPECT_EQ(executor.statistics().wake_latency.total(), 0u);
}

TEST(RealtimeExecutor, AnExceptionInATickStopsAndNamesTickTimeAndSystem) {
  systems::DiagramBuilder builder;
  builder.AddNamedSystem<Thrower>("fine", 0.001, 1e9);
  builder.AddNamedSystem<Thrower>("bad", 0.001, 0.005);
  auto diagram = builder.Build("controller");
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kExternal));
  try {
    executor.Run(1.0);
    FAIL() << "expected RealtimeExecutorError";
  } catch (const RealtimeExecutorError& e) {
    const std::string what = e.what();
    EXPECT_TRUE(Contains(what, "tick 5 at t = 0.005 s")) << what;
    EXPECT_TRUE(Contains(what, "discrete update of 'bad' (in 'controller')")) << what;
    EXPECT_TRUE(Contains(what, "boom")) << what;
    try {
      std::rethrow_if_nested(e);
      FAIL() << "no nested exception";
    } catch (const std::runtime_error& inner) {
      EXPECT_STREQ(inner.what(), "boom");
    }
  }
  EXPECT_EQ(executor.statistics().ticks, 5);
  EXPECT_EQ(executor.next_tick(), 6);
  // The failing phase was discarded for every leaf: 'fine' kept its count from tick 4.
  EXPECT_DOUBLE_EQ(executor.get_context().get_subcontext(0).get_discrete_state(0)[0], 5.0);
}

TEST(RealtimeExecutor, AnExceptionInTheMonitorNamesTheMonitor) {
  auto diagram = test::MakeCounterDiagram(0.001);
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kExternal));
  executor.set_monitor([](const TickInfo& info, const Context&) {
    if (info.tick == 3) throw std::runtime_error("monitor fault");
    return TickAction::kContinue;
  });
  try {
    executor.Run(1.0);
    FAIL();
  } catch (const RealtimeExecutorError& e) {
    EXPECT_TRUE(Contains(e.what(), "tick 3")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "the monitor of 'counter' threw: monitor fault")) << e.what();
  }
}

// The setup path with a request that fails everywhere (a CPU that does not exist): kEnforce
// throws naming the call, kBestEffort warns once and runs, and the thread's policy is restored.
TEST(RealtimeExecutor, RealtimeSetupEnforceThrowsAndBestEffortWarnsOnce) {
  auto diagram = test::MakeCounterDiagram(0.001);
  RealtimeExecutorConfig c = Config(TickSource::kClock);
  c.cpu = CPU_SETSIZE - 1;
  c.lock_memory = false;  // keep the test process unlocked
  c.realtime = RealtimeConfig::kEnforce;
  const int policy_before = sched_getscheduler(0);
  {
    RealtimeExecutor executor(*diagram, nullptr, c);
    try {
      executor.Run(0.005);
      FAIL() << "expected RealtimeSetupError";
    } catch (const RealtimeSetupError& e) {
      EXPECT_TRUE(
          Contains(e.what(), "pthread_setaffinity_np(cpu " + std::to_string(CPU_SETSIZE - 1) + ")"))
          << e.what();
      EXPECT_TRUE(Contains(e.what(), "kEnforce")) << e.what();
    }
    EXPECT_EQ(executor.statistics().ticks, 0);
  }
  EXPECT_EQ(sched_getscheduler(0), policy_before);
  c.realtime = RealtimeConfig::kBestEffort;
  RealtimeExecutor executor(*diagram, nullptr, c);
  ::testing::internal::CaptureStderr();
  executor.Run(0.005);
  executor.Run(0.005);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(executor.setup_status().attempted);
  EXPECT_FALSE(executor.setup_status().ok());
  EXPECT_FALSE(executor.setup_status().pinned);
  size_t warnings = 0;
  for (size_t at = err.find("WARNING"); at != std::string::npos; at = err.find("WARNING", at + 1))
    ++warnings;
  EXPECT_EQ(warnings, 1u) << err;
  EXPECT_TRUE(Contains(err, "pthread_setaffinity_np")) << err;
  EXPECT_GT(executor.statistics().ticks, 0);
  EXPECT_EQ(sched_getscheduler(0), policy_before);
}

TEST(RealtimeExecutor, IgnoreTriesNothing) {
  auto diagram = test::MakeCounterDiagram(0.001);
  RealtimeExecutor executor(*diagram, nullptr, Config(TickSource::kExternal));
  executor.Run(0.003);
  EXPECT_FALSE(executor.setup_status().attempted);
  EXPECT_TRUE(executor.setup_status().ok());
}

// Histogram invariants on random durations.
RC_GTEST_PROP(DurationHistogramProperty, TotalsPercentilesAndMaxAreConsistent, ()) {
  const int bins = *rc::gen::inRange(1, 200);
  const std::int64_t width = *rc::gen::inRange<std::int64_t>(1, 5000);
  const auto values = *rc::gen::nonEmpty(rc::gen::container<std::vector<std::int64_t>>(
      rc::gen::inRange<std::int64_t>(-10, 2'000'000)));
  DurationHistogram h(bins, width);
  std::uint64_t beyond = 0;
  for (std::int64_t v : values) {
    h.Add(v);
    if (std::max<std::int64_t>(v, 0) / width >= bins) ++beyond;
  }
  RC_ASSERT(h.total() == values.size());
  RC_ASSERT(h.overflow() == beyond);
  RC_ASSERT(h.max_ns() ==
            std::max<std::int64_t>(0, *std::max_element(values.begin(), values.end())));
  RC_ASSERT(h.min_ns() ==
            std::max<std::int64_t>(0, *std::min_element(values.begin(), values.end())));
  const double p = *rc::gen::inRange(0, 1001) / 1000.0;
  RC_ASSERT(h.Percentile(0.0) <= h.Percentile(p));
  RC_ASSERT(h.Percentile(p) <= h.Percentile(1.0));
  RC_ASSERT(h.Percentile(1.0) <= h.max_ns());
  // The p-quantile's bin: at least ceil(p·n) values are ≤ Percentile(p).
  const std::int64_t q = h.Percentile(p);
  const auto at_most =
      static_cast<std::uint64_t>(std::count_if(values.begin(), values.end(), [q](std::int64_t v) {
        return std::max<std::int64_t>(v, 0) <= q;
      }));
  RC_ASSERT(at_most >=
            static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(values.size()))));
}

}  // namespace
}  // namespace dac::hardware
