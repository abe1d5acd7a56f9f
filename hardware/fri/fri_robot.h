#pragma once
/// FriRobot — the real KUKA LWR 4+ behind FRI 1.x as a block: a multibody::RobotSystem, with the
/// ports of the simulated dac::multibody::MultibodyPlant, so a diagram swaps one for the other.
/// Torque control as in the paper (§III.D, "axis-specific impedance with stiffness and damping
/// zero"): the torque input goes to the KRC as addJntTrq (FriClient builds the command).
///
///   inputs   "torque"       vector[7]  joint torques Γ (N m), sent as addJntTrq
///            "tool_force"   vector[3]  IGNORED on the real robot (the operator's hand pushes
///                                      the robot itself); present only so diagrams swap. The
///                                      Simulator needs a value on every input: fix it to 0.
///   outputs  RobotSystem's, in its order:
///            "state"          vector[14]  (q, q̇): measured msrJntPos, estimated q̇
///            "q"              vector[7]   msrJntPos (rad)
///            "v"              vector[7]   q̇ estimate (rad/s), see below
///            "tool_position"  vector[3]   tool point from the model's forward kinematics at
///                                         the measured q (default), or msrCartPos' translation
///            "robot_state"    RobotState {q, v}
///            "dynamics"       RobotDynamics from the RobotModel at (q, q̇) (eq. 12), gravity
///                             per FriRobotConfig::gravity (below)
///            then FriRobot's own:
///            "krc_mass_matrix"  vector[49]  the KRC's massMatrix, row-major
///            "krc_gravity"      vector[7]   the KRC's gravity torques (it applies them itself)
///            "external_torque"  vector[7]   estExtJntTrq (N m)
///            "interface_state"  FriInterfaceStatus (KRC state, client phase, latched fault)
///            "quality"          fri::Quality of the newest measurement (kInvalid before one)
///            "link_stats"       FriLinkStats: the KRC's answer rate, latency, jitter, miss rate
///                               and the PC side's counters (gaps, stale, rejected, timeouts)
///            "gravity_compensated_by_robot"  vector[1] = 1: the KRC adds g(q) itself
///   state    one abstract state FriRobotMeasurement (the newest measurement, q, q̇ estimate,
///            status); no continuous state. Every output depends on it only (no feedthrough);
///            "tool_position" and "dynamics" through the cache entry "model_dynamics" (the
///            model's dynamics at the measured state, RobotSystem's shared entry).
///
/// Gravity. The KRC compensates gravity itself (τ_motor = addJntTrq + g_KRC(q) in joint-impedance
/// mode with zero stiffness and damping). A controller written for the simulated plant adds g(q)
/// (eq. 12: Γ = … + g). On the real robot it must not add it again, so with
///   GravityHandling::kKrcCompensates (default)  dynamics.gravity is ZERO and the torque input is
///       sent unchanged: the same controller (Γ = … + dynamics.gravity) is right on both.
///   GravityHandling::kSubtractFromCommand       dynamics.gravity is the model's g(q), as for the
///       plant, and FriRobot subtracts that same g(q) (at the measured q) from the torque input
///       before sending. Use it for controllers that need g for something else.
/// Either way the real robot receives Γ − g. "gravity_compensated_by_robot" (= 1; a simulated
/// plant has no such output) and gravity_compensated_by_robot() say so to code that must know.
///
/// One FRI cycle at t_k = k·cycle (periodic events, both at offset 0, so the Simulator runs them
/// at the same time in the order unrestricted → discrete → publish):
///   1. unrestricted update "receive": waits (bounded, FriPcSession::Receive) for the next
///      measurement, drains the socket to the newest one (older ones are counted as superseded),
///      stores it in the state with the q̇ estimate and the status.
///   2. publish "send": evaluates "torque" (the diagram computes it from the new state) and
///      answers that measurement once (FriPcSession::Answer → FriClient::BuildCommand).
/// There is no continuous state, so the Simulator jumps from event to event and the blocking
/// receive paces the whole diagram to the KRC's clock: simulated time is cycles × cycle, not the
/// wall clock (set no target_realtime_rate).
///
/// q̇ estimate: v_k = α (q_k − q_{k−1}) / Δt + (1 − α) v_{k−1} (α = velocity_filter; α = 1 is the
/// plain finite difference), Δt = the measured sample time: the difference of the KRC timestamps
/// if it lies within [0.5, 2] × d × T_msr, else d × T_msr, where d is the sequence distance of the
/// two measurements (a lost packet doubles Δt) and T_msr the KRC's desiredMsrSampleTime. v = 0
/// until two measurements arrived.
///
/// What happens when the link misbehaves:
///   late measurement     a measurement arriving after the cycle's wait bound (receive_timeout)
///                        is taken by the next cycle; the cycle without one is counted
///                        (missed_cycles), outputs hold the last measurement, nothing is sent
///                        (one answer per measurement). Queued measurements (the PC fell behind)
///                        are drained: only the newest is answered (superseded counted). The KRC
///                        counts answers that miss its cycle as late / misses (link_stats).
///   missed measurements  after timeout_cycles × T without one FriClient latches kTimeout: every
///                        later answer is the safe state (addJntTrq 0, request withdrawn).
///   no KRC at all        no first measurement within startup_timeout → fault kNoKrc (latched,
///                        the request is withdrawn); later cycles wait receive_timeout each.
///   NaN / Inf torque     refused: that command and all later ones are the safe state (fault
///                        kNonFiniteTorque; shows in the status from the next cycle).
///   |torque| > limit     clamped per joint to torque_limit (counted in link_stats.clamped).
///   CMD → MON unasked    fault kUnrequestedMonitor, latched: the request is withdrawn and the
///                        block never re-enters CMD by itself (there is no reset in the block).
///   wrong size / id /    dropped with the decoder's reason (FriPcSession::last_error()),
///   content              counted per DecodeErrorCode in link_stats.rejected.
///   foreign sender       FriRobot answers one KRC: config.krc's address (and port, if not 0),
///                        locked to the address and port of the first datagram that passes the
///                        codec's checks; every other sender's datagrams are dropped before
///                        decoding and counted (link_stats.foreign; link_stats.peer says who it
///                        is locked to). config.accept_any_sender (explicit) decodes them all.
///   duplicate/reordered  ignored (not answered), counted.
/// A fault never throws: the outputs keep the last measurement and the status says why. Stop the
/// Simulator with a monitor that watches "interface_state" if the diagram must end on a fault.
///
/// Lifecycle of the FRI session. The session (UDP socket, FriClient) and the counters that live
/// with it (missed cycles, superseded measurements, commands sent and failed, the longest wait, the
/// startup wait and its kNoKrc verdict) are one resource of the context, "fri_session" (see
/// LeafSystem::DeclareResource). It is opened — the socket bound to config.bind — by
/// System::OpenResources(context), which Simulator::Initialize and RealtimeExecutor::Initialize
/// call before the initialization events, so a port in use fails before the first cycle with
/// systems::ResourceError "FriRobot '<name>': could not open resource 'fri_session': UdpSocket:
/// bind <address>:<port>: <errno text>" (the std::system_error nested). It is closed (the socket
/// released, the port free again) by System::CloseResources(context) or when the context is
/// destroyed. Nothing opens it implicitly: GetSession and the cycle's events on a context whose
/// session is not open throw std::logic_error naming the block. A cloned context starts with the
/// session closed; OpenResources on the clone binds a socket of its own (a fixed port the original
/// still holds fails there, naming the block and the port) and its counters start from zero.
/// The model's workspaces and the torque buffers are per-context scratch values: a clone gets its
/// own. Written to allocate nothing after the first cycle (buffers keep their sizes; not yet
/// verified by counting operator new). One thread.

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "dac/hardware/fri/fri_client.h"
#include "dac/hardware/fri/fri_packet.h"
#include "dac/hardware/fri/fri_pc_session.h"
#include "dac/hardware/net/udp_socket.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_state.h"
#include "dac/systems/multibody/robot_system.h"

namespace dac::hardware {

enum class GravityHandling { kKrcCompensates, kSubtractFromCommand };

enum class FriRobotFault {
  kNone,
  kNoKrc,               ///< no first measurement within startup_timeout
  kTimeout,             ///< FriFault::kTimeout
  kUnrequestedMonitor,  ///< FriFault::kUnrequestedMonitor
  kNonFiniteTorque,     ///< FriFault::kNonFiniteTorque
};
const char* ToString(FriRobotFault f);

struct FriRobotConfig {
  Endpoint bind = Endpoint::Any(49938);  ///< the PC's FRI port (port 0: ephemeral)
  /// Accept measurements only from here (port 0: any port of that address until the first valid
  /// measurement locks it); nullopt: the first valid sender, locked from then on.
  std::optional<Endpoint> krc;
  /// Decode measurements from any sender (config.krc still filters), never locking to one: an
  /// intruder on the network can then feed the controller. Off unless set on purpose.
  bool accept_any_sender = false;
  double cycle = 0.001;  ///< s: the KRC's friOpen cycle, the events' period
  /// Bound (s) on each cycle's wait for a measurement; 0 = timeout_cycles × cycle.
  double receive_timeout = 0;
  /// FriClient latches kTimeout after this many cycles without a measurement.
  double timeout_cycles = 3;
  /// Bound (s) on the first cycle's wait for the KRC's first measurement (fault kNoKrc).
  double startup_timeout = 2.0;
  /// |addJntTrq| limits (N m, size 7); empty = the model's effort limits (URDF).
  Eigen::VectorXd torque_limit;
  /// Request CMD from the start (the KRL program starts at PERFECT quality).
  bool request_command = true;
  /// α in (0, 1] of the q̇ estimate's first-order filter; 1 = plain finite difference.
  double velocity_filter = 1.0;
  GravityHandling gravity = GravityHandling::kKrcCompensates;
  /// tool_position from msrCartPos (the KRC's kinematics) instead of the model's.
  bool tool_position_from_krc = false;
};

struct FriInterfaceStatus {
  fri::InterfaceState krc_state = fri::InterfaceState::kOff;  ///< of the newest measurement
  FriClient::Phase phase = FriClient::Phase::kWaitingForKrc;
  FriRobotFault fault = FriRobotFault::kNone;
  bool commanding = false;      ///< the torques sent now reach the robot (CMD, no fault)
  bool fresh = false;           ///< this cycle received a new measurement
  std::int32_t krl_status = 0;  ///< KrlStatus reported by the KRL program
  double krc_time = 0;          ///< intf.timestamp of the newest measurement (s)
  std::uint16_t sequence = 0;   ///< its sendSeqCount
};

struct FriLinkStats {
  // The KRC's view (intf.stats of the newest measurement).
  double answer_rate = 0, latency = 0, jitter = 0, miss_rate = 0;
  std::uint32_t miss_counter = 0;
  // The PC's view (counts since the session started).
  std::uint64_t measurements = 0;   ///< accepted measurements
  std::uint64_t missed_cycles = 0;  ///< cycles whose bounded wait ended without one
  std::uint64_t superseded = 0;     ///< accepted but replaced by a newer one in the same cycle
  std::uint64_t gaps = 0;           ///< measurements missing from the sequence (lost)
  std::uint64_t duplicates = 0, reordered = 0;  ///< stale measurements, ignored
  std::array<std::uint64_t, 5> rejected{};      ///< per fri::DecodeErrorCode
  std::uint64_t foreign = 0;  ///< datagrams from other senders, dropped before decoding
  bool locked = false;        ///< the session answers one KRC, `peer`, only
  Endpoint peer;              ///< the KRC it is locked to (when locked)
  std::uint64_t commands_sent = 0, send_failures = 0;
  std::uint64_t clamped = 0;  ///< joint torques clamped to the limit
  double max_wait = 0;        ///< s: longest wait for a measurement
  std::uint64_t rejected_total() const {
    std::uint64_t s = 0;
    for (auto r : rejected) s += r;
    return s;
  }
};

/// The block's abstract state.
struct FriRobotMeasurement {
  bool valid = false;  ///< a measurement has arrived
  fri::MeasurementPacket packet{};
  Eigen::VectorXd q = Eigen::VectorXd::Zero(fri::kNumJoints);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(fri::kNumJoints);
  double sample_time = 0;  ///< Δt of the newest q̇ estimate (s)
  FriInterfaceStatus status;
  FriLinkStats stats;
};

namespace internal {
struct FriRobotSession;
}

class FriRobot final : public multibody::RobotSystem {
 public:
  /// `model` must have 7 joints (the LWR). Throws std::invalid_argument naming the bad option.
  FriRobot(multibody::RobotModel model, const FriRobotConfig& config);

  const multibody::RobotModel& model() const { return model_; }
  const FriRobotConfig& config() const { return cfg_; }
  /// True: the KRC adds g(q) itself (see Gravity above).
  bool gravity_compensated_by_robot() const final { return true; }
  std::chrono::nanoseconds receive_timeout() const { return receive_timeout_; }

  // RobotSystem's ports (get_torque_input_port() … get_dynamics_output_port()), then these:
  const systems::OutputPortOf<Eigen::VectorXd>& get_krc_mass_matrix_output_port() const {
    return krc_mass_matrix_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_krc_gravity_output_port() const {
    return krc_gravity_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_external_torque_output_port() const {
    return external_torque_output_;
  }
  const systems::OutputPortOf<FriInterfaceStatus>& get_interface_state_output_port() const {
    return interface_state_output_;
  }
  const systems::OutputPortOf<fri::Quality>& get_quality_output_port() const {
    return quality_output_;
  }
  const systems::OutputPortOf<FriLinkStats>& get_link_stats_output_port() const {
    return link_stats_output_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_gravity_compensated_output_port() const {
    return gravity_compensated_output_;
  }

  // ---- context helpers: this block's context or a root context containing it ----
  /// The newest measurement and status. Its stats are the snapshot the cycle's receive took, so
  /// they lack that cycle's answer (commands_sent); CurrentLinkStats has them all.
  const FriRobotMeasurement& GetMeasurement(const systems::Context& context) const;
  /// The link statistics as they are now, read from the open session: every counter exact,
  /// including the answer the last cycle sent after its receive (what a run's summary reports).
  /// Throws std::logic_error as GetSession when the session is not open.
  FriLinkStats CurrentLinkStats(const systems::Context& context) const;
  /// The open session of `context` (use local() for the bound port). It never opens one: before a
  /// driver's Initialize (or System::OpenResources), or after CloseResources, it throws
  /// std::logic_error naming the block and the resource "fri_session".
  FriPcSession& GetSession(const systems::Context& context) const;

 private:
  void CalcState(const systems::Context& context, Eigen::VectorXd* out) const final;
  void CalcPositions(const systems::Context& context, Eigen::VectorXd* out) const final;
  void CalcVelocities(const systems::Context& context, Eigen::VectorXd* out) const final;
  void CalcToolPosition(const systems::Context& context, Eigen::VectorXd* out) const final;
  void CalcRobotState(const systems::Context& context, multibody::RobotState* out) const final;
  void CalcDynamics(const systems::Context& context, multibody::RobotDynamics* out) const final;
  void CalcModelDynamics(const systems::Context& context,
                         multibody::RobotDynamics* out) const final;
  void CalcKrcMassMatrix(const systems::Context& context, Eigen::VectorXd* out) const;
  void CalcKrcGravity(const systems::Context& context, Eigen::VectorXd* out) const;
  void CalcExternalTorque(const systems::Context& context, Eigen::VectorXd* out) const;
  void CalcInterfaceState(const systems::Context& context, FriInterfaceStatus* out) const;
  void CalcQuality(const systems::Context& context, fri::Quality* out) const;
  void CalcLinkStats(const systems::Context& context, FriLinkStats* out) const;
  /// What each of RobotSystem's outputs depends on.
  static OutputPrerequisites RobotOutputPrerequisites();

  const FriRobotMeasurement& Measurement(const systems::Context& context) const {
    return context.get_abstract_state<FriRobotMeasurement>(state_index_);
  }
  const systems::Context& MyContext(const systems::Context& context) const;
  std::unique_ptr<internal::FriRobotSession> OpenSession() const;
  void Receive(const systems::Context& context, systems::State* next) const;
  void Send(const systems::Context& context) const;
  void FillStatus(const internal::FriRobotSession& rt, FriRobotMeasurement& s) const;
  void FillLinkStats(const internal::FriRobotSession& rt, const fri::MeasurementPacket& newest,
                     FriLinkStats* out) const;

  multibody::RobotModel model_;
  FriRobotConfig cfg_;
  std::array<double, fri::kNumJoints> torque_limit_{};
  std::chrono::nanoseconds receive_timeout_{};
  int state_index_ = -1;
  systems::ResourceIndex<internal::FriRobotSession> session_;
  int scratch_ = -1;
  systems::OutputPortOf<Eigen::VectorXd> krc_mass_matrix_output_;
  systems::OutputPortOf<Eigen::VectorXd> krc_gravity_output_;
  systems::OutputPortOf<Eigen::VectorXd> external_torque_output_;
  systems::OutputPortOf<FriInterfaceStatus> interface_state_output_;
  systems::OutputPortOf<fri::Quality> quality_output_;
  systems::OutputPortOf<FriLinkStats> link_stats_output_;
  systems::OutputPortOf<Eigen::VectorXd> gravity_compensated_output_;
};

}  // namespace dac::hardware
