#pragma once
/// FriPcSession — FriClient on a real UDP socket: the whole PC side of one FRI link.
///
///   for (;;) {
///     switch (session.Receive(timeout)) {          // bounded wait, never blocks forever
///       case kMeasurement: torque = controller(session.client().last_measurement());
///                          session.Answer(torque);  // to the measurement's sender
///       case kTimeout / kRejected / kStale: ...     // client().fault() says if it latched
///     }
///   }
///
/// One KRC (secure by default): the session answers a single peer. With config.krc it takes
/// datagrams from that address only (and that port, if not 0); the first datagram that passes the
/// codec's checks (from config.krc, or from anyone without it) locks the session to its sender's
/// address AND port, from then on. Datagrams from any other address or port are dropped by the
/// socket before decoding and counted (socket().stats().dropped_foreign); locked_peer() says who.
/// config.accept_any_sender = true keeps the old behaviour: every sender that passes config.krc's
/// filter is decoded, and each measurement is answered to its own sender (never by default).
///
/// Receive() decodes each datagram from the accepted peer; a datagram of the wrong size (including
/// truncated ones), id or content is rejected with its DecodeError (last_error(), rejected(code))
/// and never reaches the client (nor locks the session). After every wait it
/// runs FriClient::CheckTimeout, so a silent KRC latches kTimeout. Time is the steady clock in
/// seconds since construction (now()). Allocation-free after construction; one thread.

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>

#include "dac/hardware/fri/fri_client.h"
#include "dac/hardware/fri/fri_packet.h"
#include "dac/hardware/net/udp_socket.h"

namespace dac::hardware {

struct FriPcSessionConfig {
  Endpoint bind = Endpoint::Any(49938);  ///< FRI's default PC port; port 0 = ephemeral
  std::optional<Endpoint> krc;           ///< accept measurements only from here (port 0 = any)
  /// Decode datagrams from every sender (that config.krc lets through), never locking to one.
  bool accept_any_sender = false;
  FriClientConfig client;
};

class FriPcSession {
 public:
  enum class Event {
    kMeasurement,  ///< a new measurement reached the client; answer it
    kTimeout,      ///< nothing (valid) within the wait
    kRejected,     ///< a datagram failed to decode (last_error())
    kStale,        ///< a duplicate / reordered measurement, ignored
  };

  /// Throws std::system_error if the bind fails, std::invalid_argument for a bad client config.
  explicit FriPcSession(const FriPcSessionConfig& config);

  Event Receive(std::chrono::nanoseconds timeout);
  /// Sends BuildCommand(torque) to the sender of the newest measurement; false if there is none
  /// or the send failed.
  bool Answer(std::span<const double, fri::kNumJoints> torque);

  double now() const;
  Endpoint local() const { return socket_.local(); }
  FriClient& client() { return client_; }
  const FriClient& client() const { return client_; }
  const UdpSocket& socket() const { return socket_; }
  const std::optional<fri::DecodeError>& last_error() const { return last_error_; }
  /// The KRC the session is locked to (its first valid sender); nullopt before one, and always
  /// with accept_any_sender.
  const std::optional<Endpoint>& locked_peer() const { return locked_; }
  bool accepts_any_sender() const { return accept_any_; }
  std::uint64_t rejected(fri::DecodeErrorCode code) const {
    return rejected_[static_cast<int>(code)];
  }
  const fri::CommandPacket& last_command() const { return command_; }

 private:
  UdpSocket socket_;
  FriClient client_;
  std::chrono::steady_clock::time_point t0_;
  std::array<std::uint8_t, 2048> rx_{};
  std::array<std::uint8_t, fri::kCommandPacketSize> tx_{};
  fri::CommandPacket command_{};
  std::optional<Endpoint> reply_to_;
  std::optional<Endpoint> locked_;
  bool accept_any_ = false;
  std::optional<fri::DecodeError> last_error_;
  std::array<std::uint64_t, 5> rejected_{};
};

}  // namespace dac::hardware
