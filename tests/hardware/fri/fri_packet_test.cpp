// FRI codec: layout against the reference table, round trips, rejection of malformed packets.
#include "dac/hardware/fri/fri_packet.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "fri_packet_gen.h"

namespace dac::hardware::fri {
namespace {

using testing::ArbitraryValidPacket;

template <class Packet>
std::vector<std::pair<std::string, std::size_t>> Layout() {
  std::vector<std::pair<std::string, std::size_t>> out;
  Packet p;
  ForEachField(p, [&](std::string_view name, std::size_t offset, const auto&) {
    out.emplace_back(std::string(name), offset);
  });
  return out;
}

// The rows of the table in hardware/fri/README.md, written out independently of the codec's table.
TEST(FriCodec, MeasurementOffsetsMatchReferenceTable) {
  const std::vector<std::pair<std::string, std::size_t>> reference = {
      {"header.sendSeqCount", 0},
      {"header.reflSeqCount", 2},
      {"header.packetSize", 4},
      {"header.datagramId", 6},
      {"krl.realData", 8},
      {"krl.intData", 8 + 64},
      {"krl.boolData", 8 + 128},
      {"krl.fill", 8 + 130},
      {"intf.timestamp", 140},
      {"intf.state", 144},
      {"intf.quality", 146},
      {"intf.desiredMsrSampleTime", 148},
      {"intf.desiredCmdSampleTime", 152},
      {"intf.safetyLimits", 156},
      {"intf.stats.answerRate", 160},
      {"intf.stats.latency", 164},
      {"intf.stats.jitter", 168},
      {"intf.stats.missRate", 172},
      {"intf.stats.missCounter", 176},
      {"robot.power", 180},
      {"robot.control", 182},
      {"robot.error", 184},
      {"robot.warning", 186},
      {"robot.temperature", 188},
      {"data.msrJntPos", 216},
      {"data.msrCartPos", 244},
      {"data.cmdJntPos", 292},
      {"data.cmdJntPosFriOffset", 320},
      {"data.cmdCartPos", 348},
      {"data.cmdCartPosFriOffset", 396},
      {"data.msrJntTrq", 444},
      {"data.estExtJntTrq", 472},
      {"data.estExtTcpFT", 500},
      {"data.jacobian", 524},
      {"data.massMatrix", 692},
      {"data.gravity", 888},
  };
  EXPECT_EQ(Layout<MeasurementPacket>(), reference);
  EXPECT_EQ(kMeasurementPacketSize, 916u);
  EXPECT_TRUE(LayoutIsContiguous<MeasurementPacket>());
}

TEST(FriCodec, CommandOffsetsMatchReferenceTable) {
  const std::vector<std::pair<std::string, std::size_t>> reference = {
      {"header.sendSeqCount", 0}, {"header.reflSeqCount", 2}, {"header.packetSize", 4},
      {"header.datagramId", 6},   {"krl.realData", 8},        {"krl.intData", 72},
      {"krl.boolData", 136},      {"krl.fill", 138},          {"cmd.cmdFlags", 140},
      {"cmd.jntPos", 144},        {"cmd.cartPos", 172},       {"cmd.addJntTrq", 220},
      {"cmd.addTcpFT", 248},      {"cmd.jntStiffness", 272},  {"cmd.jntDamping", 300},
      {"cmd.cartStiffness", 328}, {"cmd.cartDamping", 352},
  };
  EXPECT_EQ(Layout<CommandPacket>(), reference);
  EXPECT_EQ(kCommandPacketSize, 376u);
  EXPECT_TRUE(LayoutIsContiguous<CommandPacket>());
}

// Byte-level check of the encoding, independent of the table: little-endian scalars at the
// reference offsets.
TEST(FriCodec, EncodesLittleEndianAtReferenceOffsets) {
  MeasurementPacket m;
  m.header.send_seq_count = 0x1234;
  m.intf.state = InterfaceState::kInvalid;
  m.intf.stats.miss_counter = 0xA1B2C3D4u;
  m.krl.int_data[0] = -2;
  m.data.gravity[6] = 1.0f;       // 0x3F800000
  m.data.msr_jnt_pos[0] = -2.5f;  // 0xC0200000
  const auto b = Encode(m);
  EXPECT_EQ(b[0], 0x34);
  EXPECT_EQ(b[1], 0x12);
  EXPECT_EQ(b[4], 916 & 0xFF);
  EXPECT_EQ(b[5], 916 >> 8);
  EXPECT_EQ(b[6], 0x06);
  EXPECT_EQ(b[7], 0x20);
  EXPECT_EQ(b[72], 0xFE);
  EXPECT_EQ(b[75], 0xFF);
  EXPECT_EQ(b[144], 0xFF);
  EXPECT_EQ(b[145], 0xFF);
  EXPECT_EQ(b[176], 0xD4);
  EXPECT_EQ(b[179], 0xA1);
  EXPECT_EQ(b[216], 0x00);
  EXPECT_EQ(b[218], 0x20);
  EXPECT_EQ(b[219], 0xC0);
  EXPECT_EQ(b[912], 0x00);
  EXPECT_EQ(b[914], 0x80);
  EXPECT_EQ(b[915], 0x3F);

  CommandPacket c;
  c.cmd.cmd_flags = cmd_flags::kTorqueControl;
  c.cmd.cart_damping[5] = 1.0f;
  const auto cb = Encode(c);
  EXPECT_EQ(cb[6], 0x05);
  EXPECT_EQ(cb[7], 0x10);
  EXPECT_EQ(cb[140], 0x35);  // 0x1 | 0x4 | 0x10 | 0x20
  EXPECT_EQ(cb[375], 0x3F);
  EXPECT_EQ(cb[374], 0x80);
}

RC_GTEST_PROP(FriCodec, MeasurementEncodeDecodeRoundTrip, ()) {
  const auto p = ArbitraryValidPacket<MeasurementPacket>();
  const auto bytes = Encode(p);
  const auto d = DecodeMeasurement(bytes);
  RC_ASSERT(d.ok());
  RC_ASSERT(d.value() == p);
  RC_ASSERT(Encode(d.value()) == bytes);
}

RC_GTEST_PROP(FriCodec, CommandEncodeDecodeRoundTrip, ()) {
  const auto p = ArbitraryValidPacket<CommandPacket>();
  const auto bytes = Encode(p);
  const auto d = DecodeCommand(bytes);
  RC_ASSERT(d.ok());
  RC_ASSERT(d.value() == p);
  RC_ASSERT(Encode(d.value()) == bytes);
}

// Random bytes with a valid header: the decoder either accepts and re-encodes byte-identically, or
// rejects for a content reason (never for size/id, never a crash).
RC_GTEST_PROP(FriCodec, DecodeEncodeIsByteIdenticalOrRejectsContent, ()) {
  auto bytes = *rc::gen::container<std::vector<std::uint8_t>>(kMeasurementPacketSize,
                                                              rc::gen::arbitrary<std::uint8_t>());
  bytes[4] = kMeasurementPacketSize & 0xFF;
  bytes[5] = kMeasurementPacketSize >> 8;
  bytes[6] = 0x06;
  bytes[7] = 0x20;
  const auto d = DecodeMeasurement(bytes);
  if (d.ok()) {
    const auto again = Encode(d.value());
    RC_ASSERT(std::equal(again.begin(), again.end(), bytes.begin()));
  } else {
    RC_ASSERT(d.error().code == DecodeErrorCode::kNonFiniteFloat ||
              d.error().code == DecodeErrorCode::kInvalidEnumValue);
  }
}

RC_GTEST_PROP(FriCodec, CommandDecodeEncodeIsByteIdenticalOrRejectsContent, ()) {
  auto bytes = *rc::gen::container<std::vector<std::uint8_t>>(kCommandPacketSize,
                                                              rc::gen::arbitrary<std::uint8_t>());
  bytes[4] = kCommandPacketSize & 0xFF;
  bytes[5] = kCommandPacketSize >> 8;
  bytes[6] = 0x05;
  bytes[7] = 0x10;
  const auto d = DecodeCommand(bytes);
  if (d.ok()) {
    const auto again = Encode(d.value());
    RC_ASSERT(std::equal(again.begin(), again.end(), bytes.begin()));
  } else {
    RC_ASSERT(d.error().code == DecodeErrorCode::kNonFiniteFloat ||
              d.error().code == DecodeErrorCode::kInvalidEnumValue);
  }
}

void ExpectRejected(const DecodeError& e, DecodeErrorCode code, const std::string& pattern) {
  EXPECT_EQ(e.code, code);
  EXPECT_THAT(e.Message(), ::testing::MatchesRegex(pattern));
}

TEST(FriCodec, RejectsWrongPacketSize) {
  const auto good = Encode(MeasurementPacket{});
  for (std::size_t n : {std::size_t{0}, std::size_t{8}, std::size_t{915}}) {
    const auto d = DecodeMeasurement(std::span<const std::uint8_t>(good.data(), n));
    ASSERT_FALSE(d.ok());
    ExpectRejected(
        d.error(), DecodeErrorCode::kWrongSize,
        "FRI measurement: wrong size: datagram has " + std::to_string(n) + " bytes, expected 916");
  }
  std::vector<std::uint8_t> longer(good.begin(), good.end());
  longer.push_back(0);
  ExpectRejected(DecodeMeasurement(longer).error(), DecodeErrorCode::kWrongSize,
                 ".*has 917 bytes, expected 916");
  // A measurement handed to the command decoder is the wrong size.
  ExpectRejected(DecodeCommand(good).error(), DecodeErrorCode::kWrongSize,
                 "FRI command: wrong size: datagram has 916 bytes, expected 376");
}

TEST(FriCodec, RejectsWrongDatagramId) {
  MeasurementPacket m;
  m.header.datagram_id = kCommandDatagramId;
  ExpectRejected(DecodeMeasurement(Encode(m)).error(), DecodeErrorCode::kWrongDatagramId,
                 "FRI measurement: wrong datagram id in header.datagramId at byte 6 "
                 "\\(0x1005, expected 0x2006\\)");
  CommandPacket c;
  c.header.datagram_id = 0x2006;
  ExpectRejected(DecodeCommand(Encode(c)).error(), DecodeErrorCode::kWrongDatagramId,
                 ".*0x2006, expected 0x1005.*");
}

TEST(FriCodec, RejectsPacketSizeFieldMismatch) {
  MeasurementPacket m;
  m.header.packet_size = 376;
  ExpectRejected(DecodeMeasurement(Encode(m)).error(), DecodeErrorCode::kPacketSizeMismatch,
                 "FRI measurement: packet-size field mismatch in header.packetSize at byte 4 "
                 "\\(0x178, expected 0x394\\)");
  CommandPacket c;
  c.header.packet_size = 0;
  ExpectRejected(DecodeCommand(Encode(c)).error(), DecodeErrorCode::kPacketSizeMismatch,
                 "FRI command: packet-size field mismatch .*");
}

TEST(FriCodec, RejectsNonFiniteFloatNamingFieldAndByte) {
  MeasurementPacket m;
  m.data.msr_jnt_pos[3] = std::numeric_limits<float>::quiet_NaN();
  ExpectRejected(DecodeMeasurement(Encode(m)).error(), DecodeErrorCode::kNonFiniteFloat,
                 "FRI measurement: non-finite float in data.msrJntPos\\[3\\] at byte 228 "
                 "\\(bits 0x7fc00000\\)");
  MeasurementPacket m2;
  m2.intf.stats.latency = std::numeric_limits<float>::infinity();
  const auto e2 = DecodeMeasurement(Encode(m2)).error();
  ExpectRejected(e2, DecodeErrorCode::kNonFiniteFloat,
                 ".*intf.stats.latency at byte 164 \\(bits 0x7f800000\\)");
  EXPECT_EQ(e2.element, -1);
  MeasurementPacket m3;
  m3.data.gravity[6] = -std::numeric_limits<float>::infinity();
  ExpectRejected(DecodeMeasurement(Encode(m3)).error(), DecodeErrorCode::kNonFiniteFloat,
                 ".*data.gravity\\[6\\] at byte 912 .*");
  CommandPacket c;
  c.cmd.add_jnt_trq[6] = std::numeric_limits<float>::quiet_NaN();
  ExpectRejected(DecodeCommand(Encode(c)).error(), DecodeErrorCode::kNonFiniteFloat,
                 "FRI command: non-finite float in cmd.addJntTrq\\[6\\] at byte 244 .*");
  CommandPacket c2;
  c2.krl.real_data[0] = std::numeric_limits<float>::signaling_NaN();
  ExpectRejected(DecodeCommand(Encode(c2)).error(), DecodeErrorCode::kNonFiniteFloat,
                 ".*krl.realData\\[0\\] at byte 8 .*");
}

TEST(FriCodec, RejectsUnknownEnumerationValues) {
  MeasurementPacket m;
  m.intf.state = static_cast<InterfaceState>(7);
  ExpectRejected(
      DecodeMeasurement(Encode(m)).error(), DecodeErrorCode::kInvalidEnumValue,
      "FRI measurement: invalid enumeration value in intf.state at byte 144 \\(value 0x7\\)");
  MeasurementPacket m2;
  m2.intf.quality = static_cast<Quality>(4);
  ExpectRejected(DecodeMeasurement(Encode(m2)).error(), DecodeErrorCode::kInvalidEnumValue,
                 ".*intf.quality at byte 146.*");
  MeasurementPacket m3;
  m3.robot.control = static_cast<ControlMode>(9);
  ExpectRejected(DecodeMeasurement(Encode(m3)).error(), DecodeErrorCode::kInvalidEnumValue,
                 ".*robot.control at byte 182.*");
  CommandPacket c;
  c.cmd.cmd_flags = cmd_flags::kTorqueControl | 0x2u;  // a velocity flag: unsupported
  ExpectRejected(
      DecodeCommand(Encode(c)).error(), DecodeErrorCode::kInvalidEnumValue,
      "FRI command: invalid enumeration value in cmd.cmdFlags at byte 140 \\(value 0x37\\)");
}

TEST(FriCodec, InvalidStateAndQualityMinusOneAreAccepted) {
  MeasurementPacket m;
  m.intf.state = InterfaceState::kInvalid;
  m.intf.quality = Quality::kInvalid;
  const auto d = DecodeMeasurement(Encode(m));
  ASSERT_TRUE(d.ok()) << d.error().Message();
  EXPECT_EQ(d.value().intf.state, InterfaceState::kInvalid);
  EXPECT_EQ(ToString(d.value().intf.quality), "INVALID");
}

TEST(FriCodec, ControlModeForStrategy) {
  EXPECT_EQ(ControlModeFor(30), ControlMode::kJointImpedance);
  EXPECT_EQ(ControlModeFor(20), ControlMode::kCartImpedance);
  EXPECT_EQ(ControlModeFor(10), ControlMode::kPosition);
  EXPECT_EQ(ControlModeFor(31), ControlMode::kOther);
}

}  // namespace
}  // namespace dac::hardware::fri
