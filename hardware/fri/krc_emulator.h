#pragma once
/// KrcEmulator — an emulated KUKA KRC2lr with an LWR 4+ on a real UDP socket: the robot's
/// dynamics (a dac::multibody::RobotModel), the KRC's FRI interface (KrcLink, the KRL handshake
/// of krl_handshake.h) and fault injection, run in real time at the FRI cycle.
///
/// It is not a diagram and has no event semantics of its own: it stands for the robot's own
/// controller on the far side of the wire, so it keeps a plain clock loop (below) with a fixed
/// RK4 step, and dac's drivers (Simulator, RealtimeExecutor) never run it. Diagrams talk to it
/// only through FriRobot, over UDP, as they would to the real KRC.
///
/// One cycle k (physics time t_k = k·cycle; wall deadlines d_k by clock_nanosleep on
/// CLOCK_MONOTONIC with absolute times):
///   1. sleep until d_k; a deadline missed by more than one cycle (the host stalled) is counted
///      as an overrun and the schedule resynchronises to now instead of bursting catch-up cycles;
///   2. fill the measurement from the robot state at t_k: msrJntPos, msrJntTrq (the applied
///      torque), cmdJntPos (+ FriOffset: their sum is the jntPos the PC must mirror), massMatrix,
///      gravity, jacobian (rows X, Y, Z, RZ, RY, RX of the tool point), msrCartPos (tool frame),
///      estExtJntTrq (0: nothing touches the emulated robot), robot.power/temperature;
///      KrcLink writes header, KRL status and intf (intf.timestamp is set to t_k, the KRC's clock);
///      encode and send it to the PC, through the fault injector;
///   3. until d_{k+1}, or 3/4 of a cycle after the actual send if that is later (a real KRC
///      sends on time; this host may wake late, and its lateness must not cost the PC its
///      answer: a late send is counted, and the next cycle starts late by a quarter cycle less,
///      back onto the grid d_k): every wait bounded by that deadline (or the release time of a
///      delayed packet), decode each command (rejected ones counted per DecodeErrorCode),
///      KrcLink::OnCommand;
///      With answer_wait > 0 (lockstep, for tests) an unanswered cycle then waits up to
///      answer_wait s more, until the answer arrives;
///   4. KrcLink::EndCycle (quality, handshake, MON ⇄ CMD); check limits (joint position and
///      velocity limits of the URDF → ForceMonitor(kLimitExceeded)); --force-mon-at;
///   5. integrate [t_k, t_{k+1}] with classical RK4 (substeps per cycle):
///        CMD with an accepted command (the newest; a missed cycle reuses it: extrapolation)
///          τ = k ⊙ (jntPos − q) − 2 d ⊙ √(k ⊙ diag A) ⊙ q̇ + addJntTrq + g(q)   (joint impedance;
///          the torque control of the paper has k = d = 0, so τ = addJntTrq + g(q))
///          A q̈ + b + g + D q̇ = τ   (RobotModel::ForwardDynamics; the KRC's g(q) cancels gravity)
///        MON, OFF, or CMD before the first command: the brakes / position control hold the
///          robot: q̇ = 0, q constant.
///
/// Fault injection on the measurements, from KRC time faults.start on (independent draws per
/// packet from one seeded mt19937_64):
///   drop_rate       the packet is not sent (the PC sees a sequence gap; the KRC a miss)
///   delay, delay_rate  the packet is sent `delay` s later (a delay beyond the cycle makes the
///                   answer late: KrcLink counts it, the quality falls)
///   duplicate_rate  sent twice
///   reorder_rate    held back and sent after the next cycle's packet
///   corrupt_rate    one field made invalid so that the PC's decoder must reject it, cycling
///                   through a NaN in msrJntPos, a wrong datagram id and an unknown interface
///                   state (FRI has no checksum: a random bit flip in a float cannot be detected,
///                   so the emulator corrupts what a receiver can and must check)
///   wrong_size_rate the datagram is 16 bytes short or 16 bytes long (alternating)
///   late_send, late_send_rate  the cycle's measurement leaves `late_send` s after its deadline,
///                   as when this host wakes late (step 3 gives the PC its answer window anyway)
///   force_monitor_at  once, at the first cycle with t ≥ this, the KRC drops CMD (or a pending
///                   start) to MON by itself (KrcLink::ForceMonitor; a no-op if it is idle in MON)
///
/// Run() returns after `duration` s of wall time or Stop() (from any thread, or a signal
/// handler: an atomic flag). Every wait is bounded by the next deadline. stats() and
/// trajectory() are meant to be read after Run() returns. Allocation-free inside Run() (the
/// trajectory buffer is reserved for duration / cycle samples; when full, recording stops).

#include <array>
#include <atomic>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "dac/hardware/fri/fri_packet.h"
#include "dac/hardware/fri/krc_link.h"
#include "dac/hardware/net/udp_socket.h"
#include "dac/systems/multibody/robot_model.h"

namespace dac::hardware {

struct KrcFaultInjection {
  double drop_rate = 0;
  double delay = 0;       ///< s
  double delay_rate = 1;  ///< fraction of packets delayed when delay > 0
  double duplicate_rate = 0;
  double reorder_rate = 0;
  double corrupt_rate = 0;
  double wrong_size_rate = 0;
  double late_send = 0;          ///< s past the deadline (0..cycle): a host that wakes late
  double late_send_rate = 0;     ///< fraction of cycles sent `late_send` late
  double force_monitor_at = -1;  ///< s of KRC time; < 0 never
  double start = 0;              ///< s of KRC time: the rates apply from then on
  std::uint64_t seed = 1;
};

struct KrcEmulatorConfig {
  Endpoint remote;                    ///< the PC's FRI port (required, port != 0)
  Endpoint bind = Endpoint::Any(0);   ///< the KRC's own address (port 0: ephemeral)
  double cycle = 0.001;               ///< s, 0.001..0.1 (friOpen)
  double duration = 10;               ///< s of wall time; Run() returns after it
  int substeps = 2;                   ///< RK4 steps per cycle, 1..100
  Eigen::VectorXd initial_positions;  ///< size 7, within the joint limits; empty = zero
  KrcLinkConfig link;                 ///< cycle_time is set from `cycle`
  KrcFaultInjection faults;
  bool enforce_joint_limits = true;  ///< URDF position/velocity limits force MON
  bool record = true;                ///< keep a KrcSample per cycle (trajectory())
  /// s: lockstep for tests. When > 0, a cycle whose measurement is not answered by the end of
  /// step 3 waits up to this long more for the answer (and ends as soon as it arrives), so that a
  /// stalled host never makes an answer late: runs are then the same, cycle for cycle, whatever
  /// the timing. A real KRC never waits (0, the default).
  double answer_wait = 0;
};

/// The robot at the start of one cycle.
struct KrcSample {
  double time = 0;  ///< t_k (s)
  fri::InterfaceState state = fri::InterfaceState::kOff;
  bool commanded = false;  ///< the physics of this cycle applied a PC command
  std::array<double, fri::kNumJoints> q{}, v{}, add_torque{};
};

struct KrcEmulatorStats {
  std::uint64_t cycles = 0;
  std::uint64_t cycles_in_cmd = 0;
  std::uint64_t cmd_entries = 0;          ///< MON → CMD transitions (friStart)
  std::uint64_t commanded_cycles = 0;     ///< physics cycles driven by a PC command
  std::uint64_t extrapolated_cycles = 0;  ///< of those, reusing an older command (a miss bridged)
  std::uint64_t overruns = 0;             ///< deadlines missed by more than a cycle (resync)
  std::uint64_t late_sends = 0;           ///< sent > 1/4 cycle late: answer window extended
  std::uint64_t commands_timely = 0, commands_late = 0, commands_duplicate = 0;
  std::array<std::uint64_t, 5> commands_rejected{};  ///< per fri::DecodeErrorCode
  std::uint64_t foreign = 0;
  std::uint64_t sent = 0, dropped = 0, delayed = 0, duplicated = 0, reordered = 0;
  std::uint64_t corrupted = 0, wrong_size = 0, delay_queue_full = 0;
  std::uint64_t limit_violations = 0;
  /// The first violation: joint (1-based, 0 if none), what was exceeded, its value and limit.
  struct LimitViolation {
    int joint = 0;
    bool velocity = false;  ///< |q̇| > velocity limit; else q outside [lower, upper]
    double value = 0, limit = 0;
    double time = 0;  ///< KRC time, s
  } first_limit_violation;
  bool forced_monitor = false;
  fri::InterfaceState state = fri::InterfaceState::kOff;
  fri::Quality quality = fri::Quality::kInvalid;
  KrlStatus krl_status = KrlStatus::kIdle;
  MonitorReason monitor_reason = MonitorReason::kNone;
  fri::InterfaceStatistics interface_stats{};
  std::uint64_t mirror_violations = 0;
  double max_torque = 0;  ///< max |addJntTrq| applied (N m)
};

class KrcEmulator {
 public:
  /// Binds the socket. Throws std::invalid_argument naming a bad option (or a model that is
  /// not 7-joint), std::system_error if the bind fails.
  KrcEmulator(multibody::RobotModel model, const KrcEmulatorConfig& config);
  ~KrcEmulator();
  KrcEmulator(const KrcEmulator&) = delete;
  KrcEmulator& operator=(const KrcEmulator&) = delete;

  Endpoint local() const { return socket_.local(); }
  const KrcEmulatorConfig& config() const { return cfg_; }

  /// Runs the cycles (blocking) until `duration` or Stop(). Once per object.
  void Run();
  /// Asks Run() to return after the current cycle. Async-signal-safe.
  void Stop() { stop_.store(true, std::memory_order_relaxed); }

  const KrcEmulatorStats& stats() const { return stats_; }
  const std::vector<KrcSample>& trajectory() const { return trajectory_; }
  const KrcLink& link() const { return link_; }
  const Eigen::VectorXd& positions() const { return q_; }
  const Eigen::VectorXd& velocities() const { return v_; }

 private:
  struct Pending {
    std::int64_t release_ns = 0;
    std::size_t size = 0;
    std::array<std::uint8_t, fri::kMeasurementPacketSize + 16> bytes{};
  };

  void FillMeasurement();
  void SendMeasurement(std::int64_t now_ns);
  void SendBytes(const std::uint8_t* data, std::size_t size);
  /// Takes commands until `deadline_ns` (or, with until_answered, until the cycle is answered).
  void ReceiveUntil(std::int64_t deadline_ns, bool until_answered = false);
  void FlushDelayed(std::int64_t now_ns);
  void ComputeTorque(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& tau);
  void Derivative(const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& qdd);
  void Integrate();
  // The steps of a Run cycle after the exchange, and of its end.
  void CheckJointLimits();
  void TakeCommand();
  void RecordSample();
  void CollectLinkStats();
  bool Draw(double p);
  double WallSeconds(std::int64_t now_ns) const;

  multibody::RobotModel model_;
  KrcEmulatorConfig cfg_;
  multibody::RobotWorkspace ws_;
  UdpSocket socket_;
  KrcLink link_;
  std::atomic<bool> stop_{false};
  bool ran_ = false;

  Eigen::VectorXd q_, v_, lower_, upper_, vmax_;
  Eigen::VectorXd q_krl_;  ///< cmdJntPos: the KRL program's position (held at friStart)
  // Applied this cycle.
  bool commanded_ = false;
  fri::CommandData command_{};
  Eigen::VectorXd tau_, tau_add_, k_, d_, gravity_, qdd_;
  Eigen::VectorXd rk_q_, rk_v_, k1q_, k1v_, k2q_, k2v_, k3q_, k3v_, k4q_, k4v_;
  Eigen::MatrixXd mass_, jac_;
  double time_ = 0;
  std::uint64_t step_ = 0;
  std::int64_t start_ns_ = 0;

  fri::MeasurementPacket m_{};
  std::array<std::uint8_t, fri::kMeasurementPacketSize> tx_{};
  std::array<std::uint8_t, 2048> rx_{};
  std::vector<Pending> delayed_;  ///< ring, capacity fixed at construction
  std::size_t delayed_head_ = 0, delayed_count_ = 0;
  bool have_held_ = false;
  Pending held_{};
  int corrupt_kind_ = 0;
  int wrong_size_kind_ = 0;
  std::uint64_t held_step_ = 0;
  std::mt19937_64 rng_;

  KrcEmulatorStats stats_;
  std::vector<KrcSample> trajectory_;
};

}  // namespace dac::hardware
