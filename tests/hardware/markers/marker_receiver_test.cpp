// MarkerReceiver on real loopback UDP: frames become the cloud, the age grows when the stream
// stops, garbage is counted and ignored, frame order is enforced; the authenticated stream
// (version 2: forged, truncated, replayed and wrong-key datagrams each dropped and counted); the
// socket's lifecycle (a resource of the context: opened by the drivers' Initialize, never by a
// getter, a clone opens its own, closing frees the port, a port in use fails Initialize); and
// against the dac_marker_sender process (phantom motion, --drop-after, a CSV file).
#include "dac/hardware/markers/marker_receiver.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <rapidcheck/gtest.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "dac/hardware/realtime/realtime_executor.h"
#include "dac/systems/analysis/simulator.h"

extern char** environ;

namespace dac::hardware {
namespace {

using ::testing::HasSubstr;
using Code = MarkerDecodeErrorCode;
constexpr double kPeriod = 0.001;

MarkerPacket Frame(std::uint64_t number, std::initializer_list<std::array<float, 4>> markers,
                   double timestamp = 0) {
  MarkerPacket p;
  p.frame = number;
  p.timestamp = timestamp;
  for (const auto& m : markers) p.Add(m[0], m[1], m[2], m[3] != 0);
  return p;
}

/// The fixture's receiver takes the unauthenticated version 1 (set explicitly) unless the test
/// gives it a key: most tests below are about the stream's logic, not its authentication.
class MarkerReceiverTest : public ::testing::Test {
 protected:
  void Start(MarkerReceiverConfig cfg = {}) {
    if (!cfg.key) cfg.accept_unauthenticated = true;
    cfg.bind = Endpoint::Loopback(0);
    cfg.period = kPeriod;
    rx_ = std::make_unique<MarkerReceiver>(cfg);
    sim_ = std::make_unique<systems::Simulator>(*rx_);
    sim_->Initialize();    // binds
    sim_->AdvanceTo(0.0);  // the update at t = 0; each Step() is then one update
    to_ = rx_->GetSocket(sim_->get_context()).local();
  }
  void SendBytes(const std::vector<std::uint8_t>& bytes) { ASSERT_TRUE(tx_.Send(bytes, to_)); }
  void Send(const MarkerPacket& p) { SendBytes(Encode(p)); }

  /// Waits (bounded: 2 s of wall time) until a datagram is readable, then runs one update.
  void Step() {
    pollfd pfd{rx_->GetSocket(sim_->get_context()).native_handle(), POLLIN, 0};
    poll(&pfd, 1, 2000);
    Advance(kPeriod);
  }
  /// Advances to the event time nearest t + dt (k × period, as the Simulator computes it, so
  /// the context time is exactly the time of the last update).
  void Advance(double dt) { sim_->AdvanceTo(0.0 + std::round((time() + dt) / kPeriod) * kPeriod); }
  double time() const { return sim_->get_context().get_time(); }

  const MarkerReceiverState& state() const { return rx_->GetState(sim_->get_context()); }
  const MarkerStreamStats& stats() const { return state().status.stats; }
  const constraints::PointCloud& cloud() const {
    return rx_->get_cloud_output_port().Eval(sim_->get_context());
  }
  double age() const { return rx_->get_age_output_port().Eval(sim_->get_context())[0]; }
  const MarkerStreamStatus& status_output() const {
    return rx_->get_status_output_port().Eval(sim_->get_context());
  }

  UdpSocket tx_{Endpoint::Loopback(0)};
  Endpoint to_;
  std::unique_ptr<MarkerReceiver> rx_;
  std::unique_ptr<systems::Simulator> sim_;
};

TEST_F(MarkerReceiverTest, ConstructorRejectsBadConfigNamingTheOption) {
  const auto bad = [](auto edit, const char* option) {
    MarkerReceiverConfig c;
    c.bind = Endpoint::Loopback(0);
    c.accept_unauthenticated = true;
    edit(c);
    try {
      MarkerReceiver r(c);
      ADD_FAILURE() << "accepted a bad " << option;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(option));
    }
  };
  bad([](MarkerReceiverConfig& c) { c.period = 0; }, "period");
  bad([](MarkerReceiverConfig& c) { c.period = std::nan(""); }, "period");
  bad([](MarkerReceiverConfig& c) { c.max_markers = 0; }, "max_markers");
  bad([](MarkerReceiverConfig& c) { c.max_markers = kMaxMarkers + 1; }, "max_markers");
  bad([](MarkerReceiverConfig& c) { c.max_datagrams_per_update = 0; }, "max_datagrams");
  bad([](MarkerReceiverConfig& c) { c.max_authenticated_per_update = 0; }, "max_authenticated");
  bad([](MarkerReceiverConfig& c) { c.restart_after = -1; }, "restart_after");
  bad([](MarkerReceiverConfig& c) { c.assumed_latency = -0.01; }, "assumed_latency");
  bad([](MarkerReceiverConfig& c) { c.assumed_latency = 2.0; }, "assumed_latency");
  bad([](MarkerReceiverConfig& c) { c.assumed_latency = std::nan(""); }, "assumed_latency");
  // Neither a key nor an explicit opt-in to version 1: refused (secure by default).
  bad([](MarkerReceiverConfig& c) { c.accept_unauthenticated = false; }, "no key");
  bad([](MarkerReceiverConfig& c) { c.accept_unauthenticated = false; }, "accept_unauthenticated");
}

TEST_F(MarkerReceiverTest, HasItsPortsAndNoInputs) {
  Start();
  EXPECT_EQ(rx_->num_input_ports(), 0);
  ASSERT_EQ(rx_->num_output_ports(), 3);
  EXPECT_EQ(rx_->get_cloud_output_port().get_name(), "cloud");
  EXPECT_EQ(rx_->get_age_output_port().get_name(), "age");
  EXPECT_EQ(rx_->get_age_output_port().size(), 1);
  EXPECT_EQ(rx_->get_status_output_port().get_name(), "status");
}

TEST_F(MarkerReceiverTest, BeforeTheFirstFrameTheCloudIsEmptyAndTheAgeInfinite) {
  Start();
  Advance(0.01);
  EXPECT_TRUE(cloud().empty());
  EXPECT_EQ(cloud().timestamp(), 0.0);
  EXPECT_EQ(age(), std::numeric_limits<double>::infinity());
  EXPECT_FALSE(status_output().has_frame);
  EXPECT_GE(stats().updates, 10u);  // one per ms
}

TEST_F(MarkerReceiverTest, FramesArriveAndBecomeTheCloudWithoutTheInvisibleMarkers) {
  MarkerReceiverConfig cfg;
  cfg.frame = "optotrak";
  Start(cfg);
  Advance(0.005);
  Send(Frame(1, {{0.1f, 0.2f, 0.3f, 1}, {9, 9, 9, 0}, {-0.5f, 0.25f, 1.0f, 1}}, 123.0));
  Step();
  const double t_rx = time();
  const auto& c = cloud();
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.position(0), Eigen::Vector3d(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(c.position(1), Eigen::Vector3d(-0.5f, 0.25f, 1.0f));
  EXPECT_FALSE(c.has_velocities());
  EXPECT_EQ(c.frame(), "optotrak");
  EXPECT_EQ(c.timestamp(), t_rx);  // receive time on the context clock (default)
  EXPECT_EQ(age(), 0.0);
  const auto& s = status_output();
  EXPECT_TRUE(s.has_frame);
  EXPECT_TRUE(s.fresh);
  EXPECT_EQ(s.frame, 1u);
  EXPECT_EQ(s.sender_time, 123.0);
  EXPECT_EQ(s.receive_time, t_rx);
  EXPECT_EQ(s.markers, 3u);
  EXPECT_EQ(s.visible, 2u);
  EXPECT_EQ(s.stats.accepted, 1u);
  EXPECT_EQ(s.stats.datagrams, 1u);

  Send(Frame(2, {{1, 2, 3, 1}}, 124.0));
  Step();
  ASSERT_EQ(cloud().size(), 1u);
  EXPECT_EQ(cloud().position(0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(stats().accepted, 2u);
  EXPECT_EQ(stats().frames_lost, 0u);
}

TEST_F(MarkerReceiverTest, SenderTimestampOptionStampsTheCloudWithThePacketTime) {
  MarkerReceiverConfig cfg;
  cfg.timestamp = MarkerTimestamp::kSenderTime;
  Start(cfg);
  Send(Frame(1, {{0, 0, 0, 1}}, 42.5));
  Step();
  EXPECT_EQ(cloud().timestamp(), 42.5);
  EXPECT_EQ(age(), 0.0);  // the age is always on the context clock
}

TEST_F(MarkerReceiverTest, CaptureTimesFromAnAssumedLatencyOrASynchronisedSender) {
  MarkerReceiverConfig cfg;
  cfg.assumed_latency = 0.03;  // receive time − 30 ms
  Start(cfg);
  Send(Frame(1, {{0, 0, 0, 1}}, 42.5));
  Step();
  EXPECT_DOUBLE_EQ(cloud().timestamp(), state().status.receive_time - 0.03);
  EXPECT_EQ(state().status.capture_time, cloud().timestamp());
}

TEST_F(MarkerReceiverTest, ASynchronisedSendersStampBecomesTheCaptureTimeOnTheContextClock) {
  MarkerReceiverConfig cfg;
  cfg.timestamp = MarkerTimestamp::kSynchronisedClock;
  Start(cfg);
  // Captured 40 ms ago on this host's CLOCK_REALTIME (one machine: synchronised by definition).
  const double captured =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() -
      0.04;
  Send(Frame(1, {{0, 0, 0, 1}}, captured));
  Step();
  const double age_at_receipt = state().status.receive_time - cloud().timestamp();
  EXPECT_GE(age_at_receipt, 0.04);
  EXPECT_LT(age_at_receipt, 0.04 + 0.5);  // the loopback's and this update's delay
}

TEST_F(MarkerReceiverTest, AgeGrowsWhileTheStreamIsSilentAndResetsOnTheNextFrame) {
  Start();
  Send(Frame(1, {{0, 0, 0, 1}}));
  Step();
  const double t_rx = time();
  ASSERT_EQ(age(), 0.0);
  Advance(0.05);
  EXPECT_DOUBLE_EQ(age(), time() - t_rx);
  EXPECT_NEAR(age(), 0.05, 1e-9);
  EXPECT_FALSE(status_output().fresh);
  EXPECT_EQ(cloud().size(), 1u);  // the last cloud is kept
  Advance(0.25);
  EXPECT_NEAR(age(), 0.30, 1e-9);
  Send(Frame(2, {{0, 0, 1, 1}}));
  Step();
  EXPECT_EQ(age(), 0.0);
  EXPECT_EQ(cloud().position(0).z(), 1.0);
}

TEST_F(MarkerReceiverTest, GarbageDatagramsAreCountedPerReasonAndIgnored) {
  Start();
  Send(Frame(5, {{1, 1, 1, 1}, {2, 2, 2, 1}}));
  Step();
  ASSERT_EQ(cloud().size(), 2u);

  const auto good = Encode(Frame(6, {{3, 3, 3, 1}, {4, 4, 4, 1}}));
  std::vector<std::vector<std::uint8_t>> garbage;
  garbage.emplace_back(10, 0);  // too short
  auto magic = good;
  magic[0] = 'X';
  garbage.push_back(magic);  // bad magic
  auto version = good;
  version[kMarkerVersionOffset] = 9;
  garbage.push_back(version);  // version
  auto too_many = good;
  too_many[kMarkerCountOffset + 1] = 0x10;  // 4098 markers
  garbage.push_back(too_many);
  auto longer = good;
  longer.push_back(0);
  garbage.push_back(longer);  // size
  auto nan = good;
  nan[MarkerPositionOffset(1) + 3] = 0x7F;
  nan[MarkerPositionOffset(1) + 2] = 0xC0;  // marker 1 x = NaN
  garbage.push_back(nan);
  auto pad = good;
  pad.back() |= 0x80;
  garbage.push_back(pad);  // padding bit
  for (const auto& g : garbage) SendBytes(g);
  Step();
  for (int k = 0; k < 20 && stats().datagrams < 8; ++k) Step();

  const auto& st = stats();
  EXPECT_EQ(st.datagrams, 8u);
  EXPECT_EQ(st.rejected_total(), 7u);
  for (int c = 0; c < kNumMarkerDecodeErrorCodes; ++c) {
    const auto code = static_cast<Code>(c);
    // A version 1 receiver has no tag to check (the authenticated tests below count those).
    const bool v2_only = code == Code::kUnauthenticated || code == Code::kBadTag;
    EXPECT_EQ(st.rejected[static_cast<std::size_t>(c)], v2_only ? 0u : 1u) << ToString(code);
  }
  EXPECT_EQ(st.accepted, 1u);
  EXPECT_TRUE(state().status.has_error);
  EXPECT_EQ(state().status.last_error.code, Code::kVisibilityPadding);
  // Nothing changed: the cloud is still frame 5.
  EXPECT_EQ(state().status.frame, 5u);
  ASSERT_EQ(cloud().size(), 2u);
  EXPECT_EQ(cloud().position(0), Eigen::Vector3d(1, 1, 1));
  // And the stream goes on.
  SendBytes(good);
  Step();
  EXPECT_EQ(state().status.frame, 6u);
}

TEST_F(MarkerReceiverTest, FramesOverTheConfiguredMarkerLimitAreRejected) {
  MarkerReceiverConfig cfg;
  cfg.max_markers = 2;
  Start(cfg);
  Send(Frame(1, {{0, 0, 0, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}}));
  Step();
  EXPECT_EQ(stats().rejected_of(Code::kTooManyMarkers), 1u);
  EXPECT_FALSE(state().status.has_frame);
  EXPECT_THAT(state().status.last_error.Message(), ::testing::HasSubstr("limit 2"));
}

TEST_F(MarkerReceiverTest, DuplicatesAndOlderFramesAreIgnoredAndCounted) {
  Start();
  Send(Frame(10, {{10, 0, 0, 1}}));
  Step();
  Send(Frame(7, {{7, 0, 0, 1}}));  // older
  Step();
  Send(Frame(10, {{99, 0, 0, 1}}));  // duplicate number
  Step();
  EXPECT_EQ(stats().out_of_order, 1u);
  EXPECT_EQ(stats().duplicates, 1u);
  EXPECT_EQ(stats().stale_frames(), 2u);
  EXPECT_EQ(cloud().position(0).x(), 10.0);
  Send(Frame(13, {{13, 0, 0, 1}}));  // 11 and 12 lost
  Step();
  EXPECT_EQ(cloud().position(0).x(), 13.0);
  EXPECT_EQ(stats().frames_lost, 2u);
  EXPECT_EQ(stats().accepted, 2u);
}

TEST_F(MarkerReceiverTest, SeveralFramesInOneUpdateKeepTheNewestAndCountTheSuperseded) {
  Start();
  Send(Frame(1, {{1, 0, 0, 1}}));
  Send(Frame(3, {{3, 0, 0, 1}}));
  Send(Frame(2, {{2, 0, 0, 1}}));                              // behind 3 in the same update
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // let all three queue up
  Step();                                                      // one update drains all three
  EXPECT_EQ(stats().datagrams, 3u);
  EXPECT_EQ(stats().accepted, 2u);
  EXPECT_EQ(stats().superseded, 1u);  // frame 1, replaced by 3 in the same update
  EXPECT_EQ(stats().out_of_order, 1u);
  EXPECT_EQ(state().status.frame, 3u);
  EXPECT_EQ(cloud().position(0).x(), 3.0);
}

TEST_F(MarkerReceiverTest, ABackwardsFrameAfterRestartAfterIsTakenAsASenderRestart) {
  MarkerReceiverConfig cfg;
  cfg.restart_after = 0.5;
  Start(cfg);
  Send(Frame(1000, {{1, 0, 0, 1}}));
  Step();
  Advance(0.2);
  Send(Frame(0, {{2, 0, 0, 1}}));  // within restart_after: out of order
  Step();
  EXPECT_EQ(stats().out_of_order, 1u);
  EXPECT_EQ(state().status.frame, 1000u);
  Advance(0.4);  // the newest is now older than 0.5 s
  Send(Frame(1, {{3, 0, 0, 1}}));
  Step();
  EXPECT_EQ(stats().restarts, 1u);
  EXPECT_EQ(state().status.frame, 1u);
  EXPECT_EQ(cloud().position(0).x(), 3.0);
  EXPECT_EQ(age(), 0.0);
}

TEST_F(MarkerReceiverTest, SenderFilterDropsOtherSenders) {
  MarkerReceiverConfig cfg;
  UdpSocket allowed(Endpoint::Loopback(0));
  cfg.sender = allowed.local();
  Start(cfg);
  Send(Frame(1, {{1, 0, 0, 1}}));  // from tx_, not allowed
  ASSERT_TRUE(allowed.Send(Encode(Frame(2, {{2, 0, 0, 1}})), to_));
  Step();
  for (int k = 0; k < 20 && stats().accepted < 1; ++k) Step();
  Advance(0.01);
  EXPECT_EQ(stats().foreign, 1u);
  EXPECT_EQ(stats().accepted, 1u);
  EXPECT_EQ(state().status.frame, 2u);
}

// ---- the authenticated stream (version 2) ----

MarkerKey TestKey(std::uint8_t seed) {
  std::array<std::uint8_t, MarkerKey::kSize> k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(seed ^ (31 * i));
  return MarkerKey::FromBytes(k);
}

TEST_F(MarkerReceiverTest,
       WithAKeyForgedTruncatedWrongKeyAndVersion1DatagramsAreDroppedAndCounted) {
  const MarkerKey key = TestKey(1);
  MarkerReceiverConfig cfg;
  cfg.key = key;
  Start(cfg);
  SendBytes(Encode(Frame(5, {{1, 1, 1, 1}, {2, 2, 2, 1}}), key));
  Step();
  ASSERT_EQ(stats().accepted, 1u);
  EXPECT_EQ(stats().accepted_authenticated, 1u);
  EXPECT_EQ(state().status.frame, 5u);

  // Each with a higher frame number and other positions: had one been taken, the cloud moved.
  auto forged = Encode(Frame(9, {{9, 9, 9, 1}, {9, 9, 9, 1}}), key);
  forged[forged.size() - 1] ^= 0x01;
  auto altered = Encode(Frame(10, {{9, 9, 9, 1}, {9, 9, 9, 1}}), key);
  altered[MarkerPositionOffset(0)] ^= 0x40;  // a coordinate changed after signing
  auto truncated = Encode(Frame(11, {{9, 9, 9, 1}, {9, 9, 9, 1}}), key);
  truncated.resize(truncated.size() - 7);
  const auto wrong_key = Encode(Frame(12, {{9, 9, 9, 1}, {9, 9, 9, 1}}), TestKey(2));
  const auto v1 = Encode(Frame(13, {{9, 9, 9, 1}, {9, 9, 9, 1}}));
  for (const auto& g : {forged, altered, truncated, wrong_key, v1}) SendBytes(g);
  Step();
  for (int k = 0; k < 20 && stats().datagrams < 6; ++k) Step();

  const auto& st = stats();
  EXPECT_EQ(st.datagrams, 6u);
  EXPECT_EQ(st.rejected_of(Code::kBadTag), 3u);  // forged, altered, wrong key
  EXPECT_EQ(st.rejected_of(Code::kSizeMismatch), 1u);
  EXPECT_EQ(st.rejected_of(Code::kUnauthenticated), 1u);
  EXPECT_EQ(st.rejected_total(), 5u);
  EXPECT_EQ(st.accepted, 1u);
  EXPECT_EQ(state().status.frame, 5u);
  ASSERT_EQ(cloud().size(), 2u);
  EXPECT_EQ(cloud().position(0), Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(state().status.last_error.code, Code::kUnauthenticated);
}

TEST_F(MarkerReceiverTest, AReplayedAuthenticatedDatagramIsIgnoredAndCountedEvenAfterASilence) {
  const MarkerKey key = TestKey(3);
  MarkerReceiverConfig cfg;
  cfg.key = key;
  cfg.restart_after = 0.05;  // a version 1 frame this far back would be taken as a restart
  Start(cfg);
  const auto recorded = Encode(Frame(100, {{1, 1, 1, 1}}), key);  // what an eavesdropper keeps
  SendBytes(recorded);
  Step();
  SendBytes(Encode(Frame(101, {{2, 2, 2, 1}}), key));
  Step();
  ASSERT_EQ(state().status.frame, 101u);
  SendBytes(recorded);  // replayed at once
  Step();
  EXPECT_EQ(stats().out_of_order, 1u);
  Advance(0.2);         // the sender falls silent for longer than restart_after
  SendBytes(recorded);  // replayed later
  Step();
  SendBytes(Encode(Frame(101, {{2, 2, 2, 1}}), key));  // the newest, replayed
  Step();
  EXPECT_EQ(stats().out_of_order, 2u);
  EXPECT_EQ(stats().duplicates, 1u);
  EXPECT_EQ(stats().restarts, 0u);
  EXPECT_EQ(stats().accepted, 2u);
  EXPECT_EQ(state().status.frame, 101u);
  ASSERT_EQ(cloud().size(), 1u);
  EXPECT_EQ(cloud().position(0), Eigen::Vector3d(2, 2, 2));
}

// A flood of forged datagrams costs each update at most max_authenticated_per_update tag checks;
// the rest wait in the socket, and the next genuine frame is taken once they are drained.
TEST_F(MarkerReceiverTest, AFloodOfForgedDatagramsIsCheckedAFewPerUpdate) {
  const MarkerKey key = TestKey(7);
  MarkerReceiverConfig cfg;
  cfg.key = key;
  cfg.max_authenticated_per_update = 3;
  Start(cfg);
  auto forged = Encode(Frame(50, {{9, 9, 9, 1}}), key);
  forged.back() ^= 0x20;
  for (int i = 0; i < 30; ++i) SendBytes(forged);
  SendBytes(Encode(Frame(7, {{1, 1, 1, 1}}), key));
  Step();
  EXPECT_EQ(stats().datagrams, 3u);  // one update: three checks
  std::uint64_t before = stats().datagrams;
  for (int k = 0; k < 40 && !state().status.has_frame; ++k) {
    Step();
    EXPECT_LE(stats().datagrams - before, 3u);
    before = stats().datagrams;
  }
  EXPECT_EQ(stats().rejected_of(Code::kBadTag), 30u);
  EXPECT_EQ(state().status.frame, 7u);
}

TEST_F(MarkerReceiverTest, BothVersionsOnlyWhenConfiguredForBothAndTheCountsSayWhichArrived) {
  const MarkerKey key = TestKey(4);
  MarkerReceiverConfig cfg;
  cfg.key = key;
  cfg.accept_unauthenticated = true;
  Start(cfg);
  SendBytes(Encode(Frame(1, {{1, 1, 1, 1}}), key));
  Step();
  Send(Frame(2, {{2, 2, 2, 1}}));
  Step();
  EXPECT_EQ(stats().accepted, 2u);
  EXPECT_EQ(stats().accepted_authenticated, 1u);
  EXPECT_EQ(stats().accepted_unauthenticated, 1u);
  EXPECT_EQ(state().status.frame, 2u);
}

TEST_F(MarkerReceiverTest, WithoutAKeyVersion2IsAnUnsupportedVersion) {
  Start();  // version 1 only
  SendBytes(Encode(Frame(1, {{1, 1, 1, 1}}), TestKey(5)));
  Step();
  EXPECT_EQ(stats().rejected_of(Code::kUnsupportedVersion), 1u);
  EXPECT_FALSE(state().status.has_frame);
}

// ---- the socket's lifecycle ----

/// A MarkerReceiver "markers" on 127.0.0.1:`port` (0: ephemeral).
std::unique_ptr<MarkerReceiver> Receiver(std::uint16_t port) {
  MarkerReceiverConfig cfg;
  cfg.accept_unauthenticated = true;
  cfg.bind = Endpoint::Loopback(port);
  cfg.period = kPeriod;
  auto rx = std::make_unique<MarkerReceiver>(cfg);
  rx->set_name("markers");
  return rx;
}

/// A loopback port that was free a moment ago (bound to port 0, then released).
std::uint16_t FreeLoopbackPort() { return UdpSocket(Endpoint::Loopback(0)).local().port; }

bool CanBind(std::uint16_t port) {
  try {
    UdpSocket probe(Endpoint::Loopback(port));
    return true;
  } catch (const std::system_error&) {
    return false;
  }
}

/// The message of `e` and of every exception nested in it.
std::string AllMessages(const std::exception& e) {
  std::string out = e.what();
  try {
    std::rethrow_if_nested(e);
  } catch (const std::exception& inner) {
    out += " <- " + AllMessages(inner);
  } catch (...) {
  }
  return out;
}

/// `open` must throw systems::ResourceError naming the block, the resource and the address with
/// its port, with the bind's std::system_error (EADDRINUSE) nested.
template <class Open>
void ExpectPortInUse(Open open, std::uint16_t port) {
  try {
    open();
    ADD_FAILURE() << "opened a socket on port " << port << ", which is in use";
  } catch (const systems::ResourceError& e) {
    std::printf("[ port in use ] %s\n", e.what());
    EXPECT_THAT(e.what(), HasSubstr("MarkerReceiver 'markers'"));
    EXPECT_THAT(e.what(), HasSubstr("marker_socket"));
    EXPECT_THAT(e.what(), HasSubstr("127.0.0.1:" + std::to_string(port)));
    try {
      std::rethrow_if_nested(e);
      ADD_FAILURE() << "no nested cause in: " << e.what();
    } catch (const std::system_error& cause) {
      EXPECT_EQ(cause.code().value(), EADDRINUSE) << cause.what();
    }
  }
}

void ExpectNotOpen(const MarkerReceiver& rx, const systems::Context& context) {
  EXPECT_THAT([&] { rx.GetSocket(context); },
              ::testing::ThrowsMessage<std::logic_error>(
                  ::testing::AllOf(HasSubstr("MarkerReceiver 'markers'"),
                                   HasSubstr("marker_socket"), HasSubstr("not open"))));
}

TEST(MarkerReceiverResource, DeclaredOnceWithNoInitializationEvent) {
  const auto rx = Receiver(0);
  ASSERT_EQ(rx->num_resources(), 1);
  EXPECT_EQ(rx->resource_name(0), "marker_socket");
  ASSERT_EQ(rx->events().size(), 1u);  // the draining update only
  EXPECT_EQ(rx->events()[0].trigger, systems::EventTrigger::kPeriodic);
  EXPECT_EQ(rx->events()[0].action(), systems::EventAction::kUnrestrictedUpdate);
  EXPECT_EQ(rx->events()[0].period, kPeriod);
}

TEST(MarkerReceiverResource, GetSocketBeforeAnyDriverOpenedItThrowsNamingTheBlock) {
  const auto rx = Receiver(0);
  const auto context = rx->CreateDefaultContext();
  ExpectNotOpen(*rx, *context);
  ExpectNotOpen(*rx, *context);  // the getter did not open it either
  systems::Simulator sim(*rx);
  ExpectNotOpen(*rx, sim.get_context());  // made, not initialized
}

TEST(MarkerReceiverResource, SimulatorInitializeOpensItAndACloneOpensItsOwn) {
  const auto rx = Receiver(0);
  systems::Simulator sim(*rx);
  sim.Initialize();
  const UdpSocket& socket = rx->GetSocket(sim.get_context());
  const std::uint16_t port = socket.local().port;
  EXPECT_NE(port, 0);
  EXPECT_EQ(&rx->GetSocket(sim.get_context()), &socket);

  const auto clone = sim.get_context().Clone();
  ExpectNotOpen(*rx, *clone);
  rx->OpenResources(clone.get());
  const UdpSocket& own = rx->GetSocket(*clone);
  EXPECT_NE(own.local().port, 0);
  EXPECT_NE(own.local().port, port);
  EXPECT_NE(own.native_handle(), socket.native_handle());
  EXPECT_EQ(rx->GetSocket(sim.get_context()).local().port, port);

  // Each socket receives its own datagrams: a frame sent to the clone's port reaches only it.
  systems::Simulator clone_sim(*rx, sim.get_context().Clone());
  clone_sim.Initialize();
  const Endpoint clone_at = rx->GetSocket(clone_sim.get_context()).local();
  UdpSocket tx(Endpoint::Loopback(0));
  MarkerPacket p;
  p.frame = 7;
  p.Add(1.0f, 2.0f, 3.0f, true);
  ASSERT_TRUE(tx.Send(Encode(p), clone_at));
  pollfd pfd{rx->GetSocket(clone_sim.get_context()).native_handle(), POLLIN, 0};
  poll(&pfd, 1, 2000);
  clone_sim.AdvanceTo(kPeriod);
  sim.AdvanceTo(kPeriod);
  EXPECT_EQ(rx->GetState(clone_sim.get_context()).status.frame, 7u);
  EXPECT_FALSE(rx->GetState(sim.get_context()).status.has_frame);
}

TEST(MarkerReceiverResource, RealtimeExecutorInitializeOpensIt) {
  const auto rx = Receiver(0);
  RealtimeExecutorConfig config;
  config.tick_source = TickSource::kExternal;
  config.period = std::chrono::nanoseconds(static_cast<std::int64_t>(kPeriod * 1e9));
  config.realtime = RealtimeConfig::kIgnore;
  RealtimeExecutor executor(*rx, nullptr, config);
  ExpectNotOpen(*rx, executor.get_context());
  executor.Initialize();
  EXPECT_NE(rx->GetSocket(executor.get_context()).local().port, 0);
  EXPECT_EQ(executor.Run(5 * kPeriod), ExecutorStatus::kReachedDuration);  // it drains
  EXPECT_GT(rx->GetState(executor.get_context()).status.stats.updates, 0u);
}

TEST(MarkerReceiverResource, AFixedPortTheOriginalHoldsMakesOpeningACloneFail) {
  const std::uint16_t port = FreeLoopbackPort();
  const auto rx = Receiver(port);
  systems::Simulator sim(*rx);
  sim.Initialize();
  ASSERT_EQ(rx->GetSocket(sim.get_context()).local().port, port);
  const auto clone = sim.get_context().Clone();
  ExpectPortInUse([&] { rx->OpenResources(clone.get()); }, port);
  ExpectNotOpen(*rx, *clone);
  EXPECT_EQ(rx->GetSocket(sim.get_context()).local().port, port);
}

TEST(MarkerReceiverResource, ClosingOrDestroyingTheContextFreesTheFixedPort) {
  const std::uint16_t port = FreeLoopbackPort();
  const auto rx = Receiver(port);
  auto sim = std::make_unique<systems::Simulator>(*rx);
  sim->Initialize();
  EXPECT_FALSE(CanBind(port));
  rx->CloseResources(&sim->get_mutable_context());
  ExpectNotOpen(*rx, sim->get_context());
  EXPECT_TRUE(CanBind(port));
  // The update does not reopen it behind the caller's back: it fails, naming the block.
  try {
    sim->AdvanceTo(kPeriod);
    ADD_FAILURE() << "an update ran on a closed socket";
  } catch (const std::exception& e) {
    EXPECT_THAT(AllMessages(e), HasSubstr("MarkerReceiver 'markers'"));
    EXPECT_THAT(AllMessages(e), HasSubstr("not open"));
  }
  EXPECT_TRUE(CanBind(port));
  rx->OpenResources(&sim->get_mutable_context());
  EXPECT_EQ(rx->GetSocket(sim->get_context()).local().port, port);
  EXPECT_FALSE(CanBind(port));
  sim.reset();  // destroys the simulator's context
  EXPECT_TRUE(CanBind(port));
}

TEST(MarkerReceiverResource, APortInUseFailsTheDriversInitializeNamingTheBlockAndThePort) {
  const UdpSocket holder(Endpoint::Loopback(0));
  const auto rx = Receiver(holder.local().port);
  {
    SCOPED_TRACE("Simulator");
    systems::Simulator sim(*rx);
    int monitored = 0;
    sim.set_monitor([&](const systems::Context&) {
      ++monitored;
      return systems::MonitorResult::kContinue;
    });
    ExpectPortInUse([&] { sim.Initialize(); }, holder.local().port);
    EXPECT_EQ(monitored, 0);
    EXPECT_FALSE(sim.is_initialized());
    EXPECT_EQ(rx->GetState(sim.get_context()).status.stats.updates, 0u);  // no update ran
    ExpectNotOpen(*rx, sim.get_context());
  }
  {
    SCOPED_TRACE("RealtimeExecutor");
    RealtimeExecutorConfig config;
    config.tick_source = TickSource::kExternal;
    config.period = std::chrono::nanoseconds(static_cast<std::int64_t>(kPeriod * 1e9));
    config.realtime = RealtimeConfig::kIgnore;
    RealtimeExecutor executor(*rx, nullptr, config);
    int monitored = 0;
    executor.set_monitor([&](const TickInfo&, const systems::Context&) {
      ++monitored;
      return TickAction::kContinue;
    });
    ExpectPortInUse([&] { executor.Initialize(); }, holder.local().port);
    ExpectPortInUse([&] { executor.Run(5 * kPeriod); }, holder.local().port);
    EXPECT_EQ(monitored, 0);
    EXPECT_EQ(executor.statistics().ticks, 0);
    EXPECT_EQ(rx->GetState(executor.get_context()).status.stats.updates, 0u);
  }
}

// Any sequence of open, close, clone and destroy on a few contexts: a context's socket is there
// exactly when it was opened and not closed since (a clone starts closed, opening twice keeps
// the socket), and the open sockets are distinct (distinct ephemeral ports).
RC_GTEST_PROP(MarkerReceiverResource, EachContextHasItsOwnSocketExactlyWhileOpen, ()) {
  const auto rx = Receiver(0);
  std::vector<std::unique_ptr<systems::Context>> contexts;
  contexts.push_back(rx->CreateDefaultContext());
  std::vector<bool> open{false};
  enum Op { kOpen, kClose, kClone, kDestroy };
  std::size_t most_open = 0;
  bool cloned_open = false;
  const auto ops = *rc::gen::container<std::vector<std::pair<int, int>>>(
      rc::gen::pair(rc::gen::inRange(0, 4), rc::gen::inRange(0, 6)));
  for (const auto& [op, which] : ops) {
    const std::size_t i = static_cast<std::size_t>(which) % contexts.size();
    switch (op) {
      case kOpen: {
        const int before = open[i] ? rx->GetSocket(*contexts[i]).native_handle() : -1;
        rx->OpenResources(contexts[i].get());
        if (before >= 0) RC_ASSERT(rx->GetSocket(*contexts[i]).native_handle() == before);
        open[i] = true;
        break;
      }
      case kClose:
        rx->CloseResources(contexts[i].get());
        open[i] = false;
        break;
      case kClone:
        if (contexts.size() < 5) {
          cloned_open = cloned_open || open[i];
          contexts.push_back(contexts[i]->Clone());
          open.push_back(false);
        }
        break;
      case kDestroy:
        if (contexts.size() > 1) {
          contexts.erase(contexts.begin() + static_cast<std::ptrdiff_t>(i));
          open.erase(open.begin() + static_cast<std::ptrdiff_t>(i));
        }
        break;
    }
    std::set<std::uint16_t> ports;
    for (std::size_t k = 0; k < contexts.size(); ++k) {
      if (open[k]) {
        const std::uint16_t port = rx->GetSocket(*contexts[k]).local().port;
        RC_ASSERT(port != 0);
        RC_ASSERT(ports.insert(port).second);
      } else {
        RC_ASSERT_THROWS_AS(rx->GetSocket(*contexts[k]), std::logic_error);
      }
    }
    most_open = std::max(most_open, ports.size());
  }
  RC_CLASSIFY(most_open >= 2, "several sockets open at once");
  RC_CLASSIFY(cloned_open, "an open context cloned");
}

// ---- the dac_marker_sender process ----

struct Child {
  pid_t pid = -1;
  int out = -1;
  bool reaped = false;
  ~Child() {
    if (pid > 0 && !reaped) {  // kill only our own child, by pid, if the test failed early
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
    }
    if (out >= 0) close(out);
  }
};

void Spawn(std::vector<std::string> args, Child* child) {
  int p[2];
  ASSERT_EQ(pipe(p), 0);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, p[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&fa, p[0]);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ASSERT_EQ(posix_spawn(&child->pid, args[0].c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  close(p[1]);
  child->out = p[0];
}

/// Runs the simulator with its clock following the wall clock until the child exits, then
/// collects the child's output and exit status.
std::string RunUntilExit(systems::Simulator& sim, Child& child, int* status) {
  const auto start = std::chrono::steady_clock::now();
  const double t0 = sim.get_context().get_time();
  for (;;) {
    const pid_t r = waitpid(child.pid, status, WNOHANG);
    if (r == child.pid) {
      child.reaped = true;
      break;
    }
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(30)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    sim.AdvanceTo(t0 + std::floor(wall / kPeriod) * kPeriod);
  }
  sim.AdvanceTo(sim.get_context().get_time() + 0.01);  // drain what is left
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = read(child.out, buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  return out;
}

std::string SenderExe() { return std::string(DAC_BINARY_DIR) + "/bin/dac_marker_sender"; }

TEST_F(MarkerReceiverTest, PhantomStreamFromTheSenderProcessThenSilenceAfterDropAfter) {
  if (!std::filesystem::exists(SenderExe())) GTEST_SKIP() << SenderExe() << " not built";
  Start();
  Child child;
  Spawn({SenderExe(), "--remote", "127.0.0.1:" + std::to_string(to_.port), "--bind", "127.0.0.1:0",
         "--rate", "200", "--duration", "1.0", "--drop-after", "0.5", "--markers", "3",
         "--unauthenticated"},
        &child);
  int status = 0;
  const std::string out = RunUntilExit(*sim_, child, &status);
  std::printf("[ process ] %s", out.c_str());
  ASSERT_TRUE(child.reaped);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  // 0.5 s at 200 Hz: frames 0..99.
  EXPECT_THAT(out, ::testing::HasSubstr("stats sent=100 send_failures=0 last_frame=99"));
  EXPECT_EQ(stats().accepted, 100u);
  EXPECT_EQ(state().status.frame, 99u);
  EXPECT_EQ(stats().rejected_total(), 0u);
  // Three markers on a 1 cm circle about the origin, within the 1 cm motion in z.
  ASSERT_EQ(cloud().size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(cloud().position(i).head<2>().norm(), 0.01, 1e-6);
    EXPECT_LE(std::abs(cloud().position(i).z()), 0.01 + 1e-6);
  }
  // The sender went silent after 0.5 s and ran until 1.0 s: the age kept growing.
  Advance(0.3);
  EXPECT_GT(age(), 0.3);
  EXPECT_DOUBLE_EQ(age(), time() - state().status.receive_time);
}

TEST_F(MarkerReceiverTest, CsvStreamFromTheSenderProcess) {
  if (!std::filesystem::exists(SenderExe())) GTEST_SKIP() << SenderExe() << " not built";
  const auto dir =
      std::filesystem::temp_directory_path() / ("dac_marker_csv_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto csv = dir / "markers.csv";
  {
    std::ofstream f(csv);
    f << "t,x1,y1,z1,x2,y2,z2\n"
      << "# a comment\n"
      << "0.0, 0.1, 0.2, 0.3, nan, nan, nan\n"
      << "0.05, 0.1, 0.2, 0.35, 0.5, 0.5, 0.5\n";
  }
  Start();
  Child child;
  Spawn({SenderExe(), "--remote", "127.0.0.1:" + std::to_string(to_.port), "--rate", "100",
         "--duration", "0.2", "--csv", csv.string(), "--unauthenticated"},
        &child);
  int status = 0;
  const std::string out = RunUntilExit(*sim_, child, &status);
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(child.reaped);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_GE(stats().accepted, 1u);
  // The last row is held to the end: both markers visible.
  ASSERT_EQ(cloud().size(), 2u);
  EXPECT_EQ(cloud().position(0), Eigen::Vector3d(0.1f, 0.2f, 0.35f));
  EXPECT_EQ(cloud().position(1), Eigen::Vector3d(0.5f, 0.5f, 0.5f));
  EXPECT_EQ(state().status.markers, 2u);
}

/// A key file of `bytes` bytes with `mode` in a fresh folder of the build tree.
std::filesystem::path KeyFile(const std::string& name, std::size_t bytes, mode_t mode,
                              const MarkerKey** key_out = nullptr) {
  const auto dir = std::filesystem::path(DAC_BINARY_DIR) / "test_outputs" / "marker_receiver";
  std::filesystem::create_directories(dir);
  const auto path = dir / (name + ".key");
  std::array<std::uint8_t, MarkerKey::kSize> k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(17 * i + 5);
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    for (std::size_t i = 0; i < bytes; ++i) f.put(static_cast<char>(k[i % k.size()]));
  }
  ::chmod(path.c_str(), mode);
  static const MarkerKey key = MarkerKey::FromBytes(k);
  if (key_out != nullptr) *key_out = &key;
  return path;
}

TEST_F(MarkerReceiverTest, SignedStreamFromTheSenderProcessIsTakenWithTheSameKeyFile) {
  if (!std::filesystem::exists(SenderExe())) GTEST_SKIP() << SenderExe() << " not built";
  const MarkerKey* key = nullptr;
  const auto key_file = KeyFile("signed", 32, 0600, &key);
  MarkerReceiverConfig cfg;
  cfg.key = MarkerKey::FromFile(key_file);
  Start(cfg);
  Child child;
  Spawn({SenderExe(), "--remote", "127.0.0.1:" + std::to_string(to_.port), "--bind", "127.0.0.1:0",
         "--rate", "200", "--duration", "0.3", "--key", key_file.string()},
        &child);
  int status = 0;
  const std::string out = RunUntilExit(*sim_, child, &status);
  std::printf("[ process ] %s", out.c_str());
  ASSERT_TRUE(child.reaped);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_THAT(out, HasSubstr("signed (version 2"));
  EXPECT_THAT(out, HasSubstr("sent=61 send_failures=0"));  // 0.3 s at 200 Hz: t = 0 .. 0.3
  EXPECT_EQ(stats().accepted, 61u);
  EXPECT_EQ(stats().accepted_authenticated, 61u);
  EXPECT_EQ(stats().rejected_total(), 0u);
  // Signed frames are numbered from the wall clock in µs: above any earlier run's.
  EXPECT_GT(state().status.frame, 1'600'000'000'000'000u);
  ASSERT_NE(key, nullptr);
}

TEST(MarkerSender, RejectsBadArgumentsWithExitStatus2) {
  if (!std::filesystem::exists(SenderExe())) GTEST_SKIP() << SenderExe() << " not built";
  const std::string shared = KeyFile("group_readable", 32, 0640).string();
  const std::string short_key = KeyFile("short", 16, 0600).string();
  for (std::vector<std::string> args :
       {std::vector<std::string>{SenderExe(), "--remote", "127.0.0.1", "--unauthenticated"},
        std::vector<std::string>{SenderExe(), "--remote", "127.0.0.1:1", "--rate", "0",
                                 "--unauthenticated"},
        std::vector<std::string>{SenderExe(), "--remote", "127.0.0.1:1", "--csv",
                                 "/nonexistent.csv", "--unauthenticated"},
        std::vector<std::string>{SenderExe(), "--remote", "127.0.0.1:1"},  // neither
        std::vector<std::string>{SenderExe(), "--remote", "127.0.0.1:1", "--key", shared},
        std::vector<std::string>{SenderExe(), "--remote", "127.0.0.1:1", "--key", short_key},
        std::vector<std::string>{SenderExe(), "--remote", "127.0.0.1:1", "--key", short_key,
                                 "--unauthenticated"}}) {
    Child child;
    Spawn(args, &child);
    int status = 0;
    ASSERT_EQ(waitpid(child.pid, &status, 0), child.pid);
    child.reaped = true;
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2) << args.back();
  }
}

}  // namespace
}  // namespace dac::hardware
