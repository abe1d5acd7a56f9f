// MarkerReceiver's update allocates nothing on the authenticated stream: 10⁴ RealtimeExecutor
// ticks, each draining a version 2 frame whose tag it verifies (and every tenth tick a forged one
// it rejects), counted with the shared allocation counter (support/allocation_counter.h: the real
// allocator observed, not a mock). The frames are signed and sent from the tick's monitor, into a
// buffer made before the run, so the count is the receiver's (and the executor's) alone.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "dac/hardware/markers/marker_receiver.h"
#include "dac/hardware/realtime/realtime_executor.h"
#include "support/allocation_counter.h"

namespace dac::hardware {
namespace {

using test_support::g_allocations;

MarkerKey TestKey() {
  std::array<std::uint8_t, MarkerKey::kSize> k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(3 * i + 1);
  return MarkerKey::FromBytes(k);
}

TEST(MarkerReceiverAllocation, TenThousandTicksVerifyingTagsAllocateNothing) {
  const MarkerKey key = TestKey();
  MarkerReceiverConfig cfg;
  cfg.bind = Endpoint::Loopback(0);
  cfg.key = key;
  MarkerReceiver rx(cfg);
  RealtimeExecutorConfig config;
  config.tick_source = TickSource::kExternal;  // back to back
  config.realtime = RealtimeConfig::kIgnore;
  RealtimeExecutor executor(rx, nullptr, config);
  executor.Initialize();
  const Endpoint to = rx.GetSocket(executor.get_context()).local();

  UdpSocket tx(Endpoint::Loopback(0));
  MarkerPacket p;  // the paper's two markers
  p.Add(-0.01f, 0.0f, 0.004f);
  p.Add(0.01f, 0.0f, 0.004f);
  std::vector<std::uint8_t> buffer(kMaxAuthenticatedMarkerPacketSize);
  std::uint64_t frame = 0, sent = 0, forged = 0;
  executor.set_monitor([&](const TickInfo&, const systems::Context&) {
    p.frame = ++frame;
    const std::size_t size = Encode(p, key, buffer);
    if (frame % 10 == 0) {
      buffer[size - 1] ^= 0x01;
      ++forged;
    }
    if (tx.Send(std::span<const std::uint8_t>(buffer.data(), size), to)) ++sent;
    return TickAction::kContinue;
  });
  executor.Run(0.01);  // the first frames: the cloud takes its size
  const std::uint64_t forged_before = forged;
  const long before = g_allocations;
  executor.Run(10.0);  // 10⁴ ticks of 1 ms
  const long allocations = g_allocations - before;
  const MarkerStreamStats& st = rx.GetState(executor.get_context()).status.stats;
  EXPECT_EQ(allocations, 0) << allocations << " allocations over 10^4 ticks";
  // It did the work: all but the datagram still in flight were verified; the forged ones refused.
  EXPECT_GE(st.accepted_authenticated + st.rejected_total() + 1, sent);
  EXPECT_GE(st.rejected_of(MarkerDecodeErrorCode::kBadTag), forged - forged_before);
  EXPECT_LE(st.rejected_of(MarkerDecodeErrorCode::kBadTag), forged);
  EXPECT_EQ(st.rejected_total(), st.rejected_of(MarkerDecodeErrorCode::kBadTag));
  EXPECT_GT(st.accepted_authenticated, 8'000u);
}

}  // namespace
}  // namespace dac::hardware
