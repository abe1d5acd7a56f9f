// MarkerKey: the key file's checks (mode, size, kind, existence), each refused with a message
// naming the file and what is wrong; Sign/Verify against libsodium's crypto_auth directly.
#include "dac/hardware/markers/marker_key.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sodium.h>
#include <sys/stat.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace dac::hardware {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path Dir() {
  const fs::path d = fs::path(DAC_BINARY_DIR) / "test_outputs" / "marker_key" /
                     ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path WriteKey(const fs::path& dir, std::size_t size, mode_t mode) {
  const fs::path p = dir / "marker.key";
  {
    std::ofstream out(p, std::ios::binary);
    for (std::size_t i = 0; i < size; ++i) out.put(static_cast<char>(i * 13 + 1));
  }
  ::chmod(p.c_str(), mode);
  return p;
}

std::string Refusal(const fs::path& p) {
  try {
    MarkerKey::FromFile(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(MarkerKey, APrivateFileOf32BytesIsTheKey) {
  const fs::path p = WriteKey(Dir(), 32, 0600);
  const MarkerKey key = MarkerKey::FromFile(p);
  std::array<std::uint8_t, 32> bytes{};
  for (std::size_t i = 0; i < 32; ++i) bytes[i] = static_cast<std::uint8_t>(i * 13 + 1);
  const MarkerKey same = MarkerKey::FromBytes(bytes);
  const std::vector<std::uint8_t> msg = {1, 2, 3};
  std::array<std::uint8_t, MarkerKey::kTagSize> a{}, b{};
  key.Sign(msg, a);
  same.Sign(msg, b);
  EXPECT_EQ(a, b);
  EXPECT_NO_THROW(MarkerKey::FromFile(WriteKey(Dir(), 32, 0400)));  // read-only for its owner
}

TEST(MarkerKey, AFileOthersOrTheGroupCanReadIsRefusedAsSshDoes) {
  const fs::path dir = Dir();
  for (const mode_t mode : {0644, 0640, 0604, 0660, 0602}) {
    const fs::path p = WriteKey(dir, 32, mode);
    const std::string why = Refusal(p);
    EXPECT_THAT(why, HasSubstr(p.string())) << std::oct << mode;
    EXPECT_THAT(why, HasSubstr("chmod 600")) << std::oct << mode;
    char m[8];
    std::snprintf(m, sizeof m, "%04o", static_cast<unsigned>(mode));
    EXPECT_THAT(why, HasSubstr(std::string("mode ") + m));
  }
}

TEST(MarkerKey, AFileOfAnotherSizeIsRefusedWithItsSize) {
  const fs::path dir = Dir();
  for (const std::size_t size : {0u, 16u, 31u, 33u, 64u}) {
    const std::string why = Refusal(WriteKey(dir, size, 0600));
    EXPECT_THAT(why, HasSubstr(std::to_string(size) + " bytes, a key is exactly 32")) << size;
  }
}

TEST(MarkerKey, AMissingFileOrADirectoryIsRefused) {
  const fs::path dir = Dir();
  EXPECT_THAT(Refusal(dir / "absent.key"), HasSubstr("No such file"));
  EXPECT_THAT(Refusal(dir / "absent.key"), HasSubstr("absent.key"));
  fs::create_directories(dir / "a_dir");
  EXPECT_THAT(Refusal(dir / "a_dir"), HasSubstr("not a regular file"));
}

TEST(MarkerKey, SignIsCryptoAuthAndVerifyRefusesAnyOtherTag) {
  std::array<std::uint8_t, 32> bytes{};
  for (std::size_t i = 0; i < 32; ++i) bytes[i] = static_cast<std::uint8_t>(200 - i);
  const MarkerKey key = MarkerKey::FromBytes(bytes);
  const std::vector<std::uint8_t> msg(81, 0x5A);
  std::array<std::uint8_t, MarkerKey::kTagSize> tag{}, ref{};
  key.Sign(msg, tag);
  crypto_auth(ref.data(), msg.data(), msg.size(), bytes.data());
  EXPECT_EQ(tag, ref);
  EXPECT_TRUE(key.Verify(msg, tag));
  for (std::size_t bit = 0; bit < 8 * tag.size(); bit += 37) {
    auto bad = tag;
    bad[bit / 8] = static_cast<std::uint8_t>(bad[bit / 8] ^ (1u << (bit % 8)));
    EXPECT_FALSE(key.Verify(msg, bad)) << bit;
  }
  auto other_msg = msg;
  other_msg[40] ^= 1;
  EXPECT_FALSE(key.Verify(other_msg, tag));
  // A copy is the same key.
  const MarkerKey copy = key;  // NOLINT(performance-unnecessary-copy-initialization)
  EXPECT_TRUE(copy.Verify(msg, tag));
}

}  // namespace
}  // namespace dac::hardware
