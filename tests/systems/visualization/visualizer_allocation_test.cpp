// The Visualizer's publish allocates nothing under the RealtimeExecutor: 10⁴ free-run ticks of
// a diagram whose every input changes every tick and whose cloud moves at every publish (so both
// the frame and the cloud copies run). This binary counts heap allocations with the shared
// counter (support/allocation_counter.h: the real allocator observed, not a mock).
#include <gtest/gtest.h>

#include "dac/hardware/realtime/realtime_executor.h"
#include "dac/systems/visualization/visualizer.h"
#include "support/allocation_counter.h"
#include "visualization_test_support.h"

namespace dac::visualization {
namespace {

using test_support::g_allocations;

hardware::RealtimeExecutorConfig FreeRun() {
  hardware::RealtimeExecutorConfig config;
  config.tick_source = hardware::TickSource::kExternal;
  config.realtime = hardware::RealtimeConfig::kIgnore;
  return config;
}

TEST(VisualizerAllocation, CounterSeesAllocationsInsideTheLibraries) {
  const long before = g_allocations;
  VisualizerChannel channel(7, 256, 1000);
  EXPECT_GT(g_allocations - before, 2);
}

TEST(VisualizerAllocation, TenThousandTicksWithPublishesAllocateNothing) {
  VisualizerOptions options;
  options.publish_period = PublishPeriodForTick(1.0 / 30.0, 0.001);  // 33 ticks
  options.with_clearance_input = true;
  options.cloud_period = 0.0;  // every changed cloud is written
  // The cloud moves at every publish (hold = one period): every publish copies it.
  auto d = test::MakeVisualizerDiagram(7, options, test::BlobField(), options.publish_period, 1e-3);
  hardware::RealtimeExecutor executor(*d.diagram, nullptr, FreeRun());
  executor.Initialize();
  executor.Run(0.1);  // the first ticks may size lazy buffers (the executor's contract)
  VisualizerChannel& channel = *d.visualizer->channel();
  const std::uint64_t frames_before = channel.frames_written();
  const std::uint64_t clouds_before = channel.clouds_written();
  const long before = g_allocations;
  executor.Run(10.0);  // 10⁴ ticks of 1 ms
  const long allocations = g_allocations - before;
  const std::uint64_t frames = channel.frames_written() - frames_before;
  EXPECT_GE(frames, 300u);
  EXPECT_EQ(channel.clouds_written() - clouds_before, frames);
  EXPECT_EQ(allocations, 0) << allocations << " allocations over 10^4 ticks and " << frames
                            << " publishes";
}

}  // namespace
}  // namespace dac::visualization
