#include "dac/hardware/fri/krc_emulator.h"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace dac::hardware {

using fri::InterfaceState;

namespace {

constexpr std::int64_t kNsPerS = 1000000000;
// A late send shortens the PC's answer window by at most 1/kLateSendCatchUp of a cycle.
constexpr std::int64_t kLateSendCatchUp = 4;

std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void SleepUntil(std::int64_t deadline_ns) {
  timespec ts{static_cast<time_t>(deadline_ns / kNsPerS), static_cast<long>(deadline_ns % kNsPerS)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void Fail(const std::string& what) { throw std::invalid_argument("KrcEmulatorConfig: " + what); }

bool ValidRate(double p) { return p >= 0 && p <= 1; }

KrcLinkConfig LinkConfig(const KrcEmulatorConfig& c) {
  KrcLinkConfig l = c.link;
  l.cycle_time = c.cycle;
  return l;
}

void PutU16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFFu);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}

}  // namespace

KrcEmulator::KrcEmulator(multibody::RobotModel model, const KrcEmulatorConfig& config)
    : model_(std::move(model)),
      cfg_(config),
      ws_(model_.MakeWorkspace()),
      socket_(config.bind),
      link_(LinkConfig(config)) {
  if (model_.num_joints() != fri::kNumJoints) {
    Fail("the model '" + model_.name() + "' has " + std::to_string(model_.num_joints()) +
         " joints; the LWR has 7");
  }
  if (cfg_.remote.port == 0) Fail("remote " + cfg_.remote.ToString() + " needs a port");
  if (!(cfg_.cycle >= 0.001 && cfg_.cycle <= 0.1)) {
    Fail("cycle " + std::to_string(cfg_.cycle) + " s is outside FRI's 0.001..0.1 s");
  }
  if (!(cfg_.duration >= 0) || !std::isfinite(cfg_.duration)) {
    Fail("duration " + std::to_string(cfg_.duration) + " s must be finite and >= 0");
  }
  if (!(cfg_.answer_wait >= 0) || !std::isfinite(cfg_.answer_wait)) {
    Fail("answer_wait " + std::to_string(cfg_.answer_wait) + " s must be finite and >= 0");
  }
  if (cfg_.substeps < 1 || cfg_.substeps > 100) {
    Fail("substeps " + std::to_string(cfg_.substeps) + " is outside 1..100");
  }
  const auto& f = cfg_.faults;
  const std::pair<const char*, double> rates[] = {
      {"drop_rate", f.drop_rate},           {"delay_rate", f.delay_rate},
      {"duplicate_rate", f.duplicate_rate}, {"reorder_rate", f.reorder_rate},
      {"corrupt_rate", f.corrupt_rate},     {"wrong_size_rate", f.wrong_size_rate},
      {"late_send_rate", f.late_send_rate}};
  for (const auto& [name, p] : rates) {
    if (!ValidRate(p))
      Fail(std::string("faults.") + name + " " + std::to_string(p) + " is outside 0..1");
  }
  if (!(f.delay >= 0 && f.delay <= 1)) {
    Fail("faults.delay " + std::to_string(f.delay) + " s is outside 0..1 s");
  }
  if (!(f.late_send >= 0 && f.late_send <= cfg_.cycle)) {
    Fail("faults.late_send " + std::to_string(f.late_send) + " s is outside 0..cycle (" +
         std::to_string(cfg_.cycle) + " s)");
  }
  const int n = fri::kNumJoints;
  lower_ = model_.position_lower_limits();
  upper_ = model_.position_upper_limits();
  vmax_ = model_.velocity_limits();
  q_ = cfg_.initial_positions.size() == 0 ? Eigen::VectorXd::Zero(n) : cfg_.initial_positions;
  if (q_.size() != n) {
    Fail("initial_positions has size " + std::to_string(q_.size()) + ", expected 7");
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(q_[i]) || q_[i] < lower_[i] || q_[i] > upper_[i]) {
      Fail("initial_positions[" + std::to_string(i) + "] = " + std::to_string(q_[i]) +
           " is outside the joint limits [" + std::to_string(lower_[i]) + ", " +
           std::to_string(upper_[i]) + "]");
    }
  }
  v_ = Eigen::VectorXd::Zero(n);
  q_krl_ = q_;
  for (Eigen::VectorXd* x : {&tau_, &tau_add_, &k_, &d_, &gravity_, &qdd_, &rk_q_, &rk_v_, &k1q_,
                             &k1v_, &k2q_, &k2v_, &k3q_, &k3v_, &k4q_, &k4v_}) {
    x->setZero(n);
  }
  mass_.setZero(n, n);
  jac_.setZero(6, n);
  model_.Gravity(ws_, q_, gravity_);
  tau_ = gravity_;

  std::size_t cap = 16;
  if (f.delay > 0) cap += static_cast<std::size_t>(std::ceil(f.delay / cfg_.cycle)) * 2;
  delayed_.resize(std::min<std::size_t>(cap, 4096));
  rng_.seed(f.seed);
  socket_.SetPeerFilter(Endpoint{cfg_.remote.address, 0});
  if (cfg_.record) {
    trajectory_.reserve(static_cast<std::size_t>(cfg_.duration / cfg_.cycle) + 2);
  }
}

KrcEmulator::~KrcEmulator() = default;

double KrcEmulator::WallSeconds(std::int64_t now_ns) const {
  return static_cast<double>(now_ns - start_ns_) * 1e-9;
}

bool KrcEmulator::Draw(double p) {
  if (p <= 0 || time_ < cfg_.faults.start) return false;
  if (p >= 1) return true;
  return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p;
}

void KrcEmulator::FillMeasurement() {
  const int n = fri::kNumJoints;
  const auto& tool = model_.tool();
  model_.MassMatrix(ws_, q_, mass_);
  model_.Gravity(ws_, q_, gravity_);
  model_.SpatialJacobian(ws_, q_, tool, jac_);
  const Eigen::Isometry3d pose = model_.LinkPose(ws_, q_, tool.link);
  const Eigen::Vector3d p = pose * tool.point;
  auto& d = m_.data;
  const bool cmd = link_.state() == InterfaceState::kCommand;
  if (!cmd) q_krl_ = q_;  // MON: the KRC holds (commands) the position it is at
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    d.msr_jnt_pos[u] = static_cast<float>(q_[i]);
    d.cmd_jnt_pos[u] = static_cast<float>(q_krl_[i]);
    d.cmd_jnt_pos_fri_offset[u] =
        cmd && commanded_ ? command_.jnt_pos[u] - static_cast<float>(q_krl_[i]) : 0.0f;
    d.msr_jnt_trq[u] = static_cast<float>(tau_[i]);
    d.est_ext_jnt_trq[u] = 0.0f;
    d.gravity[u] = static_cast<float>(gravity_[i]);
    for (int j = 0; j < n; ++j) {
      d.mass_matrix[static_cast<std::size_t>(i * n + j)] = static_cast<float>(mass_(i, j));
    }
    // FRI rows X, Y, Z, RZ, RY, RX; the model's spatial Jacobian has rows [ωx ωy ωz vx vy vz].
    constexpr int kRow[6] = {3, 4, 5, 2, 1, 0};
    for (int r = 0; r < 6; ++r) {
      d.jacobian[static_cast<std::size_t>(r * n + i)] = static_cast<float>(jac_(kRow[r], i));
    }
    m_.robot.temperature[u] = 35.0f;
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      d.msr_cart_pos[static_cast<std::size_t>(4 * r + c)] = static_cast<float>(pose.linear()(r, c));
    }
    d.msr_cart_pos[static_cast<std::size_t>(4 * r + 3)] = static_cast<float>(p[r]);
  }
  d.cmd_cart_pos = d.msr_cart_pos;
  d.est_ext_tcp_ft = {};
  m_.robot.power = 0x7F;
  m_.robot.error = 0;
  m_.robot.warning = 0;
}

void KrcEmulator::SendBytes(const std::uint8_t* data, std::size_t size) {
  if (socket_.Send(std::span<const std::uint8_t>(data, size), cfg_.remote)) ++stats_.sent;
}

void KrcEmulator::SendMeasurement(std::int64_t now_ns) {
  const auto& f = cfg_.faults;
  fri::Encode(m_, tx_);
  const bool send_held = have_held_ && held_step_ != step_;
  if (Draw(f.drop_rate)) {
    ++stats_.dropped;
  } else {
    Pending cur;
    cur.size = fri::kMeasurementPacketSize;
    std::memcpy(cur.bytes.data(), tx_.data(), tx_.size());
    if (Draw(f.corrupt_rate)) {
      ++stats_.corrupted;
      switch (corrupt_kind_++ % 3) {
        case 0: {  // NaN in msrJntPos[0] (f32 0x7FC00000, little-endian)
          const std::size_t at = fri::FieldOffset<fri::MeasurementPacket>("data.msrJntPos");
          cur.bytes[at] = 0x00;
          cur.bytes[at + 1] = 0x00;
          cur.bytes[at + 2] = 0xC0;
          cur.bytes[at + 3] = 0x7F;
          break;
        }
        case 1:
          PutU16(&cur.bytes[fri::FieldOffset<fri::MeasurementPacket>("header.datagramId")],
                 fri::kMeasurementDatagramId + 1);
          break;
        default:
          PutU16(&cur.bytes[fri::FieldOffset<fri::MeasurementPacket>("intf.state")], 7);
          break;
      }
    }
    if (Draw(f.wrong_size_rate)) {
      ++stats_.wrong_size;
      cur.size = (wrong_size_kind_++ % 2 == 0) ? fri::kMeasurementPacketSize - 16
                                               : fri::kMeasurementPacketSize + 16;
    }
    if (f.delay > 0 && Draw(f.delay_rate)) {
      if (delayed_count_ == delayed_.size()) {
        ++stats_.delay_queue_full;
      } else {
        Pending& slot = delayed_[(delayed_head_ + delayed_count_) % delayed_.size()];
        slot = cur;
        slot.release_ns = now_ns + static_cast<std::int64_t>(f.delay * 1e9);
        ++delayed_count_;
        ++stats_.delayed;
      }
    } else if (!have_held_ && Draw(f.reorder_rate)) {
      held_ = cur;
      have_held_ = true;
      held_step_ = step_;
      ++stats_.reordered;
    } else {
      SendBytes(cur.bytes.data(), cur.size);
      if (Draw(f.duplicate_rate)) {
        SendBytes(cur.bytes.data(), cur.size);
        ++stats_.duplicated;
      }
    }
  }
  if (send_held) {  // the held packet goes after its successor
    SendBytes(held_.bytes.data(), held_.size);
    have_held_ = false;
  }
}

void KrcEmulator::FlushDelayed(std::int64_t now_ns) {
  while (delayed_count_ > 0 && delayed_[delayed_head_].release_ns <= now_ns) {
    const Pending& p = delayed_[delayed_head_];
    SendBytes(p.bytes.data(), p.size);
    delayed_head_ = (delayed_head_ + 1) % delayed_.size();
    --delayed_count_;
  }
}

void KrcEmulator::ReceiveUntil(std::int64_t deadline_ns, bool until_answered) {
  for (;;) {
    std::int64_t now = MonotonicNs();
    FlushDelayed(now);
    std::int64_t wake = deadline_ns;
    if (delayed_count_ > 0) wake = std::min(wake, delayed_[delayed_head_].release_ns);
    const auto r =
        socket_.Receive(rx_, std::chrono::nanoseconds(std::max<std::int64_t>(0, wake - now)));
    if (r.status == UdpSocket::Status::kOk) {
      const auto d = fri::DecodeCommand(std::span<const std::uint8_t>(rx_.data(), r.size));
      if (d.ok()) {
        switch (link_.OnCommand(d.value(), WallSeconds(MonotonicNs()))) {
          case KrcLink::CommandVerdict::kTimely:
            ++stats_.commands_timely;
            break;
          case KrcLink::CommandVerdict::kLate:
            ++stats_.commands_late;
            break;
          case KrcLink::CommandVerdict::kDuplicate:
          case KrcLink::CommandVerdict::kNotOpen:
            ++stats_.commands_duplicate;
            break;
        }
      } else {
        ++stats_.commands_rejected[static_cast<std::size_t>(d.error().code)];
      }
    } else if (r.status == UdpSocket::Status::kTruncated) {
      ++stats_.commands_rejected[static_cast<std::size_t>(fri::DecodeErrorCode::kWrongSize)];
    }
    now = MonotonicNs();
    FlushDelayed(now);
    if (now >= deadline_ns || (until_answered && link_.answered())) return;
  }
}

void KrcEmulator::ComputeTorque(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                Eigen::VectorXd& tau) {
  // Joint impedance law of the KRC (fri-1.x.md): τ = k (q_cmd − q) − D(d) + τ_add + g(q).
  model_.Gravity(ws_, q, gravity_);
  tau = tau_add_ + gravity_;
  for (int i = 0; i < fri::kNumJoints; ++i) {
    if (k_[i] > 0) {
      const auto u = static_cast<std::size_t>(i);
      tau[i] += k_[i] * (command_.jnt_pos[u] - q[i]) -
                2.0 * d_[i] * std::sqrt(k_[i] * mass_(i, i)) * v[i];
    }
  }
}

void KrcEmulator::Derivative(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                             Eigen::VectorXd& qdd) {
  ComputeTorque(q, v, tau_);
  model_.ForwardDynamics(ws_, q, v, tau_, multibody::Vector6d::Zero(), qdd);
}

void KrcEmulator::Integrate() {
  if (!commanded_) {  // the brakes / position control hold the robot
    v_.setZero();
    model_.Gravity(ws_, q_, gravity_);
    tau_ = gravity_;
    return;
  }
  const double h = cfg_.cycle / cfg_.substeps;
  for (int s = 0; s < cfg_.substeps; ++s) {  // classical RK4 on (q, q̇)
    k1q_ = v_;
    Derivative(q_, v_, k1v_);
    rk_q_ = q_ + 0.5 * h * k1q_;
    rk_v_ = v_ + 0.5 * h * k1v_;
    k2q_ = rk_v_;
    Derivative(rk_q_, rk_v_, k2v_);
    rk_q_ = q_ + 0.5 * h * k2q_;
    rk_v_ = v_ + 0.5 * h * k2v_;
    k3q_ = rk_v_;
    Derivative(rk_q_, rk_v_, k3v_);
    rk_q_ = q_ + h * k3q_;
    rk_v_ = v_ + h * k3v_;
    k4q_ = rk_v_;
    Derivative(rk_q_, rk_v_, k4v_);
    q_ += (h / 6.0) * (k1q_ + 2.0 * k2q_ + 2.0 * k3q_ + k4q_);
    v_ += (h / 6.0) * (k1v_ + 2.0 * k2v_ + 2.0 * k3v_ + k4v_);
  }
  ComputeTorque(q_, v_, tau_);  // msrJntTrq of the next measurement
}

// In command mode beyond a joint's position or velocity limit: the first violation kept, the
// interface forced to monitor mode.
void KrcEmulator::CheckJointLimits() {
  for (int i = 0; i < fri::kNumJoints; ++i) {
    if (q_[i] < lower_[i] || q_[i] > upper_[i] || std::abs(v_[i]) > vmax_[i]) {
      if (stats_.limit_violations == 0) {
        auto& first = stats_.first_limit_violation;
        first.joint = i + 1;
        first.velocity = std::abs(v_[i]) > vmax_[i];
        first.value = first.velocity ? v_[i] : q_[i];
        first.limit = first.velocity ? vmax_[i] : (q_[i] < lower_[i] ? lower_[i] : upper_[i]);
        first.time = time_;
      }
      ++stats_.limit_violations;
      link_.ForceMonitor(MonitorReason::kLimitExceeded);
      break;
    }
  }
}

// The link's active command in command mode (its torque, stiffness and damping), else none.
void KrcEmulator::TakeCommand() {
  commanded_ = link_.state() == InterfaceState::kCommand && link_.has_active_command();
  if (commanded_) {
    command_ = link_.active_command();
    ++stats_.commanded_cycles;
    if (link_.cycles_since_command() > 0) ++stats_.extrapolated_cycles;
    for (int i = 0; i < fri::kNumJoints; ++i) {
      const auto u = static_cast<std::size_t>(i);
      tau_add_[i] = command_.add_jnt_trq[u];
      k_[i] = (command_.cmd_flags & fri::cmd_flags::kJntStiff) ? command_.jnt_stiffness[u] : 0.0;
      d_[i] = (command_.cmd_flags & fri::cmd_flags::kJntDamp) ? command_.jnt_damping[u] : 0.0;
      stats_.max_torque = std::max(stats_.max_torque, std::abs(tau_add_[i]));
    }
  } else {
    tau_add_.setZero();
  }
}

void KrcEmulator::RecordSample() {
  KrcSample& s = trajectory_.emplace_back();
  s.time = time_;
  s.state = link_.state();
  s.commanded = commanded_;
  for (int i = 0; i < fri::kNumJoints; ++i) {
    const auto u = static_cast<std::size_t>(i);
    s.q[u] = q_[i];
    s.v[u] = v_[i];
    s.add_torque[u] = tau_add_[i];
  }
}

// The link's final state and counters into the stats.
void KrcEmulator::CollectLinkStats() {
  stats_.state = link_.state();
  stats_.quality = link_.quality();
  stats_.krl_status = link_.krl_status();
  stats_.monitor_reason = link_.monitor_reason();
  stats_.interface_stats = link_.stats();
  stats_.mirror_violations = link_.mirror_violations();
  stats_.foreign = socket_.stats().dropped_foreign;
}

void KrcEmulator::Run() {
  if (ran_) throw std::logic_error("KrcEmulator::Run: already ran (make a new emulator)");
  ran_ = true;
  const std::int64_t cycle_ns = static_cast<std::int64_t>(std::llround(cfg_.cycle * 1e9));
  link_.Open();
  start_ns_ = MonotonicNs();
  const std::int64_t end_ns = start_ns_ + static_cast<std::int64_t>(cfg_.duration * 1e9);
  std::int64_t deadline = start_ns_;
  const auto& f = cfg_.faults;
  while (!stop_.load(std::memory_order_relaxed) && MonotonicNs() < end_ns) {
    SleepUntil(deadline);
    time_ = static_cast<double>(step_) * cfg_.cycle;
    if (f.late_send > 0 && Draw(f.late_send_rate)) {
      SleepUntil(deadline + static_cast<std::int64_t>(std::llround(f.late_send * 1e9)));
    }
    const std::int64_t now = MonotonicNs();
    if (now - deadline > cycle_ns) {  // stalled: resynchronise, no burst of catch-up cycles
      ++stats_.overruns;
      deadline = now;
    }
    if (f.force_monitor_at >= 0 && !stats_.forced_monitor && time_ >= f.force_monitor_at) {
      link_.ForceMonitor(MonitorReason::kExternal);
      stats_.forced_monitor = true;
    }
    FillMeasurement();
    if (link_.WriteMeasurement(WallSeconds(now), m_)) {
      m_.intf.timestamp = static_cast<float>(time_);  // the KRC's own clock
      SendMeasurement(now);
    }
    const bool was_cmd = link_.state() == InterfaceState::kCommand;
    // A real KRC sends on time; this one, on a host without real time, sometimes wakes late.
    // Its lateness is not the PC's: the PC has at least 3/4 of a cycle from the actual send to
    // answer. The cycle after a late one then starts late by a quarter cycle less, so the
    // schedule catches up with the grid d_k instead of drifting from it.
    const std::int64_t next =
        std::max(deadline + cycle_ns, now + cycle_ns - cycle_ns / kLateSendCatchUp);
    if (next > deadline + cycle_ns) ++stats_.late_sends;
    ReceiveUntil(next);
    if (cfg_.answer_wait > 0 && !link_.answered() && link_.state() != InterfaceState::kOff) {
      ReceiveUntil(MonotonicNs() + static_cast<std::int64_t>(std::llround(cfg_.answer_wait * 1e9)),
                   /*until_answered=*/true);
    }
    link_.EndCycle();
    const bool cmd = link_.state() == InterfaceState::kCommand;
    if (!was_cmd && cmd) {
      ++stats_.cmd_entries;
      q_krl_ = q_;
    }
    if (cmd && cfg_.enforce_joint_limits) CheckJointLimits();
    TakeCommand();
    ++stats_.cycles;
    if (link_.state() == InterfaceState::kCommand) ++stats_.cycles_in_cmd;
    if (cfg_.record && trajectory_.size() < trajectory_.capacity()) RecordSample();
    Integrate();
    ++step_;
    deadline += cycle_ns;
  }
  CollectLinkStats();
}

}  // namespace dac::hardware
