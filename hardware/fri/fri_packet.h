#pragma once
/// FRI 1.x packets (KUKA KRC2lr ↔ PC, LWR 4+) as plain C++ values, and their wire codec.
///
///   MeasurementPacket  KRC → PC, 916 bytes, datagram id 0x2006, one per cycle
///   CommandPacket      PC → KRC, 376 bytes, datagram id 0x1005, one answer per measurement
///
/// Wire facts: hardware/fri/README.md. Little-endian, IEEE-754 binary32, 7 joints.
///
/// The byte layout lives in ONE place: ForEachField() below lists every field with its name and
/// byte offset, in wire order. Encode, decode, the error messages, the compile-time layout checks
/// (static_asserts at the end of this header) and the tests all walk that one list. There are no
/// packed mirror structs: the codec assembles every value byte by byte (shifts, std::bit_cast), so
/// it is correct on any host byte order and independent of the compiler's struct layout.
///
/// Contract:
///  - Encode() writes the struct as it is (including header.packetSize / datagramId, which the
///    default member initialisers set correctly). It never fails and never allocates.
///  - Decode*() is a pure function bytes → packet or DecodeError; it never throws, never
///    allocates, and accepts exactly what Encode() can produce from a valid packet: the right size,
///    datagram id and packet-size field, finite floats only, and known enumeration values
///    (interface state, quality, control mode; for commands only the supported cmdFlags bits).
///    For an accepted packet, Encode(Decode(bytes)) == bytes, byte for byte.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

namespace dac::hardware::fri {

inline constexpr int kNumJoints = 7;
inline constexpr std::size_t kMeasurementPacketSize = 916;
inline constexpr std::size_t kCommandPacketSize = 376;
inline constexpr std::uint16_t kMeasurementDatagramId = 0x2006;
inline constexpr std::uint16_t kCommandDatagramId = 0x1005;
inline constexpr int kKrlRealCount = 16;
inline constexpr int kKrlIntCount = 16;

/// Interface state (u16 on the wire; INVALID is −1, i.e. 0xFFFF).
enum class InterfaceState : std::uint16_t {
  kOff = 0,
  kMonitor = 1,
  kCommand = 2,
  kInvalid = 0xFFFF
};
/// Link quality (u16 on the wire). Commanding is allowed from BAD up; friStart needs PERFECT.
enum class Quality : std::uint16_t {
  kUnacceptable = 0,
  kBad = 1,
  kOk = 2,
  kPerfect = 3,
  kInvalid = 0xFFFF
};
/// Robot control mode reported in robot.control (u16 on the wire).
enum class ControlMode : std::uint16_t {
  kOther = 0,
  kPosition = 1,
  kCartImpedance = 2,
  kJointImpedance = 3
};
/// KRL stiffness strategy ($STIFFNESS.STRATEGY), chosen by the KRL program in MON.
enum class KrlStrategy : std::int32_t {
  kJointPosition = 10,
  kCartesianImpedance = 20,
  kJointImpedance = 30
};

/// cmdFlags bits (u32 on the wire). Velocity flags are not supported.
namespace cmd_flags {
inline constexpr std::uint32_t kJntPos = 0x1;
inline constexpr std::uint32_t kJntTrq = 0x4;
inline constexpr std::uint32_t kJntStiff = 0x10;
inline constexpr std::uint32_t kJntDamp = 0x20;
inline constexpr std::uint32_t kCartPos = 0x100;
inline constexpr std::uint32_t kTcpFt = 0x400;
inline constexpr std::uint32_t kCartStiff = 0x1000;
inline constexpr std::uint32_t kCartDamp = 0x2000;
inline constexpr std::uint32_t kAllSupported =
    kJntPos | kJntTrq | kJntStiff | kJntDamp | kCartPos | kTcpFt | kCartStiff | kCartDamp;
/// Torque control as in the paper: joint impedance with stiffness and damping zero.
inline constexpr std::uint32_t kTorqueControl = kJntPos | kJntStiff | kJntDamp | kJntTrq;
}  // namespace cmd_flags

std::string_view ToString(InterfaceState s);
std::string_view ToString(Quality q);
std::string_view ToString(ControlMode m);
/// Control mode the KRC runs for a KRL strategy (10 → POSITION, 20 → CART_IMP, 30 → JNT_IMP);
/// kOther for an unknown strategy number.
ControlMode ControlModeFor(std::int32_t strategy);

using Joints = std::array<float, kNumJoints>;
using Frame = std::array<float, 12>;  ///< 3×4 row-major, translation at 3, 7, 11 (m)
using Wrench = std::array<float, 6>;  ///< Fx, Fy, Fz, Tz, Ty, Tx

struct Header {
  std::uint16_t send_seq_count = 0;
  std::uint16_t refl_seq_count = 0;
  std::uint16_t packet_size = 0;
  std::uint16_t datagram_id = 0;
  friend bool operator==(const Header&, const Header&) = default;
};

/// Data exchanged with the KRL program ($FRI_TO_* / $FRI_FRM_* variables).
struct KrlData {
  std::array<float, kKrlRealCount> real_data{};
  std::array<std::int32_t, kKrlIntCount> int_data{};
  std::uint16_t bool_data = 0;  ///< 16 flags
  std::uint16_t fill = 0;
  friend bool operator==(const KrlData&, const KrlData&) = default;
};

struct InterfaceStatistics {
  float answer_rate = 0;  ///< fraction of measurements answered in time
  float latency = 0;      ///< s
  float jitter = 0;       ///< s
  float miss_rate = 0;    ///< fraction of measurements not answered in time
  std::uint32_t miss_counter = 0;
  friend bool operator==(const InterfaceStatistics&, const InterfaceStatistics&) = default;
};

struct InterfaceInfo {
  float timestamp = 0;  ///< s
  InterfaceState state = InterfaceState::kOff;
  Quality quality = Quality::kUnacceptable;
  float desired_msr_sample_time = 0;  ///< s
  float desired_cmd_sample_time = 0;  ///< s
  float safety_limits = 0;
  InterfaceStatistics stats;
  friend bool operator==(const InterfaceInfo&, const InterfaceInfo&) = default;
};

struct RobotInfo {
  std::uint16_t power = 0;  ///< bit per drive
  ControlMode control = ControlMode::kOther;
  std::uint16_t error = 0;
  std::uint16_t warning = 0;
  Joints temperature{};
  friend bool operator==(const RobotInfo&, const RobotInfo&) = default;
};

struct RobotData {
  Joints msr_jnt_pos{};  ///< rad
  Frame msr_cart_pos{};
  Joints cmd_jnt_pos{};
  Joints cmd_jnt_pos_fri_offset{};
  Frame cmd_cart_pos{};
  Frame cmd_cart_pos_fri_offset{};
  Joints msr_jnt_trq{};      ///< Nm
  Joints est_ext_jnt_trq{};  ///< Nm
  Wrench est_ext_tcp_ft{};
  std::array<float, 6 * kNumJoints> jacobian{};  ///< rows X, Y, Z, RZ, RY, RX; row-major
  std::array<float, kNumJoints * kNumJoints> mass_matrix{};  ///< row-major
  Joints gravity{};                                          ///< per-joint gravity torque (Nm)
  friend bool operator==(const RobotData&, const RobotData&) = default;
};

struct MeasurementPacket {
  Header header{0, 0, static_cast<std::uint16_t>(kMeasurementPacketSize), kMeasurementDatagramId};
  KrlData krl;
  InterfaceInfo intf;
  RobotInfo robot;
  RobotData data;
  friend bool operator==(const MeasurementPacket&, const MeasurementPacket&) = default;
};

struct CommandData {
  std::uint32_t cmd_flags = 0;
  Joints jnt_pos{};
  Frame cart_pos{};
  Joints add_jnt_trq{};
  Wrench add_tcp_ft{};
  Joints jnt_stiffness{};  ///< Nm/rad
  Joints jnt_damping{};    ///< normalised
  std::array<float, 6> cart_stiffness{};
  std::array<float, 6> cart_damping{};
  friend bool operator==(const CommandData&, const CommandData&) = default;
};

struct CommandPacket {
  Header header{0, 0, static_cast<std::uint16_t>(kCommandPacketSize), kCommandDatagramId};
  KrlData krl;
  CommandData cmd;
  friend bool operator==(const CommandPacket&, const CommandPacket&) = default;
};

// ---------------------------------------------------------------------------------------------
// The layout table. f(name, byte_offset, member) for each field in wire order; a member is a
// scalar (u16, u32, i32, f32 or a u16/u32-based enum) or a std::array of them.

template <class Packet, class F>
constexpr void ForEachHeaderAndKrlField(Packet& p, F&& f) {
  f("header.sendSeqCount", 0, p.header.send_seq_count);
  f("header.reflSeqCount", 2, p.header.refl_seq_count);
  f("header.packetSize", 4, p.header.packet_size);
  f("header.datagramId", 6, p.header.datagram_id);
  f("krl.realData", 8, p.krl.real_data);
  f("krl.intData", 72, p.krl.int_data);
  f("krl.boolData", 136, p.krl.bool_data);
  f("krl.fill", 138, p.krl.fill);
}

template <class Packet, class F>
requires std::is_same_v<std::remove_const_t<Packet>, MeasurementPacket>
constexpr void ForEachField(Packet& p, F&& f) {
  ForEachHeaderAndKrlField(p, f);
  f("intf.timestamp", 140, p.intf.timestamp);
  f("intf.state", 144, p.intf.state);
  f("intf.quality", 146, p.intf.quality);
  f("intf.desiredMsrSampleTime", 148, p.intf.desired_msr_sample_time);
  f("intf.desiredCmdSampleTime", 152, p.intf.desired_cmd_sample_time);
  f("intf.safetyLimits", 156, p.intf.safety_limits);
  f("intf.stats.answerRate", 160, p.intf.stats.answer_rate);
  f("intf.stats.latency", 164, p.intf.stats.latency);
  f("intf.stats.jitter", 168, p.intf.stats.jitter);
  f("intf.stats.missRate", 172, p.intf.stats.miss_rate);
  f("intf.stats.missCounter", 176, p.intf.stats.miss_counter);
  f("robot.power", 180, p.robot.power);
  f("robot.control", 182, p.robot.control);
  f("robot.error", 184, p.robot.error);
  f("robot.warning", 186, p.robot.warning);
  f("robot.temperature", 188, p.robot.temperature);
  f("data.msrJntPos", 216, p.data.msr_jnt_pos);
  f("data.msrCartPos", 244, p.data.msr_cart_pos);
  f("data.cmdJntPos", 292, p.data.cmd_jnt_pos);
  f("data.cmdJntPosFriOffset", 320, p.data.cmd_jnt_pos_fri_offset);
  f("data.cmdCartPos", 348, p.data.cmd_cart_pos);
  f("data.cmdCartPosFriOffset", 396, p.data.cmd_cart_pos_fri_offset);
  f("data.msrJntTrq", 444, p.data.msr_jnt_trq);
  f("data.estExtJntTrq", 472, p.data.est_ext_jnt_trq);
  f("data.estExtTcpFT", 500, p.data.est_ext_tcp_ft);
  f("data.jacobian", 524, p.data.jacobian);
  f("data.massMatrix", 692, p.data.mass_matrix);
  f("data.gravity", 888, p.data.gravity);
}

template <class Packet, class F>
requires std::is_same_v<std::remove_const_t<Packet>, CommandPacket>
constexpr void ForEachField(Packet& p, F&& f) {
  ForEachHeaderAndKrlField(p, f);
  f("cmd.cmdFlags", 140, p.cmd.cmd_flags);
  f("cmd.jntPos", 144, p.cmd.jnt_pos);
  f("cmd.cartPos", 172, p.cmd.cart_pos);
  f("cmd.addJntTrq", 220, p.cmd.add_jnt_trq);
  f("cmd.addTcpFT", 248, p.cmd.add_tcp_ft);
  f("cmd.jntStiffness", 272, p.cmd.jnt_stiffness);
  f("cmd.jntDamping", 300, p.cmd.jnt_damping);
  f("cmd.cartStiffness", 328, p.cmd.cart_stiffness);
  f("cmd.cartDamping", 352, p.cmd.cart_damping);
}

/// Wire size of one field member (scalar or array).
template <class T>
constexpr std::size_t WireSize(const T& /*member*/) {
  if constexpr (requires { std::tuple_size<T>::value; }) {
    return std::tuple_size<T>::value * sizeof(typename T::value_type);
  } else {
    return sizeof(T);
  }
}

/// Expected wire size of a packet type.
template <class Packet>
inline constexpr std::size_t kWireSize =
    std::is_same_v<Packet, MeasurementPacket> ? kMeasurementPacketSize : kCommandPacketSize;

/// True if the fields tile [0, kWireSize) in order, without gaps or overlaps.
template <class Packet>
constexpr bool LayoutIsContiguous() {
  Packet p{};
  std::size_t next = 0;
  bool ok = true;
  ForEachField(p, [&](std::string_view, std::size_t offset, const auto& member) {
    ok = ok && offset == next;
    next = offset + WireSize(member);
  });
  return ok && next == kWireSize<Packet>;
}

/// Byte offset of the named field (table name, e.g. "data.gravity"); SIZE_MAX if unknown.
template <class Packet>
constexpr std::size_t FieldOffset(std::string_view name) {
  Packet p{};
  std::size_t found = static_cast<std::size_t>(-1);
  ForEachField(p, [&](std::string_view n, std::size_t offset, const auto&) {
    if (n == name) found = offset;
  });
  return found;
}

// ---------------------------------------------------------------------------------------------
// Codec

enum class DecodeErrorCode {
  kWrongSize,           ///< datagram length ≠ packet size (includes truncated datagrams)
  kWrongDatagramId,     ///< header.datagramId ≠ 0x2006 / 0x1005
  kPacketSizeMismatch,  ///< header.packetSize ≠ 916 / 376
  kNonFiniteFloat,      ///< NaN or ±Inf in a float field
  kInvalidEnumValue,  ///< unknown interface state / quality / control mode, or unsupported cmdFlags
};
std::string_view ToString(DecodeErrorCode code);

/// Why a datagram was rejected. Holds no heap memory; Message() formats it (allocates).
struct DecodeError {
  DecodeErrorCode code = DecodeErrorCode::kWrongSize;
  std::string_view packet;      ///< "measurement" or "command"
  std::string_view field;       ///< table name of the field at fault ("" for kWrongSize)
  int element = -1;             ///< array element index, −1 for a scalar
  std::size_t byte_offset = 0;  ///< byte offset of the offending value
  std::uint64_t expected = 0;   ///< expected size / id / packet size (or allowed enum bits)
  std::uint64_t actual = 0;     ///< what the datagram held (raw bits for a float)
  /// e.g. "FRI measurement: non-finite float in data.msrJntPos[3] at byte 228 (bits 0x7fc00000)"
  std::string Message() const;
};

/// The result of a decode: a packet or the reason it was rejected.
template <class Packet>
class DecodeResult {
 public:
  DecodeResult(const Packet& p) : v_(p) {}       // NOLINT(google-explicit-constructor)
  DecodeResult(const DecodeError& e) : v_(e) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  /// Precondition ok().
  const Packet& value() const { return std::get<0>(v_); }
  /// Precondition !ok().
  const DecodeError& error() const { return std::get<1>(v_); }

 private:
  std::variant<Packet, DecodeError> v_;
};

void Encode(const MeasurementPacket& p, std::span<std::uint8_t, kMeasurementPacketSize> out);
void Encode(const CommandPacket& p, std::span<std::uint8_t, kCommandPacketSize> out);
std::array<std::uint8_t, kMeasurementPacketSize> Encode(const MeasurementPacket& p);
std::array<std::uint8_t, kCommandPacketSize> Encode(const CommandPacket& p);

DecodeResult<MeasurementPacket> DecodeMeasurement(std::span<const std::uint8_t> bytes);
DecodeResult<CommandPacket> DecodeCommand(std::span<const std::uint8_t> bytes);

// ---------------------------------------------------------------------------------------------
// Compile-time layout checks against the table in hardware/fri/README.md.

static_assert(LayoutIsContiguous<MeasurementPacket>(), "measurement layout must tile 916 bytes");
static_assert(LayoutIsContiguous<CommandPacket>(), "command layout must tile 376 bytes");
static_assert(FieldOffset<MeasurementPacket>("krl.realData") == 8);
static_assert(FieldOffset<MeasurementPacket>("intf.timestamp") == 140);
static_assert(FieldOffset<MeasurementPacket>("intf.stats.answerRate") == 160);
static_assert(FieldOffset<MeasurementPacket>("robot.power") == 180);
static_assert(FieldOffset<MeasurementPacket>("data.msrJntPos") == 216);
static_assert(FieldOffset<MeasurementPacket>("data.estExtTcpFT") == 500);
static_assert(FieldOffset<MeasurementPacket>("data.jacobian") == 524);
static_assert(FieldOffset<MeasurementPacket>("data.massMatrix") == 692);
static_assert(FieldOffset<MeasurementPacket>("data.gravity") == 888);
static_assert(FieldOffset<CommandPacket>("cmd.cmdFlags") == 140);
static_assert(FieldOffset<CommandPacket>("cmd.addJntTrq") == 220);
static_assert(FieldOffset<CommandPacket>("cmd.cartDamping") == 352);
static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559, "FRI needs binary32");

}  // namespace dac::hardware::fri
