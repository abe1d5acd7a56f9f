#pragma once
/// Marker stream datagram — tracked marker positions over UDP, as the paper streamed the
/// Optotrak's markers on the phantom to the controller (Petersen & Rodriguez y Baena, §III.D).
/// One datagram carries one frame of the tracker. Everything is little-endian; floats are
/// IEEE-754. Version 1 layout (N = marker count, V = ⌈N / 8⌉):
///
///   offset      size  type       field
///   0           4     u8[4]      magic "DACM" (0x44 0x41 0x43 0x4D; as a LE u32 0x4D434144)
///   4           2     u16        version = 1
///   6           2     u16        N, the marker count, 0 ≤ N ≤ kMaxMarkers (256)
///   8           8     u64        frame number (the sender's counter, increasing by 1 per frame)
///   16          8     f64        timestamp, s, on the SENDER's clock (e.g. the tracker's)
///   24          12 N  f32[N][3]  marker i at 24 + 12 i: x, y, z in metres
///   24 + 12 N   V     u8[V]      visibility bitset: marker i is visible iff bit (i mod 8) (LSB
///                                first) of byte ⌊i / 8⌋ is 1; the 8V − N unused high bits are 0
///   total       24 + 12 N + V bytes (N = 2: 49 bytes; N = 119 is the most that fits one
///               1500-byte Ethernet frame unfragmented; N = 256: 3128 bytes)
///
/// Every position must be finite, visible or not: a sender writes 0 (or the last known position)
/// for an invisible marker and clears its visibility bit, never NaN. (The Optotrak reports a
/// missing marker as −3.7e28, which is finite: a sender must translate it into "invisible".)
/// The timestamp must be finite.
///
/// Version 2, the authenticated stream: the version 1 layout with version = 2, followed by a
/// 32-byte message authentication code over everything before it (bytes 0 .. 24 + 12 N + V − 1):
///
///   0           24 + 12 N + V   as version 1, with version = 2 at byte 4
///   24 + 12 N + V   32  u8[32]  tag = crypto_auth(key, bytes 0 .. 24 + 12 N + V − 1), libsodium's
///                               HMAC-SHA-512-256 (hardware/markers/marker_key.h)
///   total       24 + 12 N + V + 32 bytes (N = 2: 81 bytes; N = 256: 3160 bytes)
///
/// The tag covers the version field too, so a version 2 datagram cut down to version 1 (tag
/// stripped, version rewritten) is a version 1 datagram, refused by a receiver that requires
/// version 2. Frame numbers are inside the tag: they are the replay guard (MarkerReceiver).
///
/// Contract (as the FRI codec, hardware/fri/fri_packet.h):
///  - Encode() writes the packet as it is; it never allocates (the span overload) and throws
///    std::invalid_argument only for a programming error (N > kMaxMarkers, buffer too small).
///  - DecodeMarkerPacket() is a pure function bytes → packet or MarkerDecodeError: it never
///    throws and never allocates, checks in the order of the error codes below, and accepts
///    exactly what Encode() produces from a valid packet: Encode(Decode(bytes)) == bytes (with
///    the same key for version 2). Which versions it accepts is MarkerDecodeOptions': version 1
///    when accept_unauthenticated, version 2 when it has a key. The tag is verified (constant
///    time) before any field past the header is read: a datagram whose tag fails is kBadTag,
///    whatever it holds. The overloads without options accept version 1 only.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "dac/hardware/markers/marker_key.h"

namespace dac::hardware {

inline constexpr std::array<std::uint8_t, 4> kMarkerMagic = {0x44, 0x41, 0x43, 0x4D};  // "DACM"
inline constexpr std::uint16_t kMarkerProtocolVersion = 1;       ///< no authentication
inline constexpr std::uint16_t kMarkerAuthenticatedVersion = 2;  ///< followed by a 32-byte tag
inline constexpr std::size_t kMarkerTagSize = MarkerKey::kTagSize;
inline constexpr std::size_t kMaxMarkers = 256;

// Byte offsets of the layout above.
inline constexpr std::size_t kMarkerMagicOffset = 0;
inline constexpr std::size_t kMarkerVersionOffset = 4;
inline constexpr std::size_t kMarkerCountOffset = 6;
inline constexpr std::size_t kMarkerFrameOffset = 8;
inline constexpr std::size_t kMarkerTimestampOffset = 16;
inline constexpr std::size_t kMarkerHeaderSize = 24;
inline constexpr std::size_t kMarkerPositionsOffset = kMarkerHeaderSize;
inline constexpr std::size_t kMarkerBytesPerPosition = 12;

/// Offset of marker i's x coordinate.
constexpr std::size_t MarkerPositionOffset(std::size_t i) {
  return kMarkerPositionsOffset + kMarkerBytesPerPosition * i;
}
/// Offset of the visibility bitset of an N-marker datagram.
constexpr std::size_t MarkerVisibilityOffset(std::size_t n) { return MarkerPositionOffset(n); }
/// Bytes of the visibility bitset of an N-marker datagram.
constexpr std::size_t MarkerVisibilityBytes(std::size_t n) { return (n + 7) / 8; }
/// Size of an N-marker datagram.
constexpr std::size_t MarkerPacketSize(std::size_t n) {
  return MarkerVisibilityOffset(n) + MarkerVisibilityBytes(n);
}
inline constexpr std::size_t kMaxMarkerPacketSize = MarkerPacketSize(kMaxMarkers);
/// Size of an N-marker version 2 datagram (the tag after the version 1 layout).
constexpr std::size_t AuthenticatedMarkerPacketSize(std::size_t n) {
  return MarkerPacketSize(n) + kMarkerTagSize;
}
inline constexpr std::size_t kMaxAuthenticatedMarkerPacketSize =
    AuthenticatedMarkerPacketSize(kMaxMarkers);

static_assert(kMarkerVersionOffset == kMarkerMagicOffset + kMarkerMagic.size());
static_assert(kMarkerCountOffset == kMarkerVersionOffset + sizeof(std::uint16_t));
static_assert(kMarkerFrameOffset == kMarkerCountOffset + sizeof(std::uint16_t));
static_assert(kMarkerTimestampOffset == kMarkerFrameOffset + sizeof(std::uint64_t));
static_assert(kMarkerHeaderSize == kMarkerTimestampOffset + sizeof(double));
static_assert(kMarkerTimestampOffset % 8 == 0, "the f64 timestamp is naturally aligned");
static_assert(kMarkerBytesPerPosition == 3 * sizeof(float));
static_assert(sizeof(float) == 4 && sizeof(double) == 8, "IEEE-754 binary32/binary64");
static_assert(MarkerPacketSize(0) == 24 && MarkerPacketSize(1) == 37 && MarkerPacketSize(2) == 49);
static_assert(MarkerPacketSize(8) == 24 + 96 + 1 && MarkerPacketSize(9) == 24 + 108 + 2);
static_assert(kMaxMarkerPacketSize == 3128);
static_assert(AuthenticatedMarkerPacketSize(2) == 81 && kMaxAuthenticatedMarkerPacketSize == 3160);
static_assert(MarkerPacketSize(119) <= 1472 && MarkerPacketSize(120) > 1472,
              "119 markers fit one Ethernet frame (1500 − 20 IP − 8 UDP bytes)");
static_assert(kMaxMarkers <= 0xFFFF, "the count is a u16");
static_assert(kMaxMarkerPacketSize <= 65507, "a UDP datagram over IPv4 holds at most 65507 bytes");

/// One frame of the marker stream. Entries at and beyond `count` are not part of the packet
/// (operator== ignores them; the value-returning DecodeMarkerPacket leaves them zero).
struct MarkerPacket {
  std::uint16_t version = kMarkerProtocolVersion;
  std::uint64_t frame = 0;
  double timestamp = 0;  ///< s, sender's clock
  std::size_t count = 0;
  std::array<std::array<float, 3>, kMaxMarkers> positions{};  ///< m
  std::array<bool, kMaxMarkers> visible{};

  /// Appends a marker (throws std::length_error beyond kMaxMarkers).
  void Add(float x, float y, float z, bool is_visible = true);
  std::size_t num_visible() const;
  friend bool operator==(const MarkerPacket& a, const MarkerPacket& b);
};

enum class MarkerDecodeErrorCode {
  kTooShort,            ///< fewer than the 24 header bytes (includes an empty datagram)
  kBadMagic,            ///< bytes 0..3 are not "DACM"
  kUnsupportedVersion,  ///< a version the decoder does not take (2 without a key, or not 1/2)
  kUnauthenticated,     ///< version 1 (no tag) where only version 2 is accepted
  kTooManyMarkers,      ///< N above the decoder's limit (≤ kMaxMarkers)
  kSizeMismatch,        ///< datagram size ≠ 24 + 12 N + ⌈N/8⌉ (+ 32 in version 2; includes
                        ///< truncated datagrams and truncated tags)
  kBadTag,              ///< version 2 whose tag does not verify (forged, altered, other key)
  kNonFinite,           ///< NaN or ±Inf in the timestamp or a coordinate
  kVisibilityPadding,   ///< an unused bit of the visibility bitset is set
};
inline constexpr int kNumMarkerDecodeErrorCodes = 9;
std::string_view ToString(MarkerDecodeErrorCode code);

/// Why a datagram was rejected. Holds no heap memory; Message() formats it (allocates).
struct MarkerDecodeError {
  MarkerDecodeErrorCode code = MarkerDecodeErrorCode::kTooShort;
  std::size_t byte_offset = 0;  ///< offset of the offending value (0 for a size error)
  int marker = -1;              ///< marker index (kNonFinite, kVisibilityPadding), −1 otherwise
  int axis = -1;                ///< 0..2 = x, y, z for a coordinate, −1 otherwise
  std::uint64_t expected = 0;   ///< expected size / version / limit / 0 for padding bits
  std::uint64_t actual = 0;     ///< what the datagram held (raw bits for a float)
  /// e.g. "marker datagram: non-finite value in marker 3 y at byte 64 (bits 0x7fc00000)"
  std::string Message() const;
};

class MarkerDecodeResult {
 public:
  MarkerDecodeResult(const MarkerPacket& p) : v_(p) {}       // NOLINT(google-explicit-constructor)
  MarkerDecodeResult(const MarkerDecodeError& e) : v_(e) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  /// Precondition ok().
  const MarkerPacket& value() const { return std::get<0>(v_); }
  /// Precondition !ok().
  const MarkerDecodeError& error() const { return std::get<1>(v_); }

 private:
  std::variant<MarkerPacket, MarkerDecodeError> v_;
};

/// Which datagrams a decode accepts.
struct MarkerDecodeOptions {
  std::size_t max_markers = kMaxMarkers;  ///< kTooManyMarkers above (capped at kMaxMarkers)
  const MarkerKey* key = nullptr;         ///< version 2 is accepted, verified with it; null: not
  bool accept_unauthenticated = false;    ///< version 1 is accepted
};

/// Writes a version 1 datagram, MarkerPacketSize(p.count) bytes, into `out` and returns that size.
/// Throws std::invalid_argument if p.count > kMaxMarkers, p.version is not 1 (version 2 needs
/// the overload with a key) or `out` is too small.
std::size_t Encode(const MarkerPacket& p, std::span<std::uint8_t> out);
std::vector<std::uint8_t> Encode(const MarkerPacket& p);
/// Writes a version 2 datagram (whatever p.version says), AuthenticatedMarkerPacketSize(p.count)
/// bytes, the tag computed with `key`, and returns that size; throws as above. No allocation.
std::size_t Encode(const MarkerPacket& p, const MarkerKey& key, std::span<std::uint8_t> out);
std::vector<std::uint8_t> Encode(const MarkerPacket& p, const MarkerKey& key);

/// Decodes one datagram; `max_markers` (≤ kMaxMarkers, larger values are taken as kMaxMarkers)
/// is the receiver's limit on N (kTooManyMarkers above it).
MarkerDecodeResult DecodeMarkerPacket(std::span<const std::uint8_t> bytes,
                                      std::size_t max_markers = kMaxMarkers);
/// The same, writing into `out` (no copy of the 3 KB packet). Returns true on success; on
/// failure returns false, fills `*error` and leaves `*out` unspecified.
bool DecodeMarkerPacket(std::span<const std::uint8_t> bytes, std::size_t max_markers,
                        MarkerPacket* out, MarkerDecodeError* error);
/// Version 1 and/or 2 as `options` say (the overloads above: version 1 only).
MarkerDecodeResult DecodeMarkerPacket(std::span<const std::uint8_t> bytes,
                                      const MarkerDecodeOptions& options);
bool DecodeMarkerPacket(std::span<const std::uint8_t> bytes, const MarkerDecodeOptions& options,
                        MarkerPacket* out, MarkerDecodeError* error);

}  // namespace dac::hardware
