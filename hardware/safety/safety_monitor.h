#pragma once
/// SafetyMonitor — sits between the controller's torque and the robot's torque input and passes
/// the command on only while everything it watches is sound; otherwise it sends the damping hold
///
///   Γ_hold = clamp(−D q̇)          (D = config.damping, per joint; a non-finite q̇ᵢ gives 0)
///
/// which, with the KRC's own gravity compensation (FriRobot), brakes the arm and lets the
/// operator move it by hand. (A simulated MultibodyPlant has no gravity compensation: under the
/// hold it sinks slowly, braked.)
///
///   inputs   "torque"           vector[n]  the controller's command Γ (N m)
///            "q"                vector[n]  measured joint positions (rad)
///            "v"                vector[n]  joint velocities q̇ (rad/s)
///            "reset"            vector[1]  a rising edge through 0.5 clears a latched fault
///            "cloud_age"        vector[1]  s, MarkerReceiver's "age" (only with watch_cloud)
///            "interface_state"  FriInterfaceStatus  FriRobot's "interface_state" } only with
///            "quality"          fri::Quality        FriRobot's "quality"         } watch_fri
///   (the diagram builder rejects unconnected inputs, so optional inputs exist only when their
///   option is on, and the accessor of an absent one throws)
///   outputs  "safe_torque"        vector[n]  clamp(Γ) in kOk, Γ_hold otherwise (see below)
///            "mode"               vector[1]  0 kOk, 1 kSafeHold, 2 kFault (the latched state)
///            "freeze_constraint"  vector[1]  1 when the mode is not kOk or the cloud is stale
///                                            now: hold the last cloud (SafeHold freezes it)
///            "status"             SafetyStatus (mode, cause, since, the offending joint and
///                                 value, FRI arming, counters)
///            "transitions"        SafetyLog, the last kSafetyLogCapacity transitions
///   state    one abstract SafetyMonitorState (status, log, the reset input's last level),
///            changed only by the periodic unrestricted update (config.period, default 1 ms).
///
/// Modes and causes. Each update inspects the inputs (first match wins):
///   1 q or q̇ not finite                               → kFault    kNonFiniteMeasurement
///   2 Γ not finite                                    → kFault    kNonFiniteCommand
///   3 FRI (watch_fri, once armed, see below): FriInterfaceStatus::fault set
///        (kUnrequestedMonitor → kFriLeftCommand, any other → kFriFault); the KRC no longer in
///        CMD while the PC still requests it (phase kStarting/kCommanding) → kFriLeftCommand;
///        quality kInvalid or below config.min_quality (default OK) → kFriQuality
///                                                     → kFault
///   4 qᵢ within position_margin of (or beyond) a limit → kFault   kPositionLimit
///   5 |q̇ᵢ| > velocity_fraction × velocity limit        → kFault   kVelocityLimit
///   6 cloud age > max_cloud_age or NaN (watch_cloud)  → kSafeHold kStaleCloud
///   none of these                                     → kOk (kCloudFresh when leaving kSafeHold)
/// kFault is latched: nothing but a rising edge on "reset" leaves it (transition kFault → kOk,
/// cause kReset; the same update then inspects the inputs again, so a reset while a fault
/// condition persists re-enters kFault at once, logged again). kSafeHold is not latched: it
/// re-arms by itself (→ kOk, cause kCloudFresh) at the first update that sees a fresh cloud.
/// A reset in kOk or kSafeHold is counted and does nothing else.
/// Before the first marker frame the age is +inf, so the monitor starts in kSafeHold.
///
/// FRI arming (watch_fri): the FRI checks apply only after the monitor has seen
/// status.commanding (the torques reach the robot). The PC's own stop (phase kMonitor without a
/// fault) disarms them, and so does a reset; they re-arm at the next commanding.
///
/// Output timing. The torque output is a function of the state AND the present inputs: it is the
/// hold whenever the latched mode is not kOk OR the present inputs fail an inspection above, so a
/// NaN command, a limit or a stale cloud is never passed on, not even for the one period until
/// the next update latches it. (Direct feedthrough from every input to "safe_torque" — right
/// for a block downstream of the controller; FriRobot has no feedthrough, so no loop.) "mode",
/// "status" and "transitions" show the latched state only (no feedthrough); "freeze_constraint"
/// depends on the state and "cloud_age" only, so it may feed a cloud hold upstream of the
/// controller without an algebraic loop. In kOk, Γ is clamped per joint to ±effort_limit (the
/// update counts clamped joints in status.clamped). Every output is finite for any input.
///
/// Transitions. Every mode change is recorded once, with its time, cause, joint and value, in the
/// bounded log (the oldest entries are overwritten; log.total counts all). config.on_transition,
/// if set, is called once per new entry from a periodic publish event after the update (same
/// period), e.g. for the deploy executable to print it; entries overwritten before a publish (more
/// than kSafetyLogCapacity in one period: impossible, an update logs at most two) are skipped.
///
/// Errors (std::invalid_argument naming the option and joint): sizes ≠ n, effort limits not finite
/// and > 0, damping < 0 or not finite, lower + margin ≥ upper − margin, velocity limits ≤ 0,
/// margin < 0, velocity_fraction ∉ (0, 1], max_cloud_age ≤ 0, period ≤ 0.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "dac/hardware/fri/fri_packet.h"
#include "dac/hardware/fri/fri_robot.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_model.h"

namespace dac::hardware {

enum class SafetyMode { kOk = 0, kSafeHold = 1, kFault = 2 };

enum class SafetyCause {
  kNone,
  kStaleCloud,            ///< cloud older than max_cloud_age (or NaN age) → kSafeHold
  kCloudFresh,            ///< a fresh cloud again: kSafeHold → kOk
  kReset,                 ///< the reset input cleared a latched fault: kFault → kOk
  kNonFiniteCommand,      ///< NaN/Inf in the torque command
  kNonFiniteMeasurement,  ///< NaN/Inf in q or q̇
  kPositionLimit,         ///< q within the margin of a joint limit
  kVelocityLimit,         ///< |q̇| above velocity_fraction × the limit
  kFriFault,              ///< FriRobot latched a fault (timeout, no KRC, non-finite torque)
  kFriLeftCommand,        ///< the KRC left CMD without the PC asking (unrequested drop to MON)
  kFriQuality,            ///< FRI quality below min_quality while commanding
};
const char* ToString(SafetyMode m);
const char* ToString(SafetyCause c);
/// True for the causes that latch kFault.
bool IsLatching(SafetyCause c);

struct SafetyTransition {
  std::uint64_t index = 0;  ///< 0, 1, 2, … over the monitor's life
  double time = 0;          ///< context time of the update, s
  SafetyMode from = SafetyMode::kOk;
  SafetyMode to = SafetyMode::kOk;
  SafetyCause cause = SafetyCause::kNone;
  int joint = -1;                ///< the joint at fault (limits, non-finite), −1 otherwise
  double value = 0;              ///< the offending value (q, q̇, Γ, age, quality or fault code)
  std::string Describe() const;  ///< "t=1.234 s: ok -> fault (position limit, joint 3, 2.05)"
};

inline constexpr std::size_t kSafetyLogCapacity = 64;

/// The last kSafetyLogCapacity transitions (a ring; no allocation).
struct SafetyLog {
  std::array<SafetyTransition, kSafetyLogCapacity> ring{};
  std::uint64_t total = 0;  ///< transitions ever recorded
  std::size_t size() const {
    return total < kSafetyLogCapacity ? static_cast<std::size_t>(total) : kSafetyLogCapacity;
  }
  /// The k-th oldest retained entry, 0 ≤ k < size().
  const SafetyTransition& at(std::size_t k) const {
    return ring[static_cast<std::size_t>((total - size() + k) % kSafetyLogCapacity)];
  }
  const SafetyTransition& back() const { return at(size() - 1); }  ///< precondition size() > 0
  void Push(const SafetyTransition& t) {
    ring[static_cast<std::size_t>(total++ % kSafetyLogCapacity)] = t;
  }
};

struct SafetyStatus {
  SafetyMode mode = SafetyMode::kOk;
  SafetyCause cause = SafetyCause::kNone;  ///< of the last transition (why the mode is what it is)
  double since = 0;                        ///< time of the last transition, s
  int joint = -1;                          ///< of the last transition
  double value = 0;                        ///< of the last transition
  bool fri_armed = false;                  ///< the FRI checks apply (watch_fri)
  // Counters over the monitor's life.
  std::uint64_t updates = 0;
  std::uint64_t hold_updates = 0;         ///< updates that ended in kSafeHold
  std::uint64_t fault_updates = 0;        ///< updates that ended in kFault
  std::uint64_t clamped = 0;              ///< joint samples clamped in kOk (at updates)
  std::uint64_t non_finite_commands = 0;  ///< updates that saw a non-finite command
  std::uint64_t resets = 0;               ///< rising edges on the reset input
  std::uint64_t transitions = 0;
};

/// The block's abstract state.
struct SafetyMonitorState {
  SafetyStatus status;
  SafetyLog log;
  bool reset_high = false;  ///< the reset input's level at the last update
};

struct SafetyMonitorConfig {
  Eigen::VectorXd effort_limit;    ///< N m (size n, finite, > 0): the clamp
  Eigen::VectorXd position_lower;  ///< rad (size n; −inf = none)
  Eigen::VectorXd position_upper;  ///< rad (size n; +inf = none)
  Eigen::VectorXd velocity_limit;  ///< rad/s (size n, > 0; +inf = none)
  Eigen::VectorXd damping;         ///< D of the hold, N m s/rad (size n, ≥ 0)
  double position_margin = 0.05;   ///< rad inside each position limit
  double velocity_fraction = 0.9;  ///< of the velocity limit
  double max_cloud_age = 0.1;      ///< s
  double period = 0.001;           ///< s, of the update (and of the reporting publish)
  bool watch_cloud = true;         ///< declare "cloud_age" and hold on a stale cloud
  bool watch_fri = false;          ///< declare "interface_state" and "quality" (FriRobot)
  fri::Quality min_quality = fri::Quality::kOk;
  std::function<void(const SafetyTransition&)> on_transition;  ///< see the header

  /// Limits from the URDF (effort, position, velocity); damping = 0.1 s × effort limit.
  static SafetyMonitorConfig FromModel(const multibody::RobotModel& model);
};

class SafetyMonitor final : public systems::LeafSystem {
 public:
  explicit SafetyMonitor(SafetyMonitorConfig config);

  int num_joints() const { return n_; }
  const SafetyMonitorConfig& config() const { return cfg_; }

  const systems::InputPortOf<Eigen::VectorXd>& get_torque_input_port() const {
    return torque_input_;
  }
  const systems::InputPortOf<Eigen::VectorXd>& get_q_input_port() const { return q_input_; }
  const systems::InputPortOf<Eigen::VectorXd>& get_v_input_port() const { return v_input_; }
  const systems::InputPortOf<Eigen::VectorXd>& get_reset_input_port() const { return reset_input_; }
  /// Throw std::logic_error when the option that declares the port is off.
  const systems::InputPortOf<Eigen::VectorXd>& get_cloud_age_input_port() const;
  const systems::InputPortOf<FriInterfaceStatus>& get_interface_state_input_port() const;
  const systems::InputPortOf<fri::Quality>& get_quality_input_port() const;
  const systems::OutputPortOf<Eigen::VectorXd>& get_safe_torque_output_port() const {
    return safe_torque_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_mode_output_port() const {
    return mode_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_freeze_output_port() const {
    return freeze_output_;
  }
  const systems::OutputPortOf<SafetyStatus>& get_status_output_port() const {
    return status_output_;
  }
  const systems::OutputPortOf<SafetyLog>& get_transitions_output_port() const {
    return transitions_output_;
  }

  /// This block's state, from its context or a root context containing it.
  const SafetyMonitorState& GetState(const systems::Context& context) const;

  /// What the inspection of the present inputs finds (the first failing check, or kNone).
  struct Finding {
    SafetyCause cause = SafetyCause::kNone;
    int joint = -1;
    double value = 0;
  };
  Finding Inspect(const systems::Context& context) const;

 private:
  const systems::Context& MyContext(const systems::Context& context) const;
  Finding InspectWith(const systems::Context& context, bool fri_armed) const;
  bool FriArmedNow(const systems::Context& context, bool armed_before) const;
  void Update(const systems::Context& context, systems::State* next) const;
  void Report(const systems::Context& context) const;
  void CalcSafeTorque(const systems::Context& context, Eigen::VectorXd* out) const;
  void CalcMode(const systems::Context& context, Eigen::VectorXd* out) const;
  void CalcFreeze(const systems::Context& context, Eigen::VectorXd* out) const;
  void CalcStatus(const systems::Context& context, SafetyStatus* out) const;
  void CalcTransitions(const systems::Context& context, SafetyLog* out) const;
  const SafetyMonitorState& State(const systems::Context& context) const {
    return context.get_abstract_state<SafetyMonitorState>(state_index_);
  }
  bool CloudStale(const systems::Context& context) const;
  std::optional<systems::InputPortOf<Eigen::VectorXd>> DeclareCloudAgeInput();
  std::optional<systems::InputPortOf<FriInterfaceStatus>> DeclareInterfaceStateInput();
  std::optional<systems::InputPortOf<fri::Quality>> DeclareQualityInput();
  systems::Prerequisites FreezePrerequisites() const;

  SafetyMonitorConfig cfg_;
  int n_ = 0;
  systems::InputPortOf<Eigen::VectorXd> torque_input_;
  systems::InputPortOf<Eigen::VectorXd> q_input_;
  systems::InputPortOf<Eigen::VectorXd> v_input_;
  systems::InputPortOf<Eigen::VectorXd> reset_input_;
  std::optional<systems::InputPortOf<Eigen::VectorXd>> cloud_age_input_;           ///< watch_cloud
  std::optional<systems::InputPortOf<FriInterfaceStatus>> interface_state_input_;  ///< watch_fri
  std::optional<systems::InputPortOf<fri::Quality>> quality_input_;                ///< watch_fri
  systems::OutputPortOf<Eigen::VectorXd> safe_torque_output_;
  systems::OutputPortOf<Eigen::VectorXd> mode_output_;
  systems::OutputPortOf<Eigen::VectorXd> freeze_output_;
  systems::OutputPortOf<SafetyStatus> status_output_;
  systems::OutputPortOf<SafetyLog> transitions_output_;
  Eigen::VectorXd soft_lower_, soft_upper_, velocity_max_;
  int state_index_ = -1;
  int reported_scratch_ = -1;
};

}  // namespace dac::hardware
