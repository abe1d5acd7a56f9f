#pragma once
/// MarkerReceiver — the tracked markers streamed over UDP (hardware/markers/marker_packet.h) as
/// a point cloud, the way the paper's controller received the Optotrak's markers on the phantom
/// (Petersen & Rodriguez y Baena, §III.A, §III.D).
///
///   inputs   none
///   outputs  "cloud"     PointCloud: the visible markers of the newest frame, in packet order
///                        (invisible ones dropped), no velocities; frame = config.frame;
///                        timestamp = the context time at which the frame was received, less
///                        config.assumed_latency (MarkerTimestamp::kReceiveTime, default), the
///                        capture time from a synchronised sender (kSynchronisedClock), or the
///                        packet's own timestamp
///                        on the sender's clock (kSenderTime)
///            "age"       vector[1]: t − (context time at which the newest frame was received),
///                        s, ≥ 0; +inf before the first frame
///            "status"    MarkerStreamStatus: newest frame number, its times, counts, the last
///                        decode error and the statistics (MarkerStreamStats)
///   state    one abstract MarkerReceiverState (the newest packet and the status); the cloud and
///            status depend on it only, the age on it and the time. No feedthrough (no inputs).
///
/// Before the first frame: the cloud is empty (timestamp 0), age = +inf, status.has_frame false.
/// A downstream SafetyMonitor therefore holds the robot until the stream starts.
///
/// Authentication (secure by default). With config.key the receiver takes version 2 datagrams
/// (marker_packet.h: a MAC over the whole datagram) whose tag verifies with that key; a bad tag
/// (forged, altered, another key) is rejected as kBadTag, a truncated one as kSizeMismatch, a
/// version 1 datagram as kUnauthenticated. Version 1 (no MAC) is taken only with
/// config.accept_unauthenticated = true, set explicitly; with both, both are taken (a migration).
/// With neither, the constructor throws: a receiver that would take nothing, or anything, is not
/// built by default. stats.accepted_authenticated / accepted_unauthenticated say which arrived.
///
/// Update (periodic unrestricted event, config.period, default 1 ms, offset 0): drains the socket
/// without blocking (at most max_datagrams_per_update datagrams, and with a key at most
/// max_authenticated_per_update: a tag check costs about 1 µs, so a flood of forged datagrams
/// adds at most that many µs to a tick; the rest wait in the socket for the next update) and, for
/// each datagram:
///   - from a sender other than config.sender (if set): dropped by the socket's peer filter,
///     counted (stats.foreign);
///   - not a valid datagram (including one whose tag does not verify, or of a version not
///     accepted): rejected, counted per MarkerDecodeErrorCode (stats.rejected) and kept as
///     status.last_error; nothing else changes (a marker count above config.max_markers is
///     kTooManyMarkers);
///   - frame number = the newest's: a duplicate, ignored and counted (stats.duplicates);
///   - frame number < the newest's: out of order, ignored and counted (stats.out_of_order),
///     UNLESS the frame is version 1 and the newest is older than config.restart_after: then the
///     sender is taken to have restarted its counter, the frame is accepted and counted
///     (stats.restarts). A version 2 frame is never taken as a restart: the frame number is the
///     replay guard (an authenticated datagram recorded and sent again later is older than the
///     newest, so it is ignored and counted), and a signing sender numbers its frames so that a
///     restarted sender continues above (dac_marker_sender: the wall clock in µs);
///   - otherwise accepted: it becomes the newest (stats.accepted; skipped frame numbers are
///     added to stats.frames_lost; a frame accepted and replaced in the same update counts as
///     superseded).
/// The receive time of a frame is the context time of the update that read it, so the age
/// resolution is one period, and the time between arrival and use is at most one period.
///
/// Lifecycle of the socket. The UDP socket (bound to config.bind, with the sender filter) and the
/// update's buffers (receive: 64 KiB, the largest UDP datagram; decode) are one resource of the
/// context, "marker_socket" (LeafSystem::DeclareResource). It is opened by
/// System::OpenResources(context), which Simulator::Initialize and RealtimeExecutor::Initialize
/// call before the initialization events, so a port in use fails before the first update with
/// systems::ResourceError "MarkerReceiver '<name>': could not open resource 'marker_socket':
/// UdpSocket: bind <address>:<port>: <errno text>" (the std::system_error nested). It is closed
/// (the port free again) by System::CloseResources(context) or when the context is destroyed.
/// Nothing opens it implicitly: GetSocket and the update on a context whose socket is not open
/// throw std::logic_error naming the block. A cloned context starts with it closed;
/// OpenResources on the clone binds a socket of its own (a fixed port the original still holds
/// fails there, naming the block and the port). An update allocates nothing after the first
/// frame of a given visible count. One thread.
///
/// Errors (std::invalid_argument naming the option): period ≤ 0 or not finite, max_markers 0 or
/// above kMaxMarkers, max_datagrams_per_update or max_authenticated_per_update < 1, restart_after <
/// 0 or NaN, neither key nor accept_unauthenticated.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "dac/hardware/markers/marker_key.h"
#include "dac/hardware/markers/marker_packet.h"
#include "dac/hardware/net/udp_socket.h"
#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/leaf_system.h"

namespace dac::hardware {

enum class MarkerTimestamp {
  kReceiveTime,  ///< the context time of the update that received the frame (default), less
                 ///< config.assumed_latency: the capture time when the tracker's lag is known
  kSenderTime,   ///< the packet's timestamp, on the sender's clock
  /// The capture time on the context clock from a sender whose clock is synchronised with this
  /// host's CLOCK_REALTIME (chrony or PTP on both, e.g. `dac_marker_sender --clock realtime`):
  /// receive time − (CLOCK_REALTIME at the update − the packet's timestamp). An age below 0
  /// (clocks apart) is kept as it is: a SurfaceMotionPredictor downstream ignores and counts a
  /// frame from the future.
  kSynchronisedClock,
};

struct MarkerReceiverConfig {
  Endpoint bind = Endpoint::Any(49950);   ///< where the stream arrives (port 0: ephemeral)
  std::optional<Endpoint> sender;         ///< accept datagrams only from here (port 0 = any port)
  std::size_t max_markers = kMaxMarkers;  ///< frames with more markers are rejected
  double period = 0.001;                  ///< s, of the draining update
  int max_datagrams_per_update = 1024;    ///< bound on one update's work
  /// With a key: bound on the datagrams (each a tag check, ~1 µs) one update reads.
  int max_authenticated_per_update = 4;
  MarkerTimestamp timestamp = MarkerTimestamp::kReceiveTime;
  /// s, with kReceiveTime: the tracker's latency from capture to arrival, subtracted from the
  /// receive time (0 ≤ assumed_latency ≤ 1; measure it, e.g. with a synchronised sender).
  double assumed_latency = 0.0;
  /// s: a frame number below the newest is a sender restart (accepted) when the newest frame
  /// is older than this; +inf = never (a restarted sender then needs a new context).
  double restart_after = 1.0;
  std::string frame = "world";  ///< frame name given to the output cloud
  /// The key of the authenticated stream (version 2 datagrams, verified); none: version 2 refused.
  std::optional<MarkerKey> key;
  /// Take version 1 datagrams (no authentication: anyone who can reach the port moves the
  /// cloud). Off unless set on purpose.
  bool accept_unauthenticated = false;
};

struct MarkerStreamStats {
  std::uint64_t datagrams = 0;                 ///< datagrams read from the socket (accepted sender)
  std::uint64_t accepted = 0;                  ///< frames that became the newest
  std::uint64_t accepted_authenticated = 0;    ///< of which version 2 (tag verified)
  std::uint64_t accepted_unauthenticated = 0;  ///< of which version 1
  std::uint64_t superseded = 0;    ///< accepted, then replaced by a newer one in the same update
  std::uint64_t duplicates = 0;    ///< frame number equal to the newest's, ignored
  std::uint64_t out_of_order = 0;  ///< frame number below the newest's, ignored
  std::uint64_t restarts = 0;      ///< frame number below the newest's, accepted (restart_after)
  std::uint64_t frames_lost = 0;   ///< frame numbers skipped between accepted frames
  std::array<std::uint64_t, kNumMarkerDecodeErrorCodes> rejected{};  ///< per error code
  std::uint64_t foreign = 0;         ///< datagrams from other senders (peer filter)
  std::uint64_t receive_errors = 0;  ///< recvmsg failures
  std::uint64_t updates = 0;         ///< draining updates run
  std::uint64_t rejected_total() const {
    std::uint64_t s = 0;
    for (auto r : rejected) s += r;
    return s;
  }
  std::uint64_t rejected_of(MarkerDecodeErrorCode c) const {
    return rejected[static_cast<std::size_t>(c)];
  }
  /// Frames ignored because they were not newer (duplicates + out of order).
  std::uint64_t stale_frames() const { return duplicates + out_of_order; }
};

struct MarkerStreamStatus {
  bool has_frame = false;   ///< a frame has been accepted
  bool fresh = false;       ///< the last update accepted a new frame
  std::uint64_t frame = 0;  ///< the newest frame number
  double sender_time = 0;   ///< its timestamp (sender's clock), s
  double receive_time = -std::numeric_limits<double>::infinity();  ///< context time, s
  /// The newest frame's capture time on the context clock (MarkerTimestamp), s: the cloud's
  /// timestamp for kReceiveTime and kSynchronisedClock.
  double capture_time = -std::numeric_limits<double>::infinity();
  std::size_t markers = 0;       ///< markers in the newest frame
  std::size_t visible = 0;       ///< of which visible (the cloud's size)
  bool has_error = false;        ///< a datagram has been rejected
  MarkerDecodeError last_error;  ///< the most recent rejection
  MarkerStreamStats stats;
};

/// The block's abstract state.
struct MarkerReceiverState {
  MarkerPacket packet;  ///< the newest accepted frame (count 0 before one)
  MarkerStreamStatus status;
};

namespace internal {
struct MarkerReceiverSocket;
}

class MarkerReceiver final : public systems::LeafSystem {
 public:
  explicit MarkerReceiver(const MarkerReceiverConfig& config);
  MarkerReceiver(const MarkerReceiver&) = delete;
  MarkerReceiver& operator=(const MarkerReceiver&) = delete;

  const MarkerReceiverConfig& config() const { return cfg_; }
  const systems::OutputPortOf<constraints::PointCloud>& get_cloud_output_port() const {
    return cloud_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_age_output_port() const { return age_output_; }
  const systems::OutputPortOf<MarkerStreamStatus>& get_status_output_port() const {
    return status_output_;
  }

  // ---- context helpers: this block's context or a root context containing it ----
  const MarkerReceiverState& GetState(const systems::Context& context) const;
  /// The open socket of `context`; local() gives the bound port. It never opens one: before a
  /// driver's Initialize (or System::OpenResources), or after CloseResources, it throws
  /// std::logic_error naming the block and the resource "marker_socket".
  UdpSocket& GetSocket(const systems::Context& context) const;

 private:
  const systems::Context& MyContext(const systems::Context& context) const;
  void Drain(const systems::Context& context, systems::State* next) const;
  void CalcCloud(const systems::Context& context, constraints::PointCloud* cloud) const;
  double CaptureTime(double receive_time, double sender_time) const;
  void CalcAge(const systems::Context& context, Eigen::VectorXd* age) const;
  void CalcStatus(const systems::Context& context, MarkerStreamStatus* status) const;

  MarkerReceiverConfig cfg_;
  MarkerDecodeOptions decode_;  ///< points into cfg_.key
  int state_index_ = -1;
  systems::ResourceIndex<internal::MarkerReceiverSocket> socket_;
  systems::OutputPortOf<constraints::PointCloud> cloud_output_;
  systems::OutputPortOf<Eigen::VectorXd> age_output_;
  systems::OutputPortOf<MarkerStreamStatus> status_output_;
};

}  // namespace dac::hardware
