#include "dac/hardware/fri/fri_robot.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dac/systems/framework/context.h"
#include "dac/systems/framework/state.h"

namespace dac::hardware {

namespace internal {

/// The resource "fri_session": the FRI session of one context and the counters that live with it.
struct FriRobotSession {
  explicit FriRobotSession(const FriPcSessionConfig& config) : session(config) {}
  FriPcSession session;           ///< binds its socket when made; closes it when destroyed
  bool no_krc = false;            ///< latched: no first measurement within startup_timeout
  bool waited_for_start = false;  ///< the startup wait has happened
  std::uint64_t missed_cycles = 0;
  std::uint64_t superseded = 0;
  std::uint64_t sent = 0;
  std::uint64_t send_failures = 0;
  double max_wait = 0;
};

/// Per-context scratch: the model's workspaces and the send buffers. A copy (a new or a cloned
/// context) makes fresh workspaces for the same model instead of sharing them; assignment keeps
/// the target's own.
class FriRobotScratch {
 public:
  explicit FriRobotScratch(const multibody::RobotModel* model)
      : model_(model),
        ws_(std::make_unique<multibody::RobotWorkspace>(model->MakeWorkspace())),
        output_ws_(std::make_unique<multibody::RobotWorkspace>(model->MakeWorkspace())) {}
  FriRobotScratch(const FriRobotScratch& other) : FriRobotScratch(other.model_) {}
  FriRobotScratch& operator=(const FriRobotScratch& /*other*/) { return *this; }
  FriRobotScratch(FriRobotScratch&&) noexcept = default;
  FriRobotScratch& operator=(FriRobotScratch&&) noexcept = default;
  ~FriRobotScratch() = default;

  multibody::RobotWorkspace& ws() { return *ws_; }                ///< for the send (gravity)
  multibody::RobotWorkspace& output_ws() { return *output_ws_; }  ///< for the outputs' cache

 private:
  const multibody::RobotModel* model_;  ///< the block's (a context never outlives its system)
  std::unique_ptr<multibody::RobotWorkspace> ws_;
  std::unique_ptr<multibody::RobotWorkspace> output_ws_;

 public:
  Eigen::VectorXd torque = Eigen::VectorXd::Zero(fri::kNumJoints);
  Eigen::VectorXd gravity = Eigen::VectorXd::Zero(fri::kNumJoints);
};

}  // namespace internal

using internal::FriRobotScratch;
using internal::FriRobotSession;
using systems::Context;
using systems::DependencyTicket;

const char* ToString(FriRobotFault f) {
  switch (f) {
    case FriRobotFault::kNone:
      return "none";
    case FriRobotFault::kNoKrc:
      return "no measurement from the KRC within the startup timeout";
    case FriRobotFault::kTimeout:
      return ToString(FriFault::kTimeout);
    case FriRobotFault::kUnrequestedMonitor:
      return ToString(FriFault::kUnrequestedMonitor);
    case FriRobotFault::kNonFiniteTorque:
      return ToString(FriFault::kNonFiniteTorque);
  }
  return "unknown";
}

namespace {

FriRobotFault FromClient(FriFault f) {
  switch (f) {
    case FriFault::kNone:
      return FriRobotFault::kNone;
    case FriFault::kTimeout:
      return FriRobotFault::kTimeout;
    case FriFault::kUnrequestedMonitor:
      return FriRobotFault::kUnrequestedMonitor;
    case FriFault::kNonFiniteTorque:
      return FriRobotFault::kNonFiniteTorque;
  }
  return FriRobotFault::kNone;
}

void Fail(const std::string& what) { throw std::invalid_argument("FriRobot: " + what); }

template <class T, std::size_t N>
void CopyArray(const std::array<T, N>& a, Eigen::VectorXd* out) {
  for (std::size_t i = 0; i < N; ++i) (*out)[static_cast<Eigen::Index>(i)] = a[i];
}

}  // namespace

FriRobot::OutputPrerequisites FriRobot::RobotOutputPrerequisites() {
  // Everything follows the measurement (the abstract state): no direct feedthrough.
  const systems::Prerequisites xa{DependencyTicket::xa()};
  OutputPrerequisites p;
  p.state = p.positions = p.velocities = p.robot_state = xa;
  p.tool_position = {DependencyTicket::xa(), model_dynamics_ticket()};
  p.dynamics = {model_dynamics_ticket()};
  p.model_dynamics = xa;
  return p;
}

FriRobot::FriRobot(multibody::RobotModel model, const FriRobotConfig& config)
    : RobotSystem(fri::kNumJoints, RobotOutputPrerequisites()),
      model_(std::move(model)),
      cfg_(config),
      krc_mass_matrix_output_(
          DeclareVectorOutputPort("krc_mass_matrix", fri::kNumJoints * fri::kNumJoints,
                                  &FriRobot::CalcKrcMassMatrix, {DependencyTicket::xa()})),
      krc_gravity_output_(DeclareVectorOutputPort(
          "krc_gravity", fri::kNumJoints, &FriRobot::CalcKrcGravity, {DependencyTicket::xa()})),
      external_torque_output_(DeclareVectorOutputPort("external_torque", fri::kNumJoints,
                                                      &FriRobot::CalcExternalTorque,
                                                      {DependencyTicket::xa()})),
      interface_state_output_(DeclareAbstractOutputPort<FriInterfaceStatus>(
          "interface_state", FriInterfaceStatus{}, &FriRobot::CalcInterfaceState,
          {DependencyTicket::xa()})),
      quality_output_(DeclareAbstractOutputPort<fri::Quality>(
          "quality", fri::Quality::kInvalid, &FriRobot::CalcQuality, {DependencyTicket::xa()})),
      link_stats_output_(DeclareAbstractOutputPort<FriLinkStats>(
          "link_stats", FriLinkStats{}, &FriRobot::CalcLinkStats, {DependencyTicket::xa()})),
      gravity_compensated_output_(
          DeclareVectorOutputPort("gravity_compensated_by_robot", 1,
                                  [](const Context&, Eigen::VectorXd* out) { (*out)[0] = 1.0; },
                                  {DependencyTicket::nothing()})) {
  if (model_.num_joints() != fri::kNumJoints) {
    Fail("the model '" + model_.name() + "' has " + std::to_string(model_.num_joints()) +
         " joints; FRI 1.x drives 7");
  }
  if (!(cfg_.cycle >= 0.001 && cfg_.cycle <= 0.1)) {
    Fail("cycle " + std::to_string(cfg_.cycle) + " s is outside FRI's 0.001..0.1 s");
  }
  if (!(cfg_.receive_timeout >= 0) || !std::isfinite(cfg_.receive_timeout)) {
    Fail("receive_timeout " + std::to_string(cfg_.receive_timeout) + " s must be finite, >= 0");
  }
  if (!(cfg_.startup_timeout > 0) || !std::isfinite(cfg_.startup_timeout)) {
    Fail("startup_timeout " + std::to_string(cfg_.startup_timeout) + " s must be finite, > 0");
  }
  if (!(cfg_.velocity_filter > 0 && cfg_.velocity_filter <= 1)) {
    Fail("velocity_filter " + std::to_string(cfg_.velocity_filter) + " must be in (0, 1]");
  }
  if (!(cfg_.timeout_cycles >= 1) || !std::isfinite(cfg_.timeout_cycles)) {
    Fail("timeout_cycles " + std::to_string(cfg_.timeout_cycles) + " must be >= 1");
  }
  Eigen::VectorXd limit =
      cfg_.torque_limit.size() == 0 ? model_.effort_limits() : cfg_.torque_limit;
  if (limit.size() != fri::kNumJoints) {
    Fail("torque_limit has size " + std::to_string(limit.size()) + ", expected 7");
  }
  for (int i = 0; i < fri::kNumJoints; ++i) {
    if (!(limit[i] >= 0) || !std::isfinite(limit[i])) {
      Fail("torque_limit[" + std::to_string(i) + "] = " + std::to_string(limit[i]) +
           " must be finite and >= 0 (set it when the URDF has no effort limit)");
    }
    torque_limit_[static_cast<std::size_t>(i)] = limit[i];
  }
  const double wait =
      cfg_.receive_timeout > 0 ? cfg_.receive_timeout : cfg_.timeout_cycles * cfg_.cycle;
  receive_timeout_ = std::chrono::nanoseconds(static_cast<std::int64_t>(wait * 1e9));

  state_index_ = DeclareAbstractState(FriRobotMeasurement{});
  session_ = DeclareResource<FriRobotSession>("fri_session",
                                              [this](const Context&) { return OpenSession(); });
  scratch_ = DeclareScratch(FriRobotScratch(&model_));

  DeclarePeriodicUnrestrictedUpdateEvent(
      cfg_.cycle, 0.0,
      [this](const Context& context, systems::State* next) { Receive(context, next); });
  DeclarePeriodicPublishEvent(cfg_.cycle, 0.0, [this](const Context& context) { Send(context); });
}

const Context& FriRobot::MyContext(const Context& context) const {
  return &context.system() == this ? context : GetMyContextFromRoot(context);
}

const FriRobotMeasurement& FriRobot::GetMeasurement(const Context& context) const {
  return MyContext(context).get_abstract_state<FriRobotMeasurement>(state_index_);
}

FriPcSession& FriRobot::GetSession(const Context& context) const {
  return GetResource(MyContext(context), session_).session;
}

std::unique_ptr<FriRobotSession> FriRobot::OpenSession() const {
  FriPcSessionConfig sc;
  sc.bind = cfg_.bind;
  sc.krc = cfg_.krc;
  sc.accept_any_sender = cfg_.accept_any_sender;
  sc.client.cycle_time = cfg_.cycle;
  sc.client.timeout_cycles = cfg_.timeout_cycles;
  sc.client.request_command = cfg_.request_command;
  sc.client.torque_limit = torque_limit_;
  // Binds: a failure throws std::system_error "UdpSocket: bind <address>:<port>: <reason>", which
  // OpenResources wraps in a ResourceError naming this block.
  return std::make_unique<FriRobotSession>(sc);
}

void FriRobot::CalcModelDynamics(const Context& context, multibody::RobotDynamics* out) const {
  const FriRobotMeasurement& s = Measurement(context);
  auto& scratch = context.get_mutable_scratch<FriRobotScratch>(scratch_);
  model_.ComputeDynamics(scratch.output_ws(), s.q, s.v, *out);
}

void FriRobot::CalcState(const Context& context, Eigen::VectorXd* out) const {
  const FriRobotMeasurement& s = Measurement(context);
  out->head(fri::kNumJoints) = s.q;
  out->tail(fri::kNumJoints) = s.v;
}

void FriRobot::CalcPositions(const Context& context, Eigen::VectorXd* out) const {
  *out = Measurement(context).q;
}

void FriRobot::CalcVelocities(const Context& context, Eigen::VectorXd* out) const {
  *out = Measurement(context).v;
}

void FriRobot::CalcToolPosition(const Context& context, Eigen::VectorXd* out) const {
  if (cfg_.tool_position_from_krc) {
    const auto& f = Measurement(context).packet.data.msr_cart_pos;
    *out << f[3], f[7], f[11];
  } else {
    *out = EvalModelDynamics(context).tool_position;
  }
}

void FriRobot::CalcRobotState(const Context& context, multibody::RobotState* out) const {
  const FriRobotMeasurement& s = Measurement(context);
  out->q = s.q;
  out->v = s.v;
}

void FriRobot::CalcDynamics(const Context& context, multibody::RobotDynamics* out) const {
  *out = EvalModelDynamics(context);
  if (cfg_.gravity == GravityHandling::kKrcCompensates) out->gravity.setZero();
}

void FriRobot::CalcKrcMassMatrix(const Context& context, Eigen::VectorXd* out) const {
  CopyArray(Measurement(context).packet.data.mass_matrix, out);
}

void FriRobot::CalcKrcGravity(const Context& context, Eigen::VectorXd* out) const {
  CopyArray(Measurement(context).packet.data.gravity, out);
}

void FriRobot::CalcExternalTorque(const Context& context, Eigen::VectorXd* out) const {
  CopyArray(Measurement(context).packet.data.est_ext_jnt_trq, out);
}

void FriRobot::CalcInterfaceState(const Context& context, FriInterfaceStatus* out) const {
  *out = Measurement(context).status;
}

void FriRobot::CalcQuality(const Context& context, fri::Quality* out) const {
  const FriRobotMeasurement& s = Measurement(context);
  *out = s.valid ? s.packet.intf.quality : fri::Quality::kInvalid;
}

void FriRobot::CalcLinkStats(const Context& context, FriLinkStats* out) const {
  *out = Measurement(context).stats;
}

void FriRobot::Receive(const Context& context, systems::State* next) const {
  using Clock = std::chrono::steady_clock;
  FriRobotSession& rt = GetResource(context, session_);
  FriPcSession& session = rt.session;
  auto& s = next->get_mutable_abstract_state<FriRobotMeasurement>(state_index_);

  const bool startup = !session.client().has_measurement() && !rt.waited_for_start;
  const auto bound =
      startup ? std::chrono::nanoseconds(static_cast<std::int64_t>(cfg_.startup_timeout * 1e9))
              : receive_timeout_;
  const auto start = Clock::now();
  const auto deadline = start + bound;
  bool got = false;
  for (;;) {
    const auto left = std::max<Clock::duration>(deadline - Clock::now(), Clock::duration::zero());
    const auto ev = session.Receive(std::chrono::duration_cast<std::chrono::nanoseconds>(left));
    if (ev == FriPcSession::Event::kMeasurement) {
      got = true;
      break;
    }
    if (ev == FriPcSession::Event::kTimeout || Clock::now() >= deadline) break;
  }
  // Answer only the newest: drain what queued up while we were busy (bounded, so a flood of
  // datagrams cannot hold the cycle).
  if (got) {
    for (int k = 0; k < 64; ++k) {
      const auto ev = session.Receive(std::chrono::nanoseconds(0));
      if (ev == FriPcSession::Event::kTimeout) break;
      if (ev == FriPcSession::Event::kMeasurement) ++rt.superseded;
    }
  }
  rt.max_wait = std::max(rt.max_wait, std::chrono::duration<double>(Clock::now() - start).count());
  if (startup) {
    rt.waited_for_start = true;
    if (!got) {
      rt.no_krc = true;
      session.client().RequestMonitor();  // latched: never request CMD on this session
    }
  }

  s.status.fresh = got;
  if (got) {
    const fri::MeasurementPacket& m = session.client().last_measurement();
    Eigen::Matrix<double, fri::kNumJoints, 1> q;
    for (int i = 0; i < fri::kNumJoints; ++i)
      q[i] = m.data.msr_jnt_pos[static_cast<std::size_t>(i)];
    if (s.valid) {
      const int d =
          static_cast<std::uint16_t>(m.header.send_seq_count - s.packet.header.send_seq_count);
      const double t_msr =
          m.intf.desired_msr_sample_time > 0 ? m.intf.desired_msr_sample_time : cfg_.cycle;
      const double nominal = std::max(1, d) * t_msr;
      const double dt_ts = static_cast<double>(m.intf.timestamp) - s.packet.intf.timestamp;
      const double dt = (dt_ts >= 0.5 * nominal && dt_ts <= 2.0 * nominal) ? dt_ts : nominal;
      const double a = cfg_.velocity_filter;
      s.v = a * (q - s.q) / dt + (1.0 - a) * s.v;
      s.sample_time = dt;
    } else {
      s.v.setZero();  // the first measurement
      s.sample_time = 0;
    }
    s.q = q;
    s.packet = m;
    s.valid = true;
  } else {
    ++rt.missed_cycles;
  }
  FillStatus(rt, s);
}

void FriRobot::FillStatus(const FriRobotSession& rt, FriRobotMeasurement& s) const {
  const FriPcSession& session = rt.session;
  const FriClient& client = session.client();
  FriInterfaceStatus& st = s.status;
  st.krc_state = s.valid ? s.packet.intf.state : fri::InterfaceState::kOff;
  st.phase = client.phase();
  st.fault = rt.no_krc ? FriRobotFault::kNoKrc : FromClient(client.fault());
  if (rt.no_krc) st.phase = FriClient::Phase::kFault;
  st.commanding = client.commanding() && !rt.no_krc;
  st.krl_status = s.packet.krl.int_data[kKrlStatusIndex];
  st.krc_time = s.packet.intf.timestamp;
  st.sequence = s.packet.header.send_seq_count;

  FillLinkStats(rt, s.packet, &s.stats);
}

void FriRobot::FillLinkStats(const FriRobotSession& rt, const fri::MeasurementPacket& newest,
                             FriLinkStats* out) const {
  const FriPcSession& session = rt.session;
  const FriClient& client = session.client();
  FriLinkStats& ls = *out;
  const auto& ks = newest.intf.stats;
  ls.answer_rate = ks.answer_rate;
  ls.latency = ks.latency;
  ls.jitter = ks.jitter;
  ls.miss_rate = ks.miss_rate;
  ls.miss_counter = ks.miss_counter;
  const SequenceTracker& seq = client.measurement_sequence();
  ls.measurements = seq.accepted();
  ls.gaps = seq.missing();
  ls.duplicates = seq.duplicates();
  ls.reordered = seq.reordered();
  ls.missed_cycles = rt.missed_cycles;
  ls.superseded = rt.superseded;
  for (int c = 0; c < 5; ++c) {
    ls.rejected[static_cast<std::size_t>(c)] =
        session.rejected(static_cast<fri::DecodeErrorCode>(c));
  }
  ls.foreign = session.socket().stats().dropped_foreign;
  ls.locked = session.locked_peer().has_value();
  ls.peer = session.locked_peer().value_or(Endpoint{});
  ls.commands_sent = rt.sent;
  ls.send_failures = rt.send_failures;
  ls.clamped = client.clamped_torques();
  ls.max_wait = rt.max_wait;
}

FriLinkStats FriRobot::CurrentLinkStats(const Context& context) const {
  const Context& mine = MyContext(context);
  FriLinkStats ls;
  FillLinkStats(GetResource(mine, session_), GetMeasurement(mine).packet, &ls);
  return ls;
}

void FriRobot::Send(const Context& context) const {
  FriRobotSession& rt = GetResource(context, session_);
  const auto& s = context.get_abstract_state<FriRobotMeasurement>(state_index_);
  if (!s.status.fresh) return;  // one answer per measurement
  FriRobotScratch& scratch = context.get_mutable_scratch<FriRobotScratch>(scratch_);
  scratch.torque = get_torque_input_port().Eval(context);
  if (cfg_.gravity == GravityHandling::kSubtractFromCommand) {
    model_.Gravity(scratch.ws(), s.q, scratch.gravity);
    scratch.torque -= scratch.gravity;
  }
  std::array<double, fri::kNumJoints> tau{};
  for (int i = 0; i < fri::kNumJoints; ++i) tau[static_cast<std::size_t>(i)] = scratch.torque[i];
  if (rt.session.Answer(tau)) {
    ++rt.sent;
  } else {
    ++rt.send_failures;
  }
}

}  // namespace dac::hardware
