#include "dac/hardware/markers/marker_receiver.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <vector>

#include "dac/systems/framework/context.h"
#include "dac/systems/framework/state.h"

namespace dac::hardware {

namespace internal {

/// The resource "marker_socket": the socket and the buffers of one update.
struct MarkerReceiverSocket {
  explicit MarkerReceiverSocket(Endpoint bind) : socket(bind), buffer(65536) {}
  UdpSocket socket;                  ///< bound when made; closed when destroyed
  std::vector<std::uint8_t> buffer;  ///< the largest UDP datagram, so nothing is truncated
  MarkerPacket decoded;
  MarkerDecodeError error;
};

}  // namespace internal

using internal::MarkerReceiverSocket;
using systems::Context;
using systems::DependencyTicket;

namespace {
void Fail(const std::string& what) { throw std::invalid_argument("MarkerReceiver: " + what); }
}  // namespace

MarkerReceiver::MarkerReceiver(const MarkerReceiverConfig& config)
    : cfg_(config),
      cloud_output_(DeclareAbstractOutputPort<constraints::PointCloud>(
          "cloud", constraints::PointCloud{}, &MarkerReceiver::CalcCloud,
          {DependencyTicket::xa()})),
      age_output_(DeclareVectorOutputPort("age", 1, &MarkerReceiver::CalcAge,
                                          {DependencyTicket::xa(), DependencyTicket::time()})),
      status_output_(DeclareAbstractOutputPort<MarkerStreamStatus>(
          "status", MarkerStreamStatus{}, &MarkerReceiver::CalcStatus, {DependencyTicket::xa()})) {
  if (!(cfg_.period > 0) || !std::isfinite(cfg_.period)) {
    Fail("period " + std::to_string(cfg_.period) + " s must be finite and > 0");
  }
  if (cfg_.max_markers == 0 || cfg_.max_markers > kMaxMarkers) {
    Fail("max_markers " + std::to_string(cfg_.max_markers) + " must be in 1.." +
         std::to_string(kMaxMarkers));
  }
  if (cfg_.max_authenticated_per_update < 1) {
    Fail("max_authenticated_per_update " + std::to_string(cfg_.max_authenticated_per_update) +
         " must be >= 1");
  }
  if (cfg_.max_datagrams_per_update < 1) {
    Fail("max_datagrams_per_update " + std::to_string(cfg_.max_datagrams_per_update) +
         " must be >= 1");
  }
  if (!(std::isfinite(cfg_.assumed_latency) && cfg_.assumed_latency >= 0.0 &&
        cfg_.assumed_latency <= 1.0)) {
    Fail("assumed_latency " + std::to_string(cfg_.assumed_latency) +
         " s must be in [0, 1] (a tracker's capture-to-arrival latency)");
  }
  if (!(cfg_.restart_after >= 0)) {
    Fail("restart_after " + std::to_string(cfg_.restart_after) + " s must be >= 0 (or +inf)");
  }
  if (!cfg_.key && !cfg_.accept_unauthenticated) {
    Fail(
        "no key: set config.key for the authenticated stream (version 2), or "
        "accept_unauthenticated = true to take version 1, which anyone on the network can send");
  }
  decode_.max_markers = cfg_.max_markers;
  decode_.key = cfg_.key ? &*cfg_.key : nullptr;
  decode_.accept_unauthenticated = cfg_.accept_unauthenticated;

  state_index_ = DeclareAbstractState(MarkerReceiverState{});
  socket_ = DeclareResource<MarkerReceiverSocket>("marker_socket", [this](const Context&) {
    // Binds: a failure throws std::system_error "UdpSocket: bind <address>:<port>: <reason>",
    // which OpenResources wraps in a ResourceError naming this block.
    auto opened = std::make_unique<MarkerReceiverSocket>(cfg_.bind);
    opened->socket.SetPeerFilter(cfg_.sender);
    return opened;
  });

  DeclarePeriodicUnrestrictedUpdateEvent(
      cfg_.period, 0.0,
      [this](const Context& context, systems::State* next) { Drain(context, next); });
}

const Context& MarkerReceiver::MyContext(const Context& context) const {
  return &context.system() == this ? context : GetMyContextFromRoot(context);
}

const MarkerReceiverState& MarkerReceiver::GetState(const Context& context) const {
  return MyContext(context).get_abstract_state<MarkerReceiverState>(state_index_);
}

UdpSocket& MarkerReceiver::GetSocket(const Context& context) const {
  return GetResource(MyContext(context), socket_).socket;
}

void MarkerReceiver::Drain(const Context& context, systems::State* next) const {
  MarkerReceiverSocket& rt = GetResource(context, socket_);
  auto& s = next->get_mutable_abstract_state<MarkerReceiverState>(state_index_);
  MarkerStreamStatus& st = s.status;
  MarkerStreamStats& stats = st.stats;
  const double now = context.get_time();
  ++stats.updates;
  st.fresh = false;
  bool accepted_now = false;
  const int limit = cfg_.key
                        ? std::min(cfg_.max_datagrams_per_update, cfg_.max_authenticated_per_update)
                        : cfg_.max_datagrams_per_update;
  for (int k = 0; k < limit; ++k) {
    const auto r = rt.socket.Receive(rt.buffer, std::chrono::nanoseconds(0));
    if (r.status == UdpSocket::Status::kTimeout) break;
    if (r.status == UdpSocket::Status::kError) {
      ++stats.receive_errors;
      break;
    }
    ++stats.datagrams;
    if (r.status == UdpSocket::Status::kTruncated) {  // larger than any UDP datagram: never
      ++stats.rejected[static_cast<std::size_t>(MarkerDecodeErrorCode::kSizeMismatch)];
      st.has_error = true;
      st.last_error = MarkerDecodeError{
          MarkerDecodeErrorCode::kSizeMismatch, 0, -1, -1, kMaxMarkerPacketSize, r.size};
      continue;
    }
    const std::span<const std::uint8_t> bytes(rt.buffer.data(), r.size);
    if (!DecodeMarkerPacket(bytes, decode_, &rt.decoded, &rt.error)) {
      ++stats.rejected[static_cast<std::size_t>(rt.error.code)];
      st.has_error = true;
      st.last_error = rt.error;
      continue;
    }
    const std::uint64_t f = rt.decoded.frame;
    if (st.has_frame && f == st.frame) {
      ++stats.duplicates;
      continue;
    }
    const bool authenticated = rt.decoded.version == kMarkerAuthenticatedVersion;
    if (st.has_frame && f < st.frame) {
      if (authenticated || !(now - st.receive_time > cfg_.restart_after)) {
        ++stats.out_of_order;
        continue;
      }
      ++stats.restarts;
    } else if (st.has_frame) {
      stats.frames_lost += f - st.frame - 1;
    }
    if (accepted_now) ++stats.superseded;
    accepted_now = true;
    ++stats.accepted;
    ++(authenticated ? stats.accepted_authenticated : stats.accepted_unauthenticated);
    s.packet = rt.decoded;
    st.has_frame = true;
    st.fresh = true;
    st.frame = f;
    st.sender_time = rt.decoded.timestamp;
    st.receive_time = now;
    st.capture_time = CaptureTime(now, rt.decoded.timestamp);
    st.markers = rt.decoded.count;
    st.visible = rt.decoded.num_visible();
  }
  stats.foreign = rt.socket.stats().dropped_foreign;
}

void MarkerReceiver::CalcAge(const Context& context, Eigen::VectorXd* age) const {
  const auto& s = context.get_abstract_state<MarkerReceiverState>(state_index_).status;
  (*age)[0] = s.has_frame ? std::max(0.0, context.get_time() - s.receive_time)
                          : std::numeric_limits<double>::infinity();
}

void MarkerReceiver::CalcStatus(const Context& context, MarkerStreamStatus* status) const {
  *status = context.get_abstract_state<MarkerReceiverState>(state_index_).status;
}

double MarkerReceiver::CaptureTime(double receive_time, double sender_time) const {
  switch (cfg_.timestamp) {
    case MarkerTimestamp::kSynchronisedClock: {
      timespec now{};
      clock_gettime(CLOCK_REALTIME, &now);  // vDSO: no system call, no allocation
      const double wall = static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
      return receive_time - (wall - sender_time);
    }
    case MarkerTimestamp::kSenderTime:
      return sender_time;
    case MarkerTimestamp::kReceiveTime:
      break;
  }
  return receive_time - cfg_.assumed_latency;
}

void MarkerReceiver::CalcCloud(const Context& context, constraints::PointCloud* cloud) const {
  const auto& s = context.get_abstract_state<MarkerReceiverState>(state_index_);
  const MarkerPacket& p = s.packet;
  const auto n = static_cast<Eigen::Index>(s.status.has_frame ? s.status.visible : 0);
  cloud->Refill(n, false, false, [&p](Eigen::Matrix3Xd& x, Eigen::Matrix3Xd&, Eigen::Matrix3Xd&) {
    Eigen::Index j = 0;
    for (std::size_t i = 0; i < p.count; ++i) {
      if (!p.visible[i]) continue;
      for (int k = 0; k < 3; ++k) {
        x(k, j) = static_cast<double>(p.positions[i][static_cast<std::size_t>(k)]);
      }
      ++j;
    }
  });
  if (cloud->frame() != cfg_.frame) cloud->set_frame(cfg_.frame);
  if (!s.status.has_frame) {
    cloud->set_timestamp(0.0);
  } else {
    cloud->set_timestamp(cfg_.timestamp == MarkerTimestamp::kSenderTime ? s.status.sender_time
                                                                        : s.status.capture_time);
  }
}

}  // namespace dac::hardware
