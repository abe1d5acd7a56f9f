#include "dac/hardware/safety/safety_monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "dac/systems/framework/context.h"
#include "dac/systems/framework/state.h"

namespace dac::hardware {

using systems::Context;
using systems::DependencyTicket;

const char* ToString(SafetyMode m) {
  switch (m) {
    case SafetyMode::kOk:
      return "ok";
    case SafetyMode::kSafeHold:
      return "safe hold";
    case SafetyMode::kFault:
      return "fault";
  }
  return "unknown";
}

const char* ToString(SafetyCause c) {
  switch (c) {
    case SafetyCause::kNone:
      return "none";
    case SafetyCause::kStaleCloud:
      return "stale cloud";
    case SafetyCause::kCloudFresh:
      return "cloud fresh again";
    case SafetyCause::kReset:
      return "reset";
    case SafetyCause::kNonFiniteCommand:
      return "non-finite torque command";
    case SafetyCause::kNonFiniteMeasurement:
      return "non-finite joint measurement";
    case SafetyCause::kPositionLimit:
      return "position limit";
    case SafetyCause::kVelocityLimit:
      return "velocity limit";
    case SafetyCause::kFriFault:
      return "FRI fault";
    case SafetyCause::kFriLeftCommand:
      return "FRI left command mode unrequested";
    case SafetyCause::kFriQuality:
      return "FRI quality too low";
  }
  return "unknown";
}

bool IsLatching(SafetyCause c) {
  switch (c) {
    case SafetyCause::kNonFiniteCommand:
    case SafetyCause::kNonFiniteMeasurement:
    case SafetyCause::kPositionLimit:
    case SafetyCause::kVelocityLimit:
    case SafetyCause::kFriFault:
    case SafetyCause::kFriLeftCommand:
    case SafetyCause::kFriQuality:
      return true;
    default:
      return false;
  }
}

std::string SafetyTransition::Describe() const {
  char joint_text[32] = "";
  if (joint >= 0) std::snprintf(joint_text, sizeof joint_text, ", joint %d", joint);
  char buf[192];
  std::snprintf(buf, sizeof buf, "t=%.4f s: %s -> %s (%s%s, %g)", time, ToString(from),
                ToString(to), ToString(cause), joint_text, value);
  return buf;
}

SafetyMonitorConfig SafetyMonitorConfig::FromModel(const multibody::RobotModel& model) {
  SafetyMonitorConfig c;
  c.effort_limit = model.effort_limits();
  c.position_lower = model.position_lower_limits();
  c.position_upper = model.position_upper_limits();
  c.velocity_limit = model.velocity_limits();
  c.damping = 0.1 * c.effort_limit;
  return c;
}

namespace {

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("SafetyMonitor: " + what);
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void CheckSize(const Eigen::VectorXd& v, int n, const char* name) {
  if (v.size() != n) {
    Fail(std::string(name) + " has size " + std::to_string(v.size()) + ", expected " +
         std::to_string(n) + " (the size of effort_limit)");
  }
}

double ClampTo(double x, double limit) { return std::clamp(x, -limit, limit); }

int NumJoints(const SafetyMonitorConfig& config) {
  const int n = static_cast<int>(config.effort_limit.size());
  if (n < 1) Fail("effort_limit is empty: give one limit per joint");
  return n;
}

}  // namespace

SafetyMonitor::SafetyMonitor(SafetyMonitorConfig config)
    : cfg_(std::move(config)),
      n_(NumJoints(cfg_)),
      torque_input_(DeclareVectorInputPort("torque", n_)),
      q_input_(DeclareVectorInputPort("q", n_)),
      v_input_(DeclareVectorInputPort("v", n_)),
      reset_input_(DeclareVectorInputPort("reset", 1)),
      cloud_age_input_(DeclareCloudAgeInput()),
      interface_state_input_(DeclareInterfaceStateInput()),
      quality_input_(DeclareQualityInput()),
      safe_torque_output_(
          DeclareVectorOutputPort("safe_torque", n_, &SafetyMonitor::CalcSafeTorque,
                                  {DependencyTicket::xa(), DependencyTicket::all_inputs()})),
      mode_output_(
          DeclareVectorOutputPort("mode", 1, &SafetyMonitor::CalcMode, {DependencyTicket::xa()})),
      freeze_output_(DeclareVectorOutputPort("freeze_constraint", 1, &SafetyMonitor::CalcFreeze,
                                             FreezePrerequisites())),
      status_output_(DeclareAbstractOutputPort<SafetyStatus>(
          "status", SafetyStatus{}, &SafetyMonitor::CalcStatus, {DependencyTicket::xa()})),
      transitions_output_(DeclareAbstractOutputPort<SafetyLog>(
          "transitions", SafetyLog{}, &SafetyMonitor::CalcTransitions, {DependencyTicket::xa()})) {
  if (cfg_.position_lower.size() == 0) {
    cfg_.position_lower = Eigen::VectorXd::Constant(n_, -std::numeric_limits<double>::infinity());
  }
  if (cfg_.position_upper.size() == 0) {
    cfg_.position_upper = Eigen::VectorXd::Constant(n_, std::numeric_limits<double>::infinity());
  }
  if (cfg_.velocity_limit.size() == 0) {
    cfg_.velocity_limit = Eigen::VectorXd::Constant(n_, std::numeric_limits<double>::infinity());
  }
  if (cfg_.damping.size() == 0) cfg_.damping = 0.1 * cfg_.effort_limit;
  CheckSize(cfg_.position_lower, n_, "position_lower");
  CheckSize(cfg_.position_upper, n_, "position_upper");
  CheckSize(cfg_.velocity_limit, n_, "velocity_limit");
  CheckSize(cfg_.damping, n_, "damping");
  if (!(cfg_.position_margin >= 0) || !std::isfinite(cfg_.position_margin)) {
    Fail("position_margin " + Num(cfg_.position_margin) + " rad must be finite and >= 0");
  }
  if (!(cfg_.velocity_fraction > 0 && cfg_.velocity_fraction <= 1)) {
    Fail("velocity_fraction " + Num(cfg_.velocity_fraction) + " must be in (0, 1]");
  }
  if (!(cfg_.max_cloud_age > 0)) {
    Fail("max_cloud_age " + Num(cfg_.max_cloud_age) + " s must be > 0");
  }
  if (!(cfg_.period > 0) || !std::isfinite(cfg_.period)) {
    Fail("period " + Num(cfg_.period) + " s must be finite and > 0");
  }
  soft_lower_.resize(n_);
  soft_upper_.resize(n_);
  velocity_max_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    const std::string j = "[" + std::to_string(i) + "]";
    const double e = cfg_.effort_limit[i];
    if (!(e > 0) || !std::isfinite(e)) {
      Fail("effort_limit" + j + " = " + Num(e) +
           " N m must be finite and > 0 (set it when the URDF has no effort limit)");
    }
    const double d = cfg_.damping[i];
    if (!(d >= 0) || !std::isfinite(d))
      Fail("damping" + j + " = " + Num(d) + " must be finite, >= 0");
    const double lo = cfg_.position_lower[i], hi = cfg_.position_upper[i];
    if (std::isnan(lo) || std::isnan(hi) ||
        !(lo + cfg_.position_margin < hi - cfg_.position_margin)) {
      Fail("position limits" + j + " [" + Num(lo) + ", " + Num(hi) + "] leave no room inside the " +
           "margin " + Num(cfg_.position_margin) + " rad");
    }
    soft_lower_[i] = lo + cfg_.position_margin;
    soft_upper_[i] = hi - cfg_.position_margin;
    const double vl = cfg_.velocity_limit[i];
    if (!(vl > 0)) Fail("velocity_limit" + j + " = " + Num(vl) + " rad/s must be > 0 (or +inf)");
    velocity_max_[i] = cfg_.velocity_fraction * vl;
  }

  SafetyMonitorState initial;
  state_index_ = DeclareAbstractState(initial);
  reported_scratch_ = DeclareScratch<std::uint64_t>(0);

  DeclarePeriodicUnrestrictedUpdateEvent(
      cfg_.period, 0.0, [this](const Context& c, systems::State* next) { Update(c, next); });
  DeclarePeriodicPublishEvent(cfg_.period, 0.0, [this](const Context& c) { Report(c); });
}

std::optional<systems::InputPortOf<Eigen::VectorXd>> SafetyMonitor::DeclareCloudAgeInput() {
  if (!cfg_.watch_cloud) return std::nullopt;
  return DeclareVectorInputPort("cloud_age", 1);
}

std::optional<systems::InputPortOf<FriInterfaceStatus>>
SafetyMonitor::DeclareInterfaceStateInput() {
  if (!cfg_.watch_fri) return std::nullopt;
  return DeclareAbstractInputPort<FriInterfaceStatus>("interface_state", FriInterfaceStatus{});
}

std::optional<systems::InputPortOf<fri::Quality>> SafetyMonitor::DeclareQualityInput() {
  if (!cfg_.watch_fri) return std::nullopt;
  return DeclareAbstractInputPort<fri::Quality>("quality", fri::Quality::kInvalid);
}

// "freeze_constraint" follows the state and the cloud's age only (no feedthrough from the
// command), so it may feed a cloud hold upstream of the controller.
systems::Prerequisites SafetyMonitor::FreezePrerequisites() const {
  if (!cloud_age_input_) return {DependencyTicket::xa()};
  return {DependencyTicket::xa(), DependencyTicket::input(*cloud_age_input_)};
}

const systems::InputPortOf<Eigen::VectorXd>& SafetyMonitor::get_cloud_age_input_port() const {
  if (!cloud_age_input_) {
    throw std::logic_error("SafetyMonitor '" + get_name() +
                           "': no 'cloud_age' input (config.watch_cloud is off)");
  }
  return *cloud_age_input_;
}
const systems::InputPortOf<FriInterfaceStatus>& SafetyMonitor::get_interface_state_input_port()
    const {
  if (!interface_state_input_) {
    throw std::logic_error("SafetyMonitor '" + get_name() +
                           "': no 'interface_state' input (config.watch_fri is off)");
  }
  return *interface_state_input_;
}
const systems::InputPortOf<fri::Quality>& SafetyMonitor::get_quality_input_port() const {
  if (!quality_input_) {
    throw std::logic_error("SafetyMonitor '" + get_name() +
                           "': no 'quality' input (config.watch_fri is off)");
  }
  return *quality_input_;
}

const Context& SafetyMonitor::MyContext(const Context& context) const {
  return &context.system() == this ? context : GetMyContextFromRoot(context);
}

const SafetyMonitorState& SafetyMonitor::GetState(const Context& context) const {
  return MyContext(context).get_abstract_state<SafetyMonitorState>(state_index_);
}

bool SafetyMonitor::CloudStale(const Context& context) const {
  if (!cloud_age_input_) return false;
  const double age = cloud_age_input_->Eval(context)[0];
  return !(age <= cfg_.max_cloud_age);  // NaN is stale
}

bool SafetyMonitor::FriArmedNow(const Context& context, bool armed_before) const {
  if (!interface_state_input_) return false;
  const FriInterfaceStatus& st = interface_state_input_->Eval(context);
  if (st.phase == FriClient::Phase::kMonitor && st.fault == FriRobotFault::kNone) {
    return false;  // the PC withdrew its request: a requested stop
  }
  return armed_before || st.commanding;
}

SafetyMonitor::Finding SafetyMonitor::Inspect(const Context& context) const {
  const Context& c = MyContext(context);
  return InspectWith(c, c.get_abstract_state<SafetyMonitorState>(state_index_).status.fri_armed);
}

SafetyMonitor::Finding SafetyMonitor::InspectWith(const Context& context, bool fri_armed) const {
  const Eigen::VectorXd& tau = torque_input_.Eval(context);
  const Eigen::VectorXd& q = q_input_.Eval(context);
  const Eigen::VectorXd& v = v_input_.Eval(context);
  for (int i = 0; i < n_; ++i) {
    if (!std::isfinite(q[i])) return {SafetyCause::kNonFiniteMeasurement, i, q[i]};
    if (!std::isfinite(v[i])) return {SafetyCause::kNonFiniteMeasurement, i, v[i]};
  }
  for (int i = 0; i < n_; ++i) {
    if (!std::isfinite(tau[i])) return {SafetyCause::kNonFiniteCommand, i, tau[i]};
  }
  if (FriArmedNow(context, fri_armed)) {
    const FriInterfaceStatus& st = interface_state_input_->Eval(context);
    const fri::Quality quality = quality_input_->Eval(context);
    if (st.fault == FriRobotFault::kUnrequestedMonitor) {
      return {SafetyCause::kFriLeftCommand, -1, static_cast<double>(st.fault)};
    }
    if (st.fault != FriRobotFault::kNone) {
      return {SafetyCause::kFriFault, -1, static_cast<double>(st.fault)};
    }
    if (st.krc_state != fri::InterfaceState::kCommand) {
      return {SafetyCause::kFriLeftCommand, -1, static_cast<double>(st.krc_state)};
    }
    if (quality == fri::Quality::kInvalid ||
        static_cast<int>(quality) < static_cast<int>(cfg_.min_quality)) {
      return {SafetyCause::kFriQuality, -1, static_cast<double>(quality)};
    }
  }
  for (int i = 0; i < n_; ++i) {
    if (q[i] < soft_lower_[i] || q[i] > soft_upper_[i])
      return {SafetyCause::kPositionLimit, i, q[i]};
  }
  for (int i = 0; i < n_; ++i) {
    if (std::abs(v[i]) > velocity_max_[i]) return {SafetyCause::kVelocityLimit, i, v[i]};
  }
  if (CloudStale(context)) {
    return {SafetyCause::kStaleCloud, -1, cloud_age_input_->Eval(context)[0]};
  }
  return {};
}

void SafetyMonitor::CalcSafeTorque(const Context& context, Eigen::VectorXd* out) const {
  const auto& s = context.get_abstract_state<SafetyMonitorState>(state_index_);
  const bool hold = s.status.mode != SafetyMode::kOk ||
                    InspectWith(context, s.status.fri_armed).cause != SafetyCause::kNone;
  if (hold) {
    const Eigen::VectorXd& v = v_input_.Eval(context);
    for (int i = 0; i < n_; ++i) {
      (*out)[i] =
          std::isfinite(v[i]) ? ClampTo(-cfg_.damping[i] * v[i], cfg_.effort_limit[i]) : 0.0;
    }
  } else {
    const Eigen::VectorXd& tau = torque_input_.Eval(context);  // finite: inspected
    for (int i = 0; i < n_; ++i) (*out)[i] = ClampTo(tau[i], cfg_.effort_limit[i]);
  }
}

void SafetyMonitor::CalcMode(const Context& context, Eigen::VectorXd* out) const {
  (*out)[0] = static_cast<double>(static_cast<int>(State(context).status.mode));
}

void SafetyMonitor::CalcFreeze(const Context& context, Eigen::VectorXd* out) const {
  (*out)[0] = State(context).status.mode != SafetyMode::kOk || CloudStale(context) ? 1.0 : 0.0;
}

void SafetyMonitor::CalcStatus(const Context& context, SafetyStatus* out) const {
  *out = State(context).status;
}

void SafetyMonitor::CalcTransitions(const Context& context, SafetyLog* out) const {
  *out = State(context).log;
}

void SafetyMonitor::Update(const Context& context, systems::State* next) const {
  auto& s = next->get_mutable_abstract_state<SafetyMonitorState>(state_index_);
  SafetyStatus& st = s.status;
  const double t = context.get_time();
  ++st.updates;

  const auto log = [&](SafetyMode to, const Finding& f) {
    SafetyTransition tr;
    tr.index = s.log.total;
    tr.time = t;
    tr.from = st.mode;
    tr.to = to;
    tr.cause = f.cause;
    tr.joint = f.joint;
    tr.value = f.value;
    s.log.Push(tr);
    ++st.transitions;
    st.mode = to;
    st.cause = f.cause;
    st.since = t;
    st.joint = f.joint;
    st.value = f.value;
  };

  const double reset = reset_input_.Eval(context)[0];
  const bool reset_high = reset > 0.5;
  if (reset_high && !s.reset_high) {
    ++st.resets;
    if (st.mode == SafetyMode::kFault) {
      log(SafetyMode::kOk, {SafetyCause::kReset, -1, reset});
      st.fri_armed = false;
    }
  }
  s.reset_high = reset_high;

  const Finding f = InspectWith(context, st.fri_armed);
  st.fri_armed = FriArmedNow(context, st.fri_armed);
  if (f.cause == SafetyCause::kNonFiniteCommand) ++st.non_finite_commands;

  if (st.mode != SafetyMode::kFault) {
    if (IsLatching(f.cause)) {
      log(SafetyMode::kFault, f);
    } else if (f.cause == SafetyCause::kStaleCloud) {
      if (st.mode != SafetyMode::kSafeHold) log(SafetyMode::kSafeHold, f);
    } else if (st.mode == SafetyMode::kSafeHold) {
      const double age = cloud_age_input_ ? cloud_age_input_->Eval(context)[0] : 0.0;
      log(SafetyMode::kOk, {SafetyCause::kCloudFresh, -1, age});
    }
  }
  if (st.mode == SafetyMode::kOk) {
    const Eigen::VectorXd& tau = torque_input_.Eval(context);
    for (int i = 0; i < n_; ++i) st.clamped += std::abs(tau[i]) > cfg_.effort_limit[i] ? 1 : 0;
  } else if (st.mode == SafetyMode::kSafeHold) {
    ++st.hold_updates;
  } else {
    ++st.fault_updates;
  }
}

void SafetyMonitor::Report(const Context& context) const {
  auto& reported = context.get_mutable_scratch<std::uint64_t>(reported_scratch_);
  const SafetyLog& log = context.get_abstract_state<SafetyMonitorState>(state_index_).log;
  if (!cfg_.on_transition) {
    reported = log.total;
    return;
  }
  const std::uint64_t oldest = log.total - log.size();
  for (std::uint64_t k = std::max(reported, oldest); k < log.total; ++k) {
    cfg_.on_transition(log.at(static_cast<std::size_t>(k - oldest)));
  }
  reported = log.total;
}

}  // namespace dac::hardware
