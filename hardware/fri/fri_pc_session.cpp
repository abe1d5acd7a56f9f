#include "dac/hardware/fri/fri_pc_session.h"

namespace dac::hardware {

FriPcSession::FriPcSession(const FriPcSessionConfig& config)
    : socket_(config.bind),
      client_(config.client),
      t0_(std::chrono::steady_clock::now()),
      accept_any_(config.accept_any_sender) {
  socket_.SetPeerFilter(config.krc);
}

double FriPcSession::now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

FriPcSession::Event FriPcSession::Receive(std::chrono::nanoseconds timeout) {
  const auto r = socket_.Receive(rx_, timeout);
  Event ev = Event::kTimeout;
  if (r.status == UdpSocket::Status::kOk) {
    const auto d = fri::DecodeMeasurement(std::span<const std::uint8_t>(rx_.data(), r.size));
    if (d.ok()) {
      if (!accept_any_ && !locked_) {  // the first valid sender: answer only it from now on
        locked_ = r.from;
        socket_.SetPeerFilter(r.from);
      }
      if (client_.OnMeasurement(d.value(), now()) == FriClient::MeasurementVerdict::kAccepted) {
        reply_to_ = r.from;
        ev = Event::kMeasurement;
      } else {
        ev = Event::kStale;
      }
    } else {
      last_error_ = d.error();
      ++rejected_[static_cast<int>(d.error().code)];
      ev = Event::kRejected;
    }
  } else if (r.status == UdpSocket::Status::kTruncated) {
    fri::DecodeError e;
    e.code = fri::DecodeErrorCode::kWrongSize;
    e.packet = "measurement";
    e.expected = fri::kMeasurementPacketSize;
    e.actual = r.size;
    last_error_ = e;
    ++rejected_[static_cast<int>(e.code)];
    ev = Event::kRejected;
  }
  client_.CheckTimeout(now());
  return ev;
}

bool FriPcSession::Answer(std::span<const double, fri::kNumJoints> torque) {
  if (!client_.has_measurement() || !reply_to_) return false;
  client_.BuildCommand(torque, command_);
  fri::Encode(command_, tx_);
  return socket_.Send(tx_, *reply_to_);
}

}  // namespace dac::hardware
