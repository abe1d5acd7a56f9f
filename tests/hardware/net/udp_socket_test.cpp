// UdpSocket on real loopback sockets.
#include "dac/hardware/net/udp_socket.h"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

namespace dac::hardware {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

TEST(UdpSocket, EphemeralBindReportsTheBoundPort) {
  UdpSocket s(Endpoint::Loopback(0));
  EXPECT_NE(s.local().port, 0);
  EXPECT_EQ(s.local().address, 0x7F000001u);
  EXPECT_EQ(s.local().ToString().rfind("127.0.0.1:", 0), 0u);
}

TEST(UdpSocket, BindingATakenPortThrowsNamingTheAddress) {
  UdpSocket a(Endpoint::Loopback(0));
  try {
    UdpSocket b(a.local());
    FAIL() << "second bind succeeded";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("bind " + a.local().ToString()), std::string::npos)
        << e.what();
  }
}

TEST(UdpSocket, ParseRejectsNonAddresses) {
  EXPECT_EQ(Endpoint::Parse("192.168.0.20", 49938), (Endpoint{0xC0A80014u, 49938}));
  EXPECT_THROW(Endpoint::Parse("not.an.ip", 1), std::invalid_argument);
  EXPECT_THROW(Endpoint::Parse("1.2.3.4.5.6.7.8.9.10.11.12", 1), std::invalid_argument);
}

TEST(UdpSocket, ParseHostPortTakesTheCommandLineForm) {
  EXPECT_EQ(Endpoint::ParseHostPort("127.0.0.1:49938"), Endpoint::Loopback(49938));
  EXPECT_EQ(Endpoint::ParseHostPort("localhost:0"), Endpoint::Loopback(0));
  EXPECT_EQ(Endpoint::ParseHostPort("0.0.0.0:65535"), Endpoint::Any(65535));
  for (const char* bad : {"127.0.0.1", "127.0.0.1:", "127.0.0.1:65536", "127.0.0.1:-1",
                          "127.0.0.1:12x", "host:80", ":80"}) {
    EXPECT_THROW(Endpoint::ParseHostPort(bad), std::invalid_argument) << bad;
  }
  try {
    Endpoint::ParseHostPort("127.0.0.1:99999");
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'127.0.0.1:99999': port must be 0..65535"),
              std::string::npos)
        << e.what();
  }
}

TEST(UdpSocket, SendsAndReceivesOnLoopback) {
  UdpSocket rx(Endpoint::Loopback(0));
  UdpSocket tx(Endpoint::Loopback(0));
  const std::vector<std::uint8_t> msg = {1, 2, 3, 4, 5};
  ASSERT_TRUE(tx.Send(msg, rx.local()));
  std::array<std::uint8_t, 64> buf{};
  const auto r = rx.Receive(buf, 1s);
  ASSERT_EQ(r.status, UdpSocket::Status::kOk);
  EXPECT_EQ(r.size, msg.size());
  EXPECT_EQ(r.from, tx.local());
  EXPECT_TRUE(std::equal(msg.begin(), msg.end(), buf.begin()));
  EXPECT_EQ(rx.stats().received, 1u);
  EXPECT_EQ(tx.stats().sent, 1u);
}

TEST(UdpSocket, ReceiveTimeoutIsBounded) {
  UdpSocket rx(Endpoint::Loopback(0));
  std::array<std::uint8_t, 64> buf{};
  // Bound: 3 × timeout plus 50 ms of slack for scheduler stalls on a shared VM (tests/README.md
  // measured 6 ms worst case with cyclictest; stalls of ~30 ms were seen while others compiled).
  for (auto timeout : {0ms, 5ms, 100ms}) {
    const auto t0 = Clock::now();
    const auto r = rx.Receive(buf, timeout);
    const auto took = Clock::now() - t0;
    EXPECT_EQ(r.status, UdpSocket::Status::kTimeout);
    EXPECT_GE(took, timeout);
    EXPECT_LT(took, 3 * timeout + 50ms);
  }
  EXPECT_EQ(rx.stats().timeouts, 3u);
}

TEST(UdpSocket, ZeroTimeoutStillReadsAWaitingDatagram) {
  UdpSocket rx(Endpoint::Loopback(0));
  UdpSocket tx(Endpoint::Loopback(0));
  std::array<std::uint8_t, 8> buf{};
  EXPECT_EQ(rx.Receive(buf, 0ns).status, UdpSocket::Status::kTimeout);
  ASSERT_TRUE(tx.Send(std::vector<std::uint8_t>{9}, rx.local()));
  std::this_thread::sleep_for(20ms);  // let loopback deliver it
  const auto r = rx.Receive(buf, 0ns);
  EXPECT_EQ(r.status, UdpSocket::Status::kOk);
  EXPECT_EQ(buf[0], 9);
}

TEST(UdpSocket, DropsAndCountsForeignSenders) {
  UdpSocket rx(Endpoint::Loopback(0));
  UdpSocket peer(Endpoint::Loopback(0));
  UdpSocket stranger(Endpoint::Loopback(0));
  rx.SetPeerFilter(peer.local());
  const std::vector<std::uint8_t> a = {0xAA}, b = {0xBB};
  ASSERT_TRUE(stranger.Send(a, rx.local()));
  ASSERT_TRUE(stranger.Send(a, rx.local()));
  ASSERT_TRUE(peer.Send(b, rx.local()));
  std::array<std::uint8_t, 8> buf{};
  const auto r = rx.Receive(buf, 1s);
  ASSERT_EQ(r.status, UdpSocket::Status::kOk);
  EXPECT_EQ(buf[0], 0xBB);
  EXPECT_EQ(rx.stats().dropped_foreign, 2u);
  // Only foreign traffic: times out within its bound, still counting the drops.
  ASSERT_TRUE(stranger.Send(a, rx.local()));
  const auto t0 = Clock::now();
  EXPECT_EQ(rx.Receive(buf, 20ms).status, UdpSocket::Status::kTimeout);
  EXPECT_LT(Clock::now() - t0, 3 * 20ms + 50ms);
  EXPECT_EQ(rx.stats().dropped_foreign, 3u);
}

TEST(UdpSocket, PeerFilterWithPortZeroAcceptsAnyPortOfThatAddress) {
  UdpSocket rx(Endpoint::Loopback(0));
  UdpSocket other(Endpoint::Loopback(0));
  rx.SetPeerFilter(Endpoint::Loopback(0));
  ASSERT_TRUE(other.Send(std::vector<std::uint8_t>{7}, rx.local()));
  std::array<std::uint8_t, 8> buf{};
  EXPECT_EQ(rx.Receive(buf, 1s).status, UdpSocket::Status::kOk);
  rx.SetPeerFilter(Endpoint{0x7F000002u, 0});  // 127.0.0.2: not the sender
  ASSERT_TRUE(other.Send(std::vector<std::uint8_t>{7}, rx.local()));
  EXPECT_EQ(rx.Receive(buf, 20ms).status, UdpSocket::Status::kTimeout);
  EXPECT_EQ(rx.stats().dropped_foreign, 1u);
}

TEST(UdpSocket, ReportsOversizeDatagramAsTruncatedWithItsRealSize) {
  UdpSocket rx(Endpoint::Loopback(0));
  UdpSocket tx(Endpoint::Loopback(0));
  const std::vector<std::uint8_t> big(1000, 0x5A);
  ASSERT_TRUE(tx.Send(big, rx.local()));
  std::array<std::uint8_t, 916> buf{};
  const auto r = rx.Receive(buf, 1s);
  EXPECT_EQ(r.status, UdpSocket::Status::kTruncated);
  EXPECT_GT(r.size, buf.size());
#ifdef __linux__
  EXPECT_EQ(r.size, 1000u);
#endif
  EXPECT_EQ(rx.stats().truncated, 1u);
  // The next datagram is unaffected.
  ASSERT_TRUE(tx.Send(std::vector<std::uint8_t>(10, 1), rx.local()));
  const auto r2 = rx.Receive(buf, 1s);
  EXPECT_EQ(r2.status, UdpSocket::Status::kOk);
  EXPECT_EQ(r2.size, 10u);
}

TEST(UdpSocket, MovedFromSocketIsInert) {
  UdpSocket a(Endpoint::Loopback(0));
  const Endpoint where = a.local();
  UdpSocket b(std::move(a));
  EXPECT_EQ(b.local(), where);
  EXPECT_EQ(a.native_handle(),
            -1);  // NOLINT(bugprone-use-after-move): checking the moved-from state
  EXPECT_GE(b.native_handle(), 0);
}

}  // namespace
}  // namespace dac::hardware
