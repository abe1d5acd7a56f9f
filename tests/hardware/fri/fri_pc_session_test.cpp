// FriPcSession on real loopback UDP: a thread plays the KRC (KrcLink + UdpSocket at 1 ms) and the
// test thread answers as the PC, for about one second.
#include "dac/hardware/fri/fri_pc_session.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "dac/hardware/fri/krc_link.h"

namespace dac::hardware {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using fri::InterfaceState;

const std::array<double, fri::kNumJoints> kTorque = {0.5, -0.5, 1, -1, 2, -2, 3};

struct KrcResult {
  int cycles = 0;
  int cycles_in_cmd = 0;
  bool saw_torque = false;
  fri::InterfaceStatistics last_stats{};
  std::uint64_t command_gaps = 0;
  std::uint64_t late = 0;
  std::uint64_t foreign = 0;
};

// The emulated KRC (no dynamics): measurements at a fixed 1 ms period for `cycles` cycles.
KrcResult RunKrc(UdpSocket& sock, Endpoint pc, int cycles, const KrcLinkConfig& cfg) {
  KrcResult res;
  KrcLink link(cfg);
  link.Open();
  fri::MeasurementPacket m;
  for (int i = 0; i < fri::kNumJoints; ++i) m.data.cmd_jnt_pos[i] = 0.1f * static_cast<float>(i);
  std::array<std::uint8_t, 2048> buf{};
  const auto t0 = Clock::now();
  auto next = t0;
  auto now_s = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  for (int k = 0; k < cycles; ++k) {
    link.WriteMeasurement(now_s(), m);
    sock.Send(fri::Encode(m), pc);
    // Wait for the answer until this cycle's deadline; check the socket at least once, so an
    // answer that arrived while this thread was descheduled still counts. After a stall longer
    // than a cycle, resynchronise instead of sending a burst of catch-up measurements.
    next = std::max(next + 1ms, Clock::now());
    do {
      const auto left = std::max<Clock::duration>(next - Clock::now(), 0ns);
      const auto r = sock.Receive(buf, left);
      if (r.status != UdpSocket::Status::kOk) continue;
      const auto d = fri::DecodeCommand(std::span<const std::uint8_t>(buf.data(), r.size));
      if (d.ok()) link.OnCommand(d.value(), now_s());
    } while (Clock::now() < next);
    link.EndCycle();
    ++res.cycles;
    if (link.state() == InterfaceState::kCommand) ++res.cycles_in_cmd;
    if (link.has_active_command() && link.active_command().add_jnt_trq[6] == 3.0f)
      res.saw_torque = true;
  }
  res.last_stats = link.stats();
  res.command_gaps = link.command_sequence().missing();
  res.late = link.late_commands();
  res.foreign = sock.stats().dropped_foreign;
  return res;
}

TEST(FriPcSession, OneSecondLoopbackExchangeReachesCommandWithReflectedCounters) {
  FriPcSessionConfig cfg;
  cfg.bind = Endpoint::Loopback(0);
  cfg.krc = Endpoint::Loopback(0);  // the KRC's address, any port
  cfg.client.request_command = true;
  // A shared 2-core VM under load stalls threads for tens of ms (tests/README.md): this test checks
  // the protocol over real sockets, not the machine's timing, so neither side may fault on a stall
  // (the timing-driven drops are tested deterministically in krc_link_test / fri_client_test).
  cfg.client.timeout_cycles = 1000;
  FriPcSession pc(cfg);
  UdpSocket krc_sock(Endpoint::Loopback(0));
  krc_sock.SetPeerFilter(pc.local());

  KrcLinkConfig krc_cfg;
  krc_cfg.quality_down = 1;
  krc_cfg.quality_bad = 0;  // quality never falls below BAD: no drop on a stall
  KrcResult res;
  std::atomic<bool> done{false};
  std::thread krc([&] {
    res = RunKrc(krc_sock, pc.local(), 1000, krc_cfg);
    done = true;
  });
  int answered = 0;
  std::uint16_t last_refl_expected = 0;
  int refl_errors = 0;
  while (!done) {
    if (pc.Receive(5ms) != FriPcSession::Event::kMeasurement) continue;
    last_refl_expected = pc.client().last_measurement().header.send_seq_count;
    ASSERT_TRUE(pc.Answer(kTorque));
    if (pc.last_command().header.refl_seq_count != last_refl_expected) ++refl_errors;
    ++answered;
  }
  krc.join();

  SCOPED_TRACE(::testing::Message()
               << "answered " << answered << ", cycles in CMD " << res.cycles_in_cmd
               << ", answer rate " << res.last_stats.answer_rate << ", latency "
               << res.last_stats.latency << " s, jitter " << res.last_stats.jitter << " s, misses "
               << res.last_stats.miss_counter << ", late " << res.late);
  // Recorded in the gtest XML output (--gtest_output=xml) for the record of a run.
  RecordProperty("answered", answered);
  RecordProperty("cycles_in_cmd", res.cycles_in_cmd);
  RecordProperty("krc_miss_counter", static_cast<int>(res.last_stats.miss_counter));
  RecordProperty("krc_answer_rate_permille", static_cast<int>(1000 * res.last_stats.answer_rate));
  RecordProperty("krc_latency_us", static_cast<int>(1e6 * res.last_stats.latency));
  RecordProperty("krc_jitter_us", static_cast<int>(1e6 * res.last_stats.jitter));
  EXPECT_EQ(res.cycles, 1000);
  EXPECT_GT(answered, 500);
  EXPECT_EQ(refl_errors, 0);
  // The KRC reflected the PC's send count: the newest measurement reflects one of the PC's last
  // few commands (exactly the previous one unless a thread stalled).
  const auto lag = static_cast<std::uint16_t>(pc.last_command().header.send_seq_count -
                                              pc.client().last_measurement().header.refl_seq_count);
  EXPECT_GE(lag, 1);
  EXPECT_LE(lag, 50);
  EXPECT_GT(res.cycles_in_cmd, 300);  // PERFECT after ~90 timely cycles, then CMD
  EXPECT_TRUE(res.saw_torque);
  EXPECT_EQ(res.command_gaps, 0u);  // the PC sent one answer per measurement, none lost
  EXPECT_EQ(res.foreign, 0u);
  EXPECT_EQ(pc.client().fault(), FriFault::kNone) << ToString(pc.client().fault());
  // Statistics the KRC wrote: answers in time, latency within the cycle.
  EXPECT_GT(res.last_stats.answer_rate, 0.3f);
  EXPECT_FLOAT_EQ(res.last_stats.miss_rate, 1.0f - res.last_stats.answer_rate);
  EXPECT_GT(res.last_stats.latency, 0.0f);
  EXPECT_LT(res.last_stats.latency, 0.005f);  // < 1 ms unless stalled mid-cycle
  EXPECT_GE(res.last_stats.jitter, 0.0f);
  EXPECT_EQ(pc.client().measurement_sequence().duplicates(), 0u);
  // What the PC saw of them in the last measurement matches the KRC's own record closely.
  EXPECT_EQ(pc.client().last_measurement().intf.state, InterfaceState::kCommand);
  EXPECT_GT(pc.client().last_measurement().intf.stats.answer_rate, 0.3f);
}

TEST(FriPcSession, RejectsWrongSizeAndForeignDatagramsAndTimesOut) {
  FriPcSessionConfig cfg;
  cfg.bind = Endpoint::Loopback(0);
  UdpSocket krc(Endpoint::Loopback(0));
  UdpSocket stranger(Endpoint::Loopback(0));
  cfg.krc = krc.local();
  FriPcSession pc(cfg);

  fri::MeasurementPacket m;
  m.intf.state = InterfaceState::kMonitor;
  m.intf.desired_msr_sample_time = 0.001f;
  const auto good = fri::Encode(m);
  ASSERT_TRUE(stranger.Send(good, pc.local()));
  EXPECT_EQ(pc.Receive(20ms), FriPcSession::Event::kTimeout);
  EXPECT_EQ(pc.socket().stats().dropped_foreign, 1u);

  std::vector<std::uint8_t> shorter(good.begin(), good.end() - 1);
  ASSERT_TRUE(krc.Send(shorter, pc.local()));
  EXPECT_EQ(pc.Receive(1s), FriPcSession::Event::kRejected);
  ASSERT_TRUE(pc.last_error().has_value());
  EXPECT_THAT(pc.last_error()->Message(), ::testing::HasSubstr("has 915 bytes, expected 916"));

  std::vector<std::uint8_t> longer(3000, 0);
  ASSERT_TRUE(krc.Send(longer, pc.local()));
  EXPECT_EQ(pc.Receive(1s), FriPcSession::Event::kRejected);  // truncated → wrong size
  EXPECT_EQ(pc.rejected(fri::DecodeErrorCode::kWrongSize), 2u);
  EXPECT_FALSE(pc.client().has_measurement());

  ASSERT_TRUE(krc.Send(good, pc.local()));
  EXPECT_EQ(pc.Receive(1s), FriPcSession::Event::kMeasurement);
  ASSERT_TRUE(pc.Answer(kTorque));
  std::array<std::uint8_t, 512> buf{};
  const auto r = krc.Receive(buf, 1s);
  ASSERT_EQ(r.status, UdpSocket::Status::kOk);
  EXPECT_TRUE(fri::DecodeCommand(std::span<const std::uint8_t>(buf.data(), r.size)).ok());
  ASSERT_TRUE(krc.Send(good, pc.local()));
  EXPECT_EQ(pc.Receive(1s), FriPcSession::Event::kStale);  // same send count again

  // Silence for more than 3 cycles: the bounded wait returns and the client latches a timeout.
  const auto t0 = Clock::now();
  EXPECT_EQ(pc.Receive(10ms), FriPcSession::Event::kTimeout);
  EXPECT_LT(Clock::now() - t0, 3 * 10ms + 50ms);  // 50 ms slack: shared VM
  EXPECT_EQ(pc.client().fault(), FriFault::kTimeout);
}

// ---- one KRC: the lock ----

fri::MeasurementPacket Measurement(std::uint16_t seq) {
  fri::MeasurementPacket m;
  m.header.send_seq_count = seq;
  m.intf.state = InterfaceState::kMonitor;
  m.intf.desired_msr_sample_time = 0.001f;
  return m;
}

TEST(FriPcSession, WithoutAConfiguredKrcTheFirstValidSenderIsLockedAndOthersDroppedBeforeDecoding) {
  FriPcSessionConfig cfg;
  cfg.bind = Endpoint::Loopback(0);
  FriPcSession pc(cfg);
  UdpSocket garbage(Endpoint::Loopback(0));
  UdpSocket krc(Endpoint::Loopback(0));
  UdpSocket intruder(Endpoint::Loopback(0));
  EXPECT_FALSE(pc.locked_peer().has_value());

  // A datagram that fails the codec does not lock: its sender may still become the KRC later.
  ASSERT_TRUE(garbage.Send(std::vector<std::uint8_t>(10, 0), pc.local()));
  EXPECT_EQ(pc.Receive(1s), FriPcSession::Event::kRejected);
  EXPECT_FALSE(pc.locked_peer().has_value());

  ASSERT_TRUE(krc.Send(fri::Encode(Measurement(1)), pc.local()));
  EXPECT_EQ(pc.Receive(1s), FriPcSession::Event::kMeasurement);
  ASSERT_TRUE(pc.locked_peer().has_value());
  EXPECT_EQ(*pc.locked_peer(), krc.local());

  // The intruder (another port of the same address) sends valid, newer measurements: dropped
  // before decoding (no rejection, no stale), counted; the KRC's next one goes through.
  for (std::uint16_t k = 0; k < 5; ++k) {
    ASSERT_TRUE(
        intruder.Send(fri::Encode(Measurement(static_cast<std::uint16_t>(100 + k))), pc.local()));
  }
  ASSERT_TRUE(garbage.Send(fri::Encode(Measurement(200)), pc.local()));
  ASSERT_TRUE(krc.Send(fri::Encode(Measurement(2)), pc.local()));
  EXPECT_EQ(pc.Receive(1s), FriPcSession::Event::kMeasurement);
  EXPECT_EQ(pc.client().last_measurement().header.send_seq_count, 2);
  EXPECT_EQ(pc.socket().stats().dropped_foreign, 6u);
  EXPECT_EQ(pc.rejected(fri::DecodeErrorCode::kWrongSize), 1u);  // the garbage before the lock
  // The answer goes to the KRC.
  ASSERT_TRUE(pc.Answer(kTorque));
  std::array<std::uint8_t, 512> buf{};
  EXPECT_EQ(krc.Receive(buf, 1s).status, UdpSocket::Status::kOk);
  EXPECT_EQ(intruder.Receive(buf, 0ns).status, UdpSocket::Status::kTimeout);
}

TEST(FriPcSession, AConfiguredAddressWithPortZeroLocksToTheFirstValidPortFromIt) {
  FriPcSessionConfig cfg;
  cfg.bind = Endpoint::Loopback(0);
  cfg.krc = Endpoint::Loopback(0);  // the KRC's address, its port not known in advance
  FriPcSession pc(cfg);
  UdpSocket krc(Endpoint::Loopback(0));
  UdpSocket intruder(Endpoint::Loopback(0));
  ASSERT_TRUE(krc.Send(fri::Encode(Measurement(1)), pc.local()));
  EXPECT_EQ(pc.Receive(1s), FriPcSession::Event::kMeasurement);
  EXPECT_EQ(*pc.locked_peer(), krc.local());
  ASSERT_TRUE(intruder.Send(fri::Encode(Measurement(50)), pc.local()));
  EXPECT_EQ(pc.Receive(30ms), FriPcSession::Event::kTimeout);
  EXPECT_EQ(pc.socket().stats().dropped_foreign, 1u);
  EXPECT_EQ(pc.client().last_measurement().header.send_seq_count, 1);
}

TEST(FriPcSession, AcceptAnySenderDecodesEverySenderAndAnswersEachItsOwn) {
  FriPcSessionConfig cfg;
  cfg.bind = Endpoint::Loopback(0);
  cfg.accept_any_sender = true;
  FriPcSession pc(cfg);
  EXPECT_TRUE(pc.accepts_any_sender());
  UdpSocket a(Endpoint::Loopback(0));
  UdpSocket b(Endpoint::Loopback(0));
  ASSERT_TRUE(a.Send(fri::Encode(Measurement(1)), pc.local()));
  EXPECT_EQ(pc.Receive(1s), FriPcSession::Event::kMeasurement);
  ASSERT_TRUE(b.Send(fri::Encode(Measurement(2)), pc.local()));
  EXPECT_EQ(pc.Receive(1s), FriPcSession::Event::kMeasurement);  // not locked
  EXPECT_FALSE(pc.locked_peer().has_value());
  EXPECT_EQ(pc.socket().stats().dropped_foreign, 0u);
  ASSERT_TRUE(pc.Answer(kTorque));
  std::array<std::uint8_t, 512> buf{};
  EXPECT_EQ(b.Receive(buf, 1s).status, UdpSocket::Status::kOk);
}

}  // namespace
}  // namespace dac::hardware
