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

}  // namespace

FriRobot::FriRobot(multibody::RobotModel model, const FriRobotConfig& config)
    : model_(std::move(model)),
      cfg_(config),
      torque_input_(DeclareVectorInputPort("torque", fri::kNumJoints)) {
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

  DeclareVectorInputPort("tool_force", 3);  // ignored: see the header
  state_index_ = DeclareAbstractState(FriRobotMeasurement{});
  session_ = DeclareResource<FriRobotSession>("fri_session",
                                              [this](const Context&) { return OpenSession(); });
  scratch_ = DeclareScratch(FriRobotScratch(&model_));
  dynamics_cache_ = DeclareCacheEntry(
      "model_dynamics", multibody::RobotDynamics(fri::kNumJoints),
      [this](const Context& context, multibody::RobotDynamics* out) {
        const auto& s = context.get_abstract_state<FriRobotMeasurement>(state_index_);
        auto& scratch = context.get_mutable_scratch<FriRobotScratch>(scratch_);
        model_.ComputeDynamics(scratch.output_ws(), s.q, s.v, *out);
      },
      {DependencyTicket::xa()});

  const systems::Prerequisites xa{DependencyTicket::xa()};
  auto meas = [this](const Context& c) -> const FriRobotMeasurement& {
    return c.get_abstract_state<FriRobotMeasurement>(state_index_);
  };
  DeclareVectorOutputPort(
      "state", 2 * fri::kNumJoints,
      [meas](const Context& c, Eigen::VectorXd* out) {
        out->head(fri::kNumJoints) = meas(c).q;
        out->tail(fri::kNumJoints) = meas(c).v;
      },
      xa);
  DeclareVectorOutputPort(
      "q", fri::kNumJoints, [meas](const Context& c, Eigen::VectorXd* out) { *out = meas(c).q; },
      xa);
  DeclareVectorOutputPort(
      "v", fri::kNumJoints, [meas](const Context& c, Eigen::VectorXd* out) { *out = meas(c).v; },
      xa);
  DeclareVectorOutputPort("tool_position", 3,
                          [this, meas](const Context& c, Eigen::VectorXd* out) {
                            if (cfg_.tool_position_from_krc) {
                              const auto& f = meas(c).packet.data.msr_cart_pos;
                              *out << f[3], f[7], f[11];
                            } else {
                              *out = ModelDynamics(c).tool_position;
                            }
                          },
                          {DependencyTicket::xa(), DependencyTicket::cache_entry(dynamics_cache_)});
  DeclareAbstractOutputPort<multibody::RobotState>(
      "robot_state",
      multibody::RobotState{Eigen::VectorXd::Zero(fri::kNumJoints),
                            Eigen::VectorXd::Zero(fri::kNumJoints)},
      [meas](const Context& c, multibody::RobotState* out) {
        out->q = meas(c).q;
        out->v = meas(c).v;
      },
      xa);
  DeclareAbstractOutputPort<multibody::RobotDynamics>(
      "dynamics", multibody::RobotDynamics(fri::kNumJoints),
      [this](const Context& c, multibody::RobotDynamics* out) {
        *out = ModelDynamics(c);
        if (cfg_.gravity == GravityHandling::kKrcCompensates) out->gravity.setZero();
      },
      {DependencyTicket::cache_entry(dynamics_cache_)});
  DeclareVectorOutputPort(
      "krc_mass_matrix", fri::kNumJoints * fri::kNumJoints,
      [meas](const Context& c, Eigen::VectorXd* out) {
        const auto& a = meas(c).packet.data.mass_matrix;
        for (std::size_t i = 0; i < a.size(); ++i) (*out)[static_cast<Eigen::Index>(i)] = a[i];
      },
      xa);
  DeclareVectorOutputPort(
      "krc_gravity", fri::kNumJoints,
      [meas](const Context& c, Eigen::VectorXd* out) {
        const auto& a = meas(c).packet.data.gravity;
        for (std::size_t i = 0; i < a.size(); ++i) (*out)[static_cast<Eigen::Index>(i)] = a[i];
      },
      xa);
  DeclareVectorOutputPort(
      "external_torque", fri::kNumJoints,
      [meas](const Context& c, Eigen::VectorXd* out) {
        const auto& a = meas(c).packet.data.est_ext_jnt_trq;
        for (std::size_t i = 0; i < a.size(); ++i) (*out)[static_cast<Eigen::Index>(i)] = a[i];
      },
      xa);
  DeclareAbstractOutputPort<FriInterfaceStatus>(
      "interface_state", FriInterfaceStatus{},
      [meas](const Context& c, FriInterfaceStatus* out) { *out = meas(c).status; }, xa);
  DeclareAbstractOutputPort<fri::Quality>(
      "quality", fri::Quality::kInvalid,
      [meas](const Context& c, fri::Quality* out) {
        *out = meas(c).valid ? meas(c).packet.intf.quality : fri::Quality::kInvalid;
      },
      xa);
  DeclareAbstractOutputPort<FriLinkStats>(
      "link_stats", FriLinkStats{},
      [meas](const Context& c, FriLinkStats* out) { *out = meas(c).stats; }, xa);
  DeclareVectorOutputPort("gravity_compensated_by_robot", 1,
                          [](const Context&, Eigen::VectorXd* out) { (*out)[0] = 1.0; },
                          {DependencyTicket::nothing()});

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
  sc.client.cycle_time = cfg_.cycle;
  sc.client.timeout_cycles = cfg_.timeout_cycles;
  sc.client.request_command = cfg_.request_command;
  sc.client.torque_limit = torque_limit_;
  // Binds: a failure throws std::system_error "UdpSocket: bind <address>:<port>: <reason>", which
  // OpenResources wraps in a ResourceError naming this block.
  return std::make_unique<FriRobotSession>(sc);
}

const multibody::RobotDynamics& FriRobot::ModelDynamics(const Context& context) const {
  return EvalCache<multibody::RobotDynamics>(context, dynamics_cache_);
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

  FriLinkStats& ls = s.stats;
  const auto& ks = s.packet.intf.stats;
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
  ls.commands_sent = rt.sent;
  ls.send_failures = rt.send_failures;
  ls.clamped = client.clamped_torques();
  ls.max_wait = rt.max_wait;
}

void FriRobot::Send(const Context& context) const {
  FriRobotSession& rt = GetResource(context, session_);
  const auto& s = context.get_abstract_state<FriRobotMeasurement>(state_index_);
  if (!s.status.fresh) return;  // one answer per measurement
  FriRobotScratch& scratch = context.get_mutable_scratch<FriRobotScratch>(scratch_);
  scratch.torque = torque_input_.Eval(context);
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
