#pragma once
/// KrcLink — the emulated KRC's FRI interface logic, without robot dynamics and without I/O.
///
/// It owns what the KRC's interface does with packets: the send/reflected sequence counters, the
/// interface state machine (OFF → MON on Open(); MON ⇄ CMD only through the KRL handshake of
/// krl_handshake.h), the link quality and the statistics written into each measurement.
///
/// One cycle, in this order (the emulator wraps it around its dynamics and a UdpSocket):
///
///   dynamics fills m.robot and m.data (cmdJntPos + cmdJntPosFriOffset is the mirror the PC must
///   send back in MON)
///   if (link.WriteMeasurement(now, m)) send Encode(m) to the PC       // header, krl status, intf
///   until the cycle deadline: decode each datagram, link.OnCommand(cmd, now)
///   link.EndCycle()                                                 // quality, handshake, state
///   dynamics integrates: in CMD with has_active_command(), apply active_command()
///     (τ = k(q_cmd − q_msr) − D(d) + τ_add); otherwise hold position
///
/// Quality: an integer counter in [0, quality_max], +quality_up for a cycle whose measurement was
/// answered in time (a command reflecting that measurement's sequence count before EndCycle),
/// −quality_down for a missed cycle. counter ≥ quality_perfect → PERFECT, ≥ quality_ok → OK,
/// ≥ quality_bad → BAD, else UNACCEPTABLE. The counter starts at 0 on Open().
///
/// CMD drops to MON (KrlStatus::kDropped, monitor_reason() says why) when the quality falls below
/// BAD, when a command exceeds max_add_jnt_trq, when cmdFlags change in CMD, or on ForceMonitor()
/// (limits detected by the dynamics). A single miss is bridged: active_command() stays the last
/// accepted command and cycles_since_command() counts the cycles since it arrived.
///
/// Statistics (intf.stats): answerRate = timely cycles / cycles over the last stats_window cycles,
/// missRate = 1 − answerRate, latency = exponential mean (gain 1/16) of send→answer time of timely
/// answers, jitter = exponential mean (gain 1/16) of |latency_k − latency_{k−1}| (RFC 3550 style),
/// missCounter = missed cycles since Open().
///
/// Time is passed in by the caller (seconds, any monotonic origin), so tests are deterministic.
/// Allocation-free after construction; not thread-safe.

#include <array>
#include <cstdint>

#include "dac/hardware/fri/fri_packet.h"
#include "dac/hardware/fri/krl_handshake.h"
#include "dac/hardware/fri/sequence_tracker.h"

namespace dac::hardware {

struct KrcLinkConfig {
  double cycle_time = 0.001;  ///< s, friOpen(ms); written as desiredMsr/CmdSampleTime
  int quality_max = 100;
  int quality_perfect = 90;
  int quality_ok = 60;
  int quality_bad = 30;
  int quality_up = 1;
  int quality_down = 5;
  int stats_window = 100;  ///< cycles, 1..1024
  /// |addJntTrq| limit per joint in CMD (Nm); exceeding it forces MON. LWR 4+ usual figures.
  fri::Joints max_add_jnt_trq = {176, 176, 100, 100, 100, 38, 38};
  float mirror_tolerance = 1e-4f;  ///< rad: |jntPos − (cmdJntPos + offset)| allowed in MON
  float safety_limits = 1.0f;      ///< written into intf.safetyLimits
};

enum class MonitorReason {
  kNone,           ///< not dropped
  kRequested,      ///< the PC cleared its request (friStop)
  kQualityTooLow,  ///< quality fell below BAD
  kLimitExceeded,  ///< a command exceeded max_add_jnt_trq, or ForceMonitor(kLimitExceeded)
  kFlagsChanged,   ///< cmdFlags changed while in CMD
  kExternal,       ///< ForceMonitor() from the emulator for another reason
};
const char* ToString(MonitorReason r);

class KrcLink {
 public:
  enum class CommandVerdict {
    kTimely,     ///< answers this cycle's measurement in time; taken
    kLate,       ///< reflects an older measurement, or a second answer this cycle; ignored
    kDuplicate,  ///< send count already seen, or older than the newest; ignored
    kNotOpen,    ///< interface OFF; ignored
  };

  /// Throws std::invalid_argument naming the bad parameter.
  explicit KrcLink(const KrcLinkConfig& config = {});

  void Open();   ///< friOpen: OFF → MON, counters and statistics reset, quality counter 0
  void Close();  ///< friClose: → OFF

  /// Writes header, the KRL status fields, robot.control and intf into `m` (the caller has filled
  /// m.robot and m.data) and opens a cycle; ends a still-open cycle first. Returns false when OFF
  /// (the KRC sends nothing then).
  bool WriteMeasurement(double now, fri::MeasurementPacket& m);
  /// Takes one decoded command packet.
  CommandVerdict OnCommand(const fri::CommandPacket& c, double now);
  /// Closes the cycle: miss accounting, quality, handshake and state transitions.
  void EndCycle();
  /// Drop CMD → MON (and cancel a pending start) for a reason found outside the link.
  void ForceMonitor(MonitorReason reason);

  fri::InterfaceState state() const { return state_; }
  fri::Quality quality() const { return quality_; }
  int quality_counter() const { return counter_; }
  KrlStatus krl_status() const { return krl_status_; }
  fri::ControlMode control_mode() const { return control_mode_; }
  MonitorReason monitor_reason() const { return monitor_reason_; }
  std::uint32_t locked_cmd_flags() const { return locked_flags_; }
  const fri::InterfaceStatistics& stats() const { return stats_; }

  /// True in CMD once a command was accepted since friStart.
  bool has_active_command() const { return has_active_; }
  /// True while a cycle is open and its measurement has been answered in time.
  bool answered() const { return cycle_open_ && answered_; }
  const fri::CommandData& active_command() const { return active_; }
  int cycles_since_command() const { return cycles_since_command_; }

  std::uint64_t cycles() const { return cycles_; }
  std::uint64_t late_commands() const { return late_; }
  std::uint64_t mirror_violations() const { return mirror_violations_; }
  const SequenceTracker& command_sequence() const { return cmd_seq_; }
  std::uint16_t next_send_seq() const { return send_seq_; }

 private:
  void UpdateQuality(bool answered);
  void Drop(MonitorReason reason);

  KrcLinkConfig cfg_;
  fri::InterfaceState state_ = fri::InterfaceState::kOff;
  fri::Quality quality_ = fri::Quality::kUnacceptable;
  int counter_ = 0;
  KrlStatus krl_status_ = KrlStatus::kIdle;
  fri::ControlMode control_mode_ = fri::ControlMode::kPosition;
  std::int32_t strategy_ = static_cast<std::int32_t>(fri::KrlStrategy::kJointPosition);
  MonitorReason monitor_reason_ = MonitorReason::kNone;
  std::uint32_t locked_flags_ = 0;

  // current cycle
  bool cycle_open_ = false;
  bool answered_ = false;
  std::uint16_t sent_seq_ = 0;
  double sent_time_ = 0;
  fri::Joints mirror_{};

  // latest timely command
  std::int32_t pc_request_ = kKrlRequestNone;
  std::int32_t pc_strategy_ = 0;
  std::uint32_t pc_flags_ = 0;
  bool mirror_ok_ = false;

  std::uint16_t send_seq_ = 0;
  std::uint16_t last_cmd_seq_ = 0;
  SequenceTracker cmd_seq_;

  bool has_active_ = false;
  fri::CommandData active_{};
  int cycles_since_command_ = 0;

  fri::InterfaceStatistics stats_{};
  std::array<std::uint8_t, 1024> window_{};
  int window_fill_ = 0;
  int window_pos_ = 0;
  int window_answered_ = 0;
  bool have_latency_ = false;
  double latency_ = 0, jitter_ = 0, last_latency_ = 0;

  std::uint64_t cycles_ = 0;
  std::uint64_t late_ = 0;
  std::uint64_t mirror_violations_ = 0;
};

}  // namespace dac::hardware
