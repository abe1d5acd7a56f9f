// RealtimeExecutor ticks allocate nothing. This binary counts heap allocations with the shared
// counter (support/allocation_counter.h: the real allocator observed, not a mock).
#include <gtest/gtest.h>

#include <chrono>

#include "counter_diagram.h"
#include "dac/hardware/realtime/realtime_executor.h"
#include "support/allocation_counter.h"

namespace dac::hardware {
namespace {

using test_support::g_allocations;

using namespace std::chrono_literals;

// Guards the tests below against a counter that sees nothing.
TEST(RealtimeExecutorAllocation, CounterSeesAllocationsInsideTheLibraries) {
  const long before = g_allocations;
  auto diagram = test::MakeCounterDiagram(0.001);
  RealtimeExecutor executor(*diagram);
  EXPECT_GT(g_allocations - before, 10);
}

TEST(RealtimeExecutorAllocation, TenThousandFreeRunTicksAllocateNothing) {
  auto diagram = test::MakeCounterDiagram(0.001);
  RealtimeExecutorConfig config;
  config.tick_source = TickSource::kExternal;
  config.realtime = RealtimeConfig::kIgnore;
  RealtimeExecutor executor(*diagram, nullptr, config);
  std::int64_t monitored = 0;
  executor.set_monitor([&monitored](const TickInfo&, const systems::Context&) {
    ++monitored;
    return TickAction::kContinue;
  });
  executor.Initialize();
  const long before = g_allocations;
  executor.Run(10.0);  // 10⁴ ticks of 1 ms, back to back, from the very first
  const long allocations = g_allocations - before;
  EXPECT_EQ(executor.statistics().ticks, 10'000);
  EXPECT_EQ(monitored, 10'000);
  EXPECT_DOUBLE_EQ(test::Count(*diagram, executor.get_context()), 10'000.0);
  EXPECT_EQ(allocations, 0) << allocations << " allocations over 10^4 ticks";
}

TEST(RealtimeExecutorAllocation, TenThousandClockTicksAt50usAllocateNothing) {
  auto diagram = test::MakeCounterDiagram(0.00005);
  RealtimeExecutorConfig config;
  config.period = 50us;
  config.realtime = RealtimeConfig::kIgnore;
  RealtimeExecutor executor(*diagram, nullptr, config);
  executor.Initialize();
  const long before = g_allocations;
  executor.Run(0.5);  // 10⁴ deadlines (on a loaded machine some are skipped after overruns)
  const long allocations = g_allocations - before;
  const RealtimeStatistics& s = executor.statistics();
  EXPECT_EQ(s.ticks + s.skipped_deadlines, 10'000);
  EXPECT_GT(s.ticks, 100);
  EXPECT_EQ(allocations, 0) << allocations << " allocations over " << s.ticks << " ticks";
}

}  // namespace
}  // namespace dac::hardware
