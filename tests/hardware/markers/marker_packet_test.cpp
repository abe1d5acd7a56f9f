// Marker datagram codec: field offsets written out by hand, round trips on random packets,
// every malformed class rejected with its reason.
#include "dac/hardware/markers/marker_packet.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace dac::hardware {
namespace {

using Code = MarkerDecodeErrorCode;
using ::testing::HasSubstr;

rc::Gen<float> FiniteFloat() {
  return rc::gen::suchThat(rc::gen::arbitrary<float>(), [](float f) { return std::isfinite(f); });
}
rc::Gen<double> FiniteDouble() {
  return rc::gen::suchThat(rc::gen::arbitrary<double>(), [](double d) { return std::isfinite(d); });
}

rc::Gen<MarkerPacket> ArbitraryValidPacket() {
  return rc::gen::exec([] {
    MarkerPacket p;
    p.frame = *rc::gen::arbitrary<std::uint64_t>();
    p.timestamp = *FiniteDouble();
    // Mostly small counts, sometimes up to the limit.
    const auto n = *rc::gen::oneOf(rc::gen::inRange<std::size_t>(0, 20),
                                   rc::gen::inRange<std::size_t>(0, kMaxMarkers + 1));
    for (std::size_t i = 0; i < n; ++i) {
      p.Add(*FiniteFloat(), *FiniteFloat(), *FiniteFloat(), *rc::gen::arbitrary<bool>());
    }
    return p;
  });
}

std::uint64_t Le(const std::vector<std::uint8_t>& b, std::size_t off, std::size_t bytes) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) v |= std::uint64_t{b[off + i]} << (8 * i);
  return v;
}

void PutLe(std::vector<std::uint8_t>& b, std::size_t off, std::uint64_t v, std::size_t bytes) {
  for (std::size_t i = 0; i < bytes; ++i) b[off + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

MarkerPacket ThreeMarkers() {
  MarkerPacket p;
  p.frame = 0x0102030405060708ull;
  p.timestamp = 12.5;
  p.Add(0.1f, -0.2f, 0.3f, true);
  p.Add(1.0f, 2.0f, 3.0f, false);
  p.Add(-1.5f, 0.0f, 0.25f, true);
  return p;
}

// The layout of the header comment, checked byte by byte on an encoded datagram.
TEST(MarkerPacket, FieldOffsetsMatchTheDocumentedLayout) {
  EXPECT_EQ(kMarkerMagicOffset, 0u);
  EXPECT_EQ(kMarkerVersionOffset, 4u);
  EXPECT_EQ(kMarkerCountOffset, 6u);
  EXPECT_EQ(kMarkerFrameOffset, 8u);
  EXPECT_EQ(kMarkerTimestampOffset, 16u);
  EXPECT_EQ(MarkerPositionOffset(0), 24u);
  EXPECT_EQ(MarkerPositionOffset(2), 48u);
  EXPECT_EQ(MarkerVisibilityOffset(3), 60u);
  EXPECT_EQ(MarkerPacketSize(3), 61u);
  EXPECT_EQ(MarkerPacketSize(16), 24u + 192u + 2u);
  EXPECT_EQ(MarkerPacketSize(17), 24u + 204u + 3u);

  const auto b = Encode(ThreeMarkers());
  ASSERT_EQ(b.size(), 61u);
  EXPECT_EQ(std::vector<std::uint8_t>(b.begin(), b.begin() + 4),
            (std::vector<std::uint8_t>{'D', 'A', 'C', 'M'}));
  EXPECT_EQ(Le(b, 4, 2), 1u);  // version
  EXPECT_EQ(Le(b, 6, 2), 3u);  // count
  EXPECT_EQ(b[8], 0x08);       // frame, little-endian
  EXPECT_EQ(b[15], 0x01);
  EXPECT_EQ(Le(b, 8, 8), 0x0102030405060708ull);
  EXPECT_EQ(Le(b, 16, 8), std::bit_cast<std::uint64_t>(12.5));
  EXPECT_EQ(Le(b, 24, 4), std::bit_cast<std::uint32_t>(0.1f));   // marker 0 x
  EXPECT_EQ(Le(b, 28, 4), std::bit_cast<std::uint32_t>(-0.2f));  // marker 0 y
  EXPECT_EQ(Le(b, 44, 4), std::bit_cast<std::uint32_t>(3.0f));   // marker 1 z
  EXPECT_EQ(Le(b, 48, 4), std::bit_cast<std::uint32_t>(-1.5f));  // marker 2 x
  EXPECT_EQ(b[60], 0b101);                                       // visible: 0 and 2
}

TEST(MarkerPacket, VisibilityBitsGoLsbFirstAcrossBytes) {
  MarkerPacket p;
  for (int i = 0; i < 11; ++i) p.Add(0, 0, 0, i == 0 || i == 7 || i == 8 || i == 10);
  const auto b = Encode(p);
  ASSERT_EQ(b.size(), MarkerPacketSize(11));
  EXPECT_EQ(b[MarkerVisibilityOffset(11)], 0x81);
  EXPECT_EQ(b[MarkerVisibilityOffset(11) + 1], 0x05);
  EXPECT_EQ(p.num_visible(), 4u);
}

TEST(MarkerPacket, EmptyFrameIsTheHeaderOnly) {
  MarkerPacket p;
  p.frame = 9;
  const auto b = Encode(p);
  EXPECT_EQ(b.size(), kMarkerHeaderSize);
  const auto d = DecodeMarkerPacket(b);
  ASSERT_TRUE(d.ok()) << d.error().Message();
  EXPECT_EQ(d.value().count, 0u);
  EXPECT_EQ(d.value().frame, 9u);
}

RC_GTEST_PROP(MarkerPacket, DecodeEncodeRoundTrip, ()) {
  const MarkerPacket p = *ArbitraryValidPacket();
  const auto bytes = Encode(p);
  RC_ASSERT(bytes.size() == MarkerPacketSize(p.count));
  const auto d = DecodeMarkerPacket(bytes);
  RC_ASSERT(d.ok());
  RC_ASSERT(d.value() == p);
  RC_ASSERT(Encode(d.value()) == bytes);
  // Entries beyond the count are zero in a decoded packet.
  for (std::size_t i = p.count; i < kMaxMarkers; ++i) {
    RC_ASSERT(!d.value().visible[i]);
    RC_ASSERT(d.value().positions[i][0] == 0.0f);
  }
}

RC_GTEST_PROP(MarkerPacket, EveryTruncationOrExtensionIsASizeError, ()) {
  const MarkerPacket p = *ArbitraryValidPacket();
  auto bytes = Encode(p);
  const auto cut = *rc::gen::inRange<std::size_t>(1, bytes.size() + 1);
  const bool extend = *rc::gen::arbitrary<bool>();
  if (extend) {
    bytes.resize(bytes.size() + cut, 0);
  } else {
    bytes.resize(bytes.size() - cut);
  }
  const auto d = DecodeMarkerPacket(bytes);
  RC_ASSERT(!d.ok());
  const Code expected = bytes.size() < kMarkerHeaderSize ? Code::kTooShort : Code::kSizeMismatch;
  RC_ASSERT(d.error().code == expected);
  RC_ASSERT(d.error().actual == bytes.size());
}

RC_GTEST_PROP(MarkerPacket, AnyNonFiniteCoordinateIsRejectedNamingIt, ()) {
  MarkerPacket p = *ArbitraryValidPacket();
  RC_PRE(p.count > 0);
  const auto i = *rc::gen::inRange<std::size_t>(0, p.count);
  const auto k = *rc::gen::inRange<std::size_t>(0, 3);
  const float bad = *rc::gen::element(std::numeric_limits<float>::quiet_NaN(),
                                      std::numeric_limits<float>::infinity(),
                                      -std::numeric_limits<float>::infinity());
  p.positions[i][k] = bad;
  const auto d = DecodeMarkerPacket(Encode(p));
  RC_ASSERT(!d.ok());
  RC_ASSERT(d.error().code == Code::kNonFinite);
  // The first non-finite value in wire order is the one we wrote (the rest are finite).
  RC_ASSERT(d.error().marker == static_cast<int>(i));
  RC_ASSERT(d.error().axis == static_cast<int>(k));
  RC_ASSERT(d.error().byte_offset == MarkerPositionOffset(i) + 4 * k);
}

RC_GTEST_PROP(MarkerPacket, AcceptedBytesReencodeIdentically, ()) {
  // Random bytes behind a valid header: whatever is accepted is canonical.
  const auto n = *rc::gen::inRange<std::size_t>(0, 12);
  auto bytes = Encode([&] {
    MarkerPacket p;
    for (std::size_t i = 0; i < n; ++i) p.Add(0, 0, 0);
    return p;
  }());
  for (std::size_t j = kMarkerFrameOffset; j < bytes.size(); ++j) {
    bytes[j] = *rc::gen::arbitrary<std::uint8_t>();
  }
  const auto d = DecodeMarkerPacket(bytes);
  if (d.ok()) {
    RC_ASSERT(Encode(d.value()) == bytes);
  } else {
    RC_ASSERT(d.error().code == Code::kNonFinite || d.error().code == Code::kVisibilityPadding);
    RC_ASSERT(d.error().byte_offset < bytes.size());
  }
}

TEST(MarkerPacket, RejectsTooShortDatagrams) {
  for (std::size_t size : {std::size_t{0}, std::size_t{1}, std::size_t{23}}) {
    const std::vector<std::uint8_t> b(size, 0);
    const auto d = DecodeMarkerPacket(b);
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.error().code, Code::kTooShort);
    EXPECT_EQ(d.error().actual, size);
    EXPECT_EQ(d.error().expected, 24u);
  }
  EXPECT_THAT(DecodeMarkerPacket(std::vector<std::uint8_t>(5)).error().Message(),
              HasSubstr("5 bytes, expected 24"));
}

TEST(MarkerPacket, RejectsBadMagic) {
  auto b = Encode(ThreeMarkers());
  b[3] = 'X';
  const auto d = DecodeMarkerPacket(b);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, Code::kBadMagic);
  EXPECT_EQ(d.error().byte_offset, 0u);
  EXPECT_EQ(d.error().expected, 0x4D434144u);
  EXPECT_THAT(d.error().Message(), HasSubstr("bad magic"));
}

TEST(MarkerPacket, RejectsOtherVersions) {
  auto b = Encode(ThreeMarkers());
  PutLe(b, kMarkerVersionOffset, 2, 2);
  const auto d = DecodeMarkerPacket(b);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, Code::kUnsupportedVersion);
  EXPECT_EQ(d.error().actual, 2u);
  EXPECT_EQ(d.error().expected, 1u);
  EXPECT_EQ(d.error().byte_offset, 4u);
  EXPECT_THAT(d.error().Message(), HasSubstr("unsupported version 2"));
}

TEST(MarkerPacket, RejectsCountsOverTheLimit) {
  // Over the protocol's limit: the count is checked before the size.
  std::vector<std::uint8_t> b = Encode(MarkerPacket{});
  PutLe(b, kMarkerCountOffset, kMaxMarkers + 1, 2);
  auto d = DecodeMarkerPacket(b);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, Code::kTooManyMarkers);
  EXPECT_EQ(d.error().actual, kMaxMarkers + 1);
  EXPECT_EQ(d.error().expected, kMaxMarkers);
  // Over a receiver's own limit, with a correctly sized datagram.
  const auto three = Encode(ThreeMarkers());
  d = DecodeMarkerPacket(three, 2);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, Code::kTooManyMarkers);
  EXPECT_EQ(d.error().expected, 2u);
  EXPECT_THAT(d.error().Message(), HasSubstr("3 markers at byte 6, limit 2"));
  EXPECT_TRUE(DecodeMarkerPacket(three, 3).ok());
  EXPECT_TRUE(DecodeMarkerPacket(three, 100000).ok());  // capped at kMaxMarkers
}

TEST(MarkerPacket, RejectsSizeNotMatchingTheCount) {
  auto b = Encode(ThreeMarkers());
  PutLe(b, kMarkerCountOffset, 2, 2);  // says 2 markers, carries 3
  const auto d = DecodeMarkerPacket(b);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, Code::kSizeMismatch);
  EXPECT_EQ(d.error().expected, MarkerPacketSize(2));
  EXPECT_EQ(d.error().actual, 61u);
  EXPECT_THAT(d.error().Message(), HasSubstr("61 bytes, expected 49"));
}

TEST(MarkerPacket, RejectsNonFiniteTimestamp) {
  MarkerPacket p = ThreeMarkers();
  p.timestamp = std::numeric_limits<double>::infinity();
  const auto d = DecodeMarkerPacket(Encode(p));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, Code::kNonFinite);
  EXPECT_EQ(d.error().byte_offset, kMarkerTimestampOffset);
  EXPECT_EQ(d.error().marker, -1);
  EXPECT_THAT(d.error().Message(), HasSubstr("timestamp at byte 16"));
}

TEST(MarkerPacket, RejectsNonFiniteCoordinateNamingMarkerAndAxis) {
  MarkerPacket p = ThreeMarkers();
  p.positions[1][1] = std::numeric_limits<float>::quiet_NaN();  // invisible, still rejected
  const auto d = DecodeMarkerPacket(Encode(p));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, Code::kNonFinite);
  EXPECT_EQ(d.error().marker, 1);
  EXPECT_EQ(d.error().axis, 1);
  EXPECT_EQ(d.error().byte_offset, 40u);
  EXPECT_THAT(d.error().Message(), HasSubstr("marker 1 y at byte 40"));
}

TEST(MarkerPacket, RejectsSetPaddingBits) {
  auto b = Encode(ThreeMarkers());
  b[60] |= 0x10;  // bit of "marker 4" in a 3-marker datagram
  const auto d = DecodeMarkerPacket(b);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, Code::kVisibilityPadding);
  EXPECT_EQ(d.error().byte_offset, 60u);
  EXPECT_EQ(d.error().marker, 4);
  EXPECT_THAT(d.error().Message(), HasSubstr("unused visibility bit"));
}

TEST(MarkerPacket, ChecksRunInTheOrderOfTheErrorCodes) {
  // Bad magic AND bad version AND wrong size: the magic is reported.
  std::vector<std::uint8_t> b(30, 0xFF);
  EXPECT_EQ(DecodeMarkerPacket(b).error().code, Code::kBadMagic);
  auto v = Encode(ThreeMarkers());
  PutLe(v, kMarkerVersionOffset, 7, 2);
  v.push_back(0);
  EXPECT_EQ(DecodeMarkerPacket(v).error().code, Code::kUnsupportedVersion);
}

TEST(MarkerPacket, EncodeRefusesProgrammingErrors) {
  MarkerPacket p = ThreeMarkers();
  std::vector<std::uint8_t> small(MarkerPacketSize(3) - 1);
  EXPECT_THROW(Encode(p, small), std::invalid_argument);
  p.count = kMaxMarkers + 1;
  EXPECT_THROW(Encode(p), std::invalid_argument);
  MarkerPacket full;
  for (std::size_t i = 0; i < kMaxMarkers; ++i) full.Add(0, 0, 0);
  EXPECT_THROW(full.Add(0, 0, 0), std::length_error);
  EXPECT_EQ(Encode(full).size(), kMaxMarkerPacketSize);
}

// ---- version 2: the authenticated datagram ----

MarkerKey TestKey(std::uint8_t seed) {
  std::array<std::uint8_t, MarkerKey::kSize> k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(seed + 7 * i);
  return MarkerKey::FromBytes(k);
}

MarkerDecodeOptions V2Only(const MarkerKey& key) {
  MarkerDecodeOptions o;
  o.key = &key;
  return o;
}

TEST(MarkerPacket, Version2IsVersion1WithItsNumberAndATagOverEverythingBefore) {
  const MarkerKey key = TestKey(1);
  const MarkerPacket p = ThreeMarkers();
  const auto v1 = Encode(p);
  const auto v2 = Encode(p, key);
  ASSERT_EQ(v2.size(), 61u + 32u);
  EXPECT_EQ(AuthenticatedMarkerPacketSize(3), 93u);
  EXPECT_EQ(Le(v2, 4, 2), 2u);  // version
  // Bytes 0..60 are version 1's but for the version field; bytes 61..92 are the tag.
  for (std::size_t i = 0; i < v1.size(); ++i) {
    if (i == 4) continue;
    EXPECT_EQ(v2[i], v1[i]) << "byte " << i;
  }
  std::array<std::uint8_t, kMarkerTagSize> tag{};
  key.Sign(std::span<const std::uint8_t>(v2.data(), 61), tag);
  EXPECT_TRUE(std::equal(tag.begin(), tag.end(), v2.begin() + 61));
  const auto d = DecodeMarkerPacket(v2, V2Only(key));
  ASSERT_TRUE(d.ok()) << d.error().Message();
  EXPECT_EQ(d.value().version, kMarkerAuthenticatedVersion);
  EXPECT_EQ(d.value().frame, p.frame);
}

RC_GTEST_PROP(MarkerPacket, Version2RoundTrip, ()) {
  const MarkerKey key = TestKey(*rc::gen::arbitrary<std::uint8_t>());
  const MarkerPacket p = *ArbitraryValidPacket();
  const auto bytes = Encode(p, key);
  RC_ASSERT(bytes.size() == AuthenticatedMarkerPacketSize(p.count));
  const auto d = DecodeMarkerPacket(bytes, V2Only(key));
  RC_ASSERT(d.ok());
  MarkerPacket expected = p;
  expected.version = kMarkerAuthenticatedVersion;
  RC_ASSERT(d.value() == expected);
  RC_ASSERT(Encode(d.value(), key) == bytes);
}

RC_GTEST_PROP(MarkerPacket, AnySingleBitFlipOfAVersion2DatagramIsRejected, ()) {
  const MarkerKey key = TestKey(3);
  const MarkerPacket p = *ArbitraryValidPacket();
  auto bytes = Encode(p, key);
  const auto bit = *rc::gen::inRange<std::size_t>(0, 8 * bytes.size());
  bytes[bit / 8] = static_cast<std::uint8_t>(bytes[bit / 8] ^ (1u << (bit % 8)));
  const auto d = DecodeMarkerPacket(bytes, V2Only(key));
  RC_ASSERT(!d.ok());
  // A flip in the tag or the payload fails the tag; one in the magic, version or count fails
  // before it (the layout no longer says version 2 of this size).
  const std::size_t byte = bit / 8;
  if (byte >= kMarkerFrameOffset) RC_ASSERT(d.error().code == Code::kBadTag);
}

TEST(MarkerPacket, AForgedTagATruncatedTagAndAnotherKeyAreEachRefusedForTheirReason) {
  const MarkerKey key = TestKey(5);
  const auto good = Encode(ThreeMarkers(), key);
  auto forged = good;
  forged.back() ^= 0x01;
  auto d = DecodeMarkerPacket(forged, V2Only(key));
  EXPECT_EQ(d.error().code, Code::kBadTag);
  EXPECT_EQ(d.error().byte_offset, 61u);
  EXPECT_THAT(d.error().Message(), HasSubstr("tag does not verify"));
  EXPECT_THAT(d.error().Message(), HasSubstr("byte 61"));

  auto truncated = good;
  truncated.pop_back();
  d = DecodeMarkerPacket(truncated, V2Only(key));
  EXPECT_EQ(d.error().code, Code::kSizeMismatch);
  EXPECT_EQ(d.error().expected, 93u);
  EXPECT_EQ(d.error().actual, 92u);

  const MarkerKey other = TestKey(6);
  EXPECT_EQ(DecodeMarkerPacket(good, V2Only(other)).error().code, Code::kBadTag);

  // A tag that verifies is checked before the content: a NaN under a good tag is kNonFinite.
  MarkerPacket nan = ThreeMarkers();
  nan.positions[1][2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(DecodeMarkerPacket(Encode(nan, key), V2Only(key)).error().code, Code::kNonFinite);
  // … and under a bad tag it is kBadTag: nothing past the header is read before the tag verifies.
  auto nan_forged = Encode(nan, key);
  nan_forged.back() ^= 0x80;
  EXPECT_EQ(DecodeMarkerPacket(nan_forged, V2Only(key)).error().code, Code::kBadTag);
}

TEST(MarkerPacket, WhichVersionsADecoderTakesIsItsOptions) {
  const MarkerKey key = TestKey(9);
  const auto v1 = Encode(ThreeMarkers());
  const auto v2 = Encode(ThreeMarkers(), key);
  // With a key only: version 1 is refused as unauthenticated.
  auto d = DecodeMarkerPacket(v1, V2Only(key));
  EXPECT_EQ(d.error().code, Code::kUnauthenticated);
  EXPECT_EQ(d.error().byte_offset, kMarkerVersionOffset);
  EXPECT_THAT(d.error().Message(), HasSubstr("unauthenticated version 1"));
  // Without a key (the default overloads): version 2 is an unsupported version.
  d = DecodeMarkerPacket(v2);
  EXPECT_EQ(d.error().code, Code::kUnsupportedVersion);
  EXPECT_EQ(d.error().actual, 2u);
  // Both, explicitly.
  MarkerDecodeOptions both = V2Only(key);
  both.accept_unauthenticated = true;
  EXPECT_TRUE(DecodeMarkerPacket(v1, both).ok());
  EXPECT_TRUE(DecodeMarkerPacket(v2, both).ok());
  // Neither: nothing.
  EXPECT_FALSE(DecodeMarkerPacket(v1, MarkerDecodeOptions{}).ok());
  EXPECT_FALSE(DecodeMarkerPacket(v2, MarkerDecodeOptions{}).ok());
  // A downgrade (version rewritten to 1, tag stripped) is a version 1 datagram: refused.
  auto downgraded = v2;
  downgraded.resize(v1.size());
  PutLe(downgraded, kMarkerVersionOffset, 1, 2);
  EXPECT_EQ(DecodeMarkerPacket(downgraded, V2Only(key)).error().code, Code::kUnauthenticated);
}

TEST(MarkerPacket, Version2EncodeNeedsTheKeyedOverload) {
  MarkerPacket p = ThreeMarkers();
  p.version = kMarkerAuthenticatedVersion;
  EXPECT_THROW(Encode(p), std::invalid_argument);
  const MarkerKey key = TestKey(2);
  std::vector<std::uint8_t> small(AuthenticatedMarkerPacketSize(3) - 1);
  EXPECT_THROW(Encode(p, key, small), std::invalid_argument);
  MarkerPacket full;
  for (std::size_t i = 0; i < kMaxMarkers; ++i) full.Add(0, 0, 0);
  EXPECT_EQ(Encode(full, key).size(), kMaxAuthenticatedMarkerPacketSize);
}

TEST(MarkerPacket, EveryCodeHasAName) {
  for (int c = 0; c < kNumMarkerDecodeErrorCodes; ++c) {
    EXPECT_NE(ToString(static_cast<Code>(c)), "unknown");
  }
}

}  // namespace
}  // namespace dac::hardware
