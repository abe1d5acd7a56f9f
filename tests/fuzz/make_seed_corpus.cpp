// Writes the fuzz seed corpus: valid packets of each kind and a few malformed ones.
//   make_fri_seed_corpus <out_dir>   → <out_dir>/measurement/*.bin, <out_dir>/command/*.bin,
//                                      <out_dir>/markers/*.bin (the marker stream datagram)
// The committed corpus (tests/fuzz/corpus) is this program's output; run_fuzzers.cmake
// regenerates it and fails if the committed files differ.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "dac/hardware/fri/fri_packet.h"
#include "dac/hardware/markers/marker_packet.h"
#include "fuzz_marker_key.h"

namespace fri = dac::hardware::fri;
namespace fs = std::filesystem;

namespace {

template <class Bytes>
void Write(const fs::path& dir, const std::string& name, const Bytes& bytes, std::size_t size) {
  fs::create_directories(dir);
  std::ofstream out(dir / (name + ".bin"), std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(size));
}
template <class Bytes>
void Write(const fs::path& dir, const std::string& name, const Bytes& bytes) {
  Write(dir, name, bytes, bytes.size());
}

fri::MeasurementPacket Realistic(fri::InterfaceState state) {
  fri::MeasurementPacket m;
  m.header.send_seq_count = 65535;
  m.header.refl_seq_count = 65534;
  m.krl.int_data[0] = 2;
  m.krl.int_data[1] = 30;
  m.krl.bool_data = 1;
  m.intf.timestamp = 12.345f;
  m.intf.state = state;
  m.intf.quality = fri::Quality::kPerfect;
  m.intf.desired_msr_sample_time = 0.001f;
  m.intf.desired_cmd_sample_time = 0.001f;
  m.intf.safety_limits = 1.0f;
  m.intf.stats = {0.99f, 0.00021f, 0.00003f, 0.01f, 17};
  m.robot.power = 0x7F;
  m.robot.control = fri::ControlMode::kJointImpedance;
  for (int i = 0; i < fri::kNumJoints; ++i) {
    const float q = 0.2f * static_cast<float>(i) - 0.5f;
    m.robot.temperature[i] = 30.0f + static_cast<float>(i);
    m.data.msr_jnt_pos[i] = q;
    m.data.cmd_jnt_pos[i] = q + 1e-4f;
    m.data.cmd_jnt_pos_fri_offset[i] = -1e-4f;
    m.data.msr_jnt_trq[i] = 5.0f * std::sin(q);
    m.data.est_ext_jnt_trq[i] = 0.1f * static_cast<float>(i);
    m.data.gravity[i] = 10.0f * std::cos(q);
    for (int j = 0; j < fri::kNumJoints; ++j) {
      m.data.mass_matrix[i * 7 + j] = i == j ? 1.0f + 0.1f * static_cast<float>(i) : 0.01f;
    }
    for (int r = 0; r < 6; ++r) m.data.jacobian[r * 7 + i] = 0.05f * static_cast<float>(r - i);
  }
  const fri::Frame pose = {1, 0, 0, 0.5f, 0, 1, 0, 0.1f, 0, 0, 1, 0.7f};
  m.data.msr_cart_pos = pose;
  m.data.cmd_cart_pos = pose;
  m.data.est_ext_tcp_ft = {1, -2, 3, 0.1f, -0.2f, 0.3f};
  return m;
}

fri::CommandPacket TorqueCommand(const fri::MeasurementPacket& m) {
  fri::CommandPacket c;
  c.header.send_seq_count = 65535;
  c.header.refl_seq_count = m.header.send_seq_count;
  c.krl.int_data[0] = 1;
  c.krl.int_data[1] = 30;
  c.cmd.cmd_flags = fri::cmd_flags::kTorqueControl;
  for (int i = 0; i < fri::kNumJoints; ++i) {
    c.cmd.jnt_pos[i] = m.data.cmd_jnt_pos[i] + m.data.cmd_jnt_pos_fri_offset[i];
    c.cmd.add_jnt_trq[i] = 3.0f - static_cast<float>(i);
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <out_dir>\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1];
  const fs::path md = out / "measurement", cd = out / "command";
  const float nan = std::numeric_limits<float>::quiet_NaN();

  // Measurements: valid.
  Write(md, "valid_default", fri::Encode(fri::MeasurementPacket{}));
  Write(md, "valid_monitor", fri::Encode(Realistic(fri::InterfaceState::kMonitor)));
  Write(md, "valid_command", fri::Encode(Realistic(fri::InterfaceState::kCommand)));
  auto inv = Realistic(fri::InterfaceState::kInvalid);
  inv.intf.quality = fri::Quality::kInvalid;
  Write(md, "valid_invalid_state", fri::Encode(inv));
  // Measurements: malformed.
  const auto good = fri::Encode(Realistic(fri::InterfaceState::kCommand));
  Write(md, "bad_short", good, good.size() - 1);
  std::vector<std::uint8_t> longer(good.begin(), good.end());
  longer.push_back(0);
  Write(md, "bad_long", longer);
  auto wrong_id = Realistic(fri::InterfaceState::kMonitor);
  wrong_id.header.datagram_id = fri::kCommandDatagramId;
  Write(md, "bad_datagram_id", fri::Encode(wrong_id));
  auto wrong_size = Realistic(fri::InterfaceState::kMonitor);
  wrong_size.header.packet_size = 376;
  Write(md, "bad_packet_size_field", fri::Encode(wrong_size));
  auto nan_m = Realistic(fri::InterfaceState::kCommand);
  nan_m.data.gravity[6] = nan;
  Write(md, "bad_nan_gravity", fri::Encode(nan_m));
  auto bad_state = Realistic(fri::InterfaceState::kCommand);
  bad_state.intf.state = static_cast<fri::InterfaceState>(5);
  Write(md, "bad_state_enum", fri::Encode(bad_state));

  // Commands: valid.
  const auto base = Realistic(fri::InterfaceState::kCommand);
  Write(cd, "valid_default", fri::Encode(fri::CommandPacket{}));
  Write(cd, "valid_torque", fri::Encode(TorqueCommand(base)));
  auto all = TorqueCommand(base);
  all.cmd.cmd_flags = fri::cmd_flags::kAllSupported;
  all.cmd.cart_pos = base.data.cmd_cart_pos;
  all.cmd.jnt_stiffness.fill(1000.0f);
  all.cmd.jnt_damping.fill(0.7f);
  all.cmd.cart_stiffness = {2000, 2000, 2000, 200, 200, 200};
  all.cmd.cart_damping.fill(0.7f);
  all.cmd.add_tcp_ft = {1, 2, 3, 0.1f, 0.2f, 0.3f};
  Write(cd, "valid_all_flags", fri::Encode(all));
  // Commands: malformed.
  const auto cgood = fri::Encode(TorqueCommand(base));
  Write(cd, "bad_short", cgood, cgood.size() - 1);
  auto c_id = TorqueCommand(base);
  c_id.header.datagram_id = fri::kMeasurementDatagramId;
  Write(cd, "bad_datagram_id", fri::Encode(c_id));
  auto c_size = TorqueCommand(base);
  c_size.header.packet_size = 916;
  Write(cd, "bad_packet_size_field", fri::Encode(c_size));
  auto c_nan = TorqueCommand(base);
  c_nan.cmd.add_jnt_trq[3] = std::numeric_limits<float>::infinity();
  Write(cd, "bad_inf_torque", fri::Encode(c_nan));
  auto c_flags = TorqueCommand(base);
  c_flags.cmd.cmd_flags |= 0x2u;  // velocity flag
  Write(cd, "bad_velocity_flag", fri::Encode(c_flags));

  // Marker datagrams: valid.
  namespace hw = dac::hardware;
  const fs::path kd = out / "markers";
  Write(kd, "valid_empty", hw::Encode(hw::MarkerPacket{}));
  hw::MarkerPacket two;  // the paper's two Optotrak markers on the phantom
  two.frame = 1234;
  two.timestamp = 12.345;
  two.Add(-0.01f, 0.0f, 0.004f);
  two.Add(0.01f, 0.0f, 0.004f);
  Write(kd, "valid_two", hw::Encode(two));
  hw::MarkerPacket nine = two;  // crosses a visibility byte, some hidden
  for (int i = 2; i < 9; ++i) {
    nine.Add(0.001f * static_cast<float>(i), -0.002f, 0.1f, i % 3 != 0);
  }
  Write(kd, "valid_nine_hidden", hw::Encode(nine));
  hw::MarkerPacket full;
  full.frame = 0xFFFFFFFFFFFFFFFFull;
  for (std::size_t i = 0; i < hw::kMaxMarkers; ++i) {
    full.Add(static_cast<float>(i), 0.5f, -0.5f, i % 2 == 0);
  }
  Write(kd, "valid_max", hw::Encode(full));
  // Marker datagrams: malformed.
  const auto kgood = hw::Encode(nine);
  Write(kd, "bad_short_header", kgood, hw::kMarkerHeaderSize - 1);
  Write(kd, "bad_truncated", kgood, kgood.size() - 1);
  auto kmagic = kgood;
  kmagic[1] = 'X';
  Write(kd, "bad_magic", kmagic);
  auto kversion = kgood;
  kversion[hw::kMarkerVersionOffset] = 2;
  Write(kd, "bad_version", kversion);
  auto kcount = kgood;
  kcount[hw::kMarkerCountOffset + 1] = 0x01;  // 265 markers
  Write(kd, "bad_count", kcount);
  auto knan = nine;
  knan.positions[4][2] = nan;
  Write(kd, "bad_nan", hw::Encode(knan));
  auto kpad = kgood;
  kpad.back() |= 0x80;
  Write(kd, "bad_padding", kpad);
  // Version 2 (authenticated with the fuzz target's key): valid, then each way it is refused.
  const hw::MarkerKey key = dac::fuzz::FuzzMarkerKey();
  Write(kd, "v2_valid_two", hw::Encode(two, key));
  Write(kd, "v2_valid_nine_hidden", hw::Encode(nine, key));
  const auto v2good = hw::Encode(nine, key);
  auto v2forged = v2good;
  v2forged[v2forged.size() - 5] ^= 0x10;
  Write(kd, "v2_bad_tag", v2forged);
  Write(kd, "v2_bad_truncated_tag", v2good, v2good.size() - 1);
  auto v2altered = v2good;
  v2altered[hw::MarkerPositionOffset(1)] ^= 0x01;  // a coordinate changed after signing
  Write(kd, "v2_bad_altered", v2altered);
  Write(kd, "v2_bad_nan", hw::Encode(knan, key));  // signed, but a NaN behind the tag
  return 0;
}
