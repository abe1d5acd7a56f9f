#include "dac/hardware/markers/marker_packet.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace dac::hardware {
namespace {

// ---- little-endian scalars, byte by byte (independent of the host byte order) ----

template <class U>
void PutLe(U bits, std::uint8_t* out) {
  for (std::size_t i = 0; i < sizeof(U); ++i) {
    out[i] = static_cast<std::uint8_t>((bits >> (8 * i)) & 0xFFu);
  }
}

template <class U>
U GetLe(const std::uint8_t* in) {
  U bits = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) bits |= static_cast<U>(in[i]) << (8 * i);
  return bits;
}

bool Fail(MarkerDecodeError* error, MarkerDecodeErrorCode code, std::size_t offset,
          std::uint64_t expected, std::uint64_t actual, int marker = -1, int axis = -1) {
  if (error != nullptr) {
    error->code = code;
    error->byte_offset = offset;
    error->expected = expected;
    error->actual = actual;
    error->marker = marker;
    error->axis = axis;
  }
  return false;
}

}  // namespace

void MarkerPacket::Add(float x, float y, float z, bool is_visible) {
  if (count >= kMaxMarkers) {
    throw std::length_error("MarkerPacket::Add: a packet holds at most " +
                            std::to_string(kMaxMarkers) + " markers");
  }
  positions[count] = {x, y, z};
  visible[count] = is_visible;
  ++count;
}

std::size_t MarkerPacket::num_visible() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < count && i < kMaxMarkers; ++i) n += visible[i] ? 1 : 0;
  return n;
}

bool operator==(const MarkerPacket& a, const MarkerPacket& b) {
  if (a.version != b.version || a.frame != b.frame || a.count != b.count) return false;
  if (std::bit_cast<std::uint64_t>(a.timestamp) != std::bit_cast<std::uint64_t>(b.timestamp)) {
    return false;
  }
  for (std::size_t i = 0; i < a.count && i < kMaxMarkers; ++i) {
    if (a.visible[i] != b.visible[i]) return false;
    for (std::size_t k = 0; k < 3; ++k) {
      if (std::bit_cast<std::uint32_t>(a.positions[i][k]) !=
          std::bit_cast<std::uint32_t>(b.positions[i][k])) {
        return false;
      }
    }
  }
  return true;
}

std::string_view ToString(MarkerDecodeErrorCode code) {
  switch (code) {
    case MarkerDecodeErrorCode::kTooShort:
      return "datagram shorter than the header";
    case MarkerDecodeErrorCode::kBadMagic:
      return "bad magic";
    case MarkerDecodeErrorCode::kUnsupportedVersion:
      return "unsupported version";
    case MarkerDecodeErrorCode::kUnauthenticated:
      return "unauthenticated version 1 where version 2 (authenticated) is required";
    case MarkerDecodeErrorCode::kTooManyMarkers:
      return "marker count over the limit";
    case MarkerDecodeErrorCode::kSizeMismatch:
      return "datagram size does not match the marker count";
    case MarkerDecodeErrorCode::kBadTag:
      return "authentication tag does not verify";
    case MarkerDecodeErrorCode::kNonFinite:
      return "non-finite value";
    case MarkerDecodeErrorCode::kVisibilityPadding:
      return "unused visibility bit set";
  }
  return "unknown";
}

std::string MarkerDecodeError::Message() const {
  // snprintf only (GCC 12 raises a false -Wrestrict on chained std::string +).
  const std::string_view what = ToString(code);
  const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  const int w = static_cast<int>(what.size());
  char buf[256];
  switch (code) {
    case MarkerDecodeErrorCode::kTooShort:
    case MarkerDecodeErrorCode::kSizeMismatch:
      std::snprintf(buf, sizeof buf, "marker datagram: %.*s: %llu bytes, expected %llu", w,
                    what.data(), u(actual), u(expected));
      break;
    case MarkerDecodeErrorCode::kBadMagic:
      std::snprintf(buf, sizeof buf,
                    "marker datagram: %.*s at byte 0: 0x%08llx, expected 0x%08llx (\"DACM\")", w,
                    what.data(), u(actual), u(expected));
      break;
    case MarkerDecodeErrorCode::kUnsupportedVersion:
      std::snprintf(buf, sizeof buf, "marker datagram: %.*s %llu at byte %llu, expected %llu", w,
                    what.data(), u(actual), u(byte_offset), u(expected));
      break;
    case MarkerDecodeErrorCode::kUnauthenticated:
      std::snprintf(buf, sizeof buf, "marker datagram: %.*s (version at byte %llu)", w, what.data(),
                    u(byte_offset));
      break;
    case MarkerDecodeErrorCode::kBadTag:
      std::snprintf(buf, sizeof buf,
                    "marker datagram: %.*s (tag at byte %llu: forged, altered or another key)", w,
                    what.data(), u(byte_offset));
      break;
    case MarkerDecodeErrorCode::kTooManyMarkers:
      std::snprintf(buf, sizeof buf, "marker datagram: %.*s: %llu markers at byte %llu, limit %llu",
                    w, what.data(), u(actual), u(byte_offset), u(expected));
      break;
    case MarkerDecodeErrorCode::kNonFinite:
      if (marker < 0) {
        std::snprintf(buf, sizeof buf,
                      "marker datagram: %.*s in the timestamp at byte %llu "
                      "(bits 0x%016llx)",
                      w, what.data(), u(byte_offset), u(actual));
      } else {
        std::snprintf(buf, sizeof buf,
                      "marker datagram: %.*s in marker %d %c at byte %llu (bits 0x%08llx)", w,
                      what.data(), marker, "xyz"[axis >= 0 && axis < 3 ? axis : 0], u(byte_offset),
                      u(actual));
      }
      break;
    case MarkerDecodeErrorCode::kVisibilityPadding:
      std::snprintf(buf, sizeof buf,
                    "marker datagram: %.*s (bit of marker %d) in byte %llu (value 0x%02llx)", w,
                    what.data(), marker, u(byte_offset), u(actual));
      break;
    default:
      std::snprintf(buf, sizeof buf, "marker datagram: %.*s", w, what.data());
  }
  return buf;
}

namespace {

void CheckCount(const MarkerPacket& p) {
  if (p.count > kMaxMarkers) {
    throw std::invalid_argument("Encode(MarkerPacket): " + std::to_string(p.count) +
                                " markers, at most " + std::to_string(kMaxMarkers));
  }
}

/// The version 1 layout with `version` in its field; `out` holds MarkerPacketSize(p.count) bytes.
void EncodeBody(const MarkerPacket& p, std::uint16_t version, std::span<std::uint8_t> out) {
  std::uint8_t* b = out.data();
  for (std::size_t i = 0; i < kMarkerMagic.size(); ++i) b[kMarkerMagicOffset + i] = kMarkerMagic[i];
  PutLe<std::uint16_t>(version, b + kMarkerVersionOffset);
  PutLe<std::uint16_t>(static_cast<std::uint16_t>(p.count), b + kMarkerCountOffset);
  PutLe<std::uint64_t>(p.frame, b + kMarkerFrameOffset);
  PutLe<std::uint64_t>(std::bit_cast<std::uint64_t>(p.timestamp), b + kMarkerTimestampOffset);
  for (std::size_t i = 0; i < p.count; ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      PutLe<std::uint32_t>(std::bit_cast<std::uint32_t>(p.positions[i][k]),
                           b + MarkerPositionOffset(i) + 4 * k);
    }
  }
  std::uint8_t* vis = b + MarkerVisibilityOffset(p.count);
  for (std::size_t j = 0; j < MarkerVisibilityBytes(p.count); ++j) vis[j] = 0;
  for (std::size_t i = 0; i < p.count; ++i) {
    if (p.visible[i]) vis[i / 8] = static_cast<std::uint8_t>(vis[i / 8] | (1u << (i % 8)));
  }
}

void CheckBuffer(std::size_t have, std::size_t need) {
  if (have < need) {
    throw std::invalid_argument("Encode(MarkerPacket): buffer of " + std::to_string(have) +
                                " bytes, the datagram needs " + std::to_string(need));
  }
}

}  // namespace

std::size_t Encode(const MarkerPacket& p, std::span<std::uint8_t> out) {
  CheckCount(p);
  if (p.version != kMarkerProtocolVersion) {
    throw std::invalid_argument("Encode(MarkerPacket): version " + std::to_string(p.version) +
                                " without a key; version 2 is Encode(packet, key, out)");
  }
  const std::size_t size = MarkerPacketSize(p.count);
  CheckBuffer(out.size(), size);
  EncodeBody(p, kMarkerProtocolVersion, out);
  return size;
}

std::vector<std::uint8_t> Encode(const MarkerPacket& p) {
  CheckCount(p);
  std::vector<std::uint8_t> out(MarkerPacketSize(p.count));
  Encode(p, out);
  return out;
}

std::size_t Encode(const MarkerPacket& p, const MarkerKey& key, std::span<std::uint8_t> out) {
  CheckCount(p);
  const std::size_t body = MarkerPacketSize(p.count);
  const std::size_t size = AuthenticatedMarkerPacketSize(p.count);
  CheckBuffer(out.size(), size);
  EncodeBody(p, kMarkerAuthenticatedVersion, out);
  key.Sign(out.first(body), out.subspan(body).first<kMarkerTagSize>());
  return size;
}

std::vector<std::uint8_t> Encode(const MarkerPacket& p, const MarkerKey& key) {
  CheckCount(p);
  std::vector<std::uint8_t> out(AuthenticatedMarkerPacketSize(p.count));
  Encode(p, key, out);
  return out;
}

bool DecodeMarkerPacket(std::span<const std::uint8_t> bytes, std::size_t max_markers,
                        MarkerPacket* out, MarkerDecodeError* error) {
  return DecodeMarkerPacket(bytes, MarkerDecodeOptions{max_markers, nullptr, true}, out, error);
}

bool DecodeMarkerPacket(std::span<const std::uint8_t> bytes, const MarkerDecodeOptions& options,
                        MarkerPacket* out, MarkerDecodeError* error) {
  using Code = MarkerDecodeErrorCode;
  const std::size_t max_markers = options.max_markers;
  const std::size_t size = bytes.size();
  const std::uint8_t* b = bytes.data();
  if (size < kMarkerHeaderSize) return Fail(error, Code::kTooShort, 0, kMarkerHeaderSize, size);
  for (std::size_t i = 0; i < kMarkerMagic.size(); ++i) {
    if (b[kMarkerMagicOffset + i] != kMarkerMagic[i]) {
      return Fail(error, Code::kBadMagic, kMarkerMagicOffset,
                  GetLe<std::uint32_t>(kMarkerMagic.data()), GetLe<std::uint32_t>(b));
    }
  }
  const auto version = GetLe<std::uint16_t>(b + kMarkerVersionOffset);
  const bool authenticated = version == kMarkerAuthenticatedVersion && options.key != nullptr;
  if (version == kMarkerProtocolVersion && !options.accept_unauthenticated) {
    return Fail(error, options.key != nullptr ? Code::kUnauthenticated : Code::kUnsupportedVersion,
                kMarkerVersionOffset, kMarkerAuthenticatedVersion, version);
  }
  if (version != kMarkerProtocolVersion && !authenticated) {
    return Fail(error, Code::kUnsupportedVersion, kMarkerVersionOffset,
                options.key != nullptr ? kMarkerAuthenticatedVersion : kMarkerProtocolVersion,
                version);
  }
  const std::size_t limit = max_markers < kMaxMarkers ? max_markers : kMaxMarkers;
  const std::size_t n = GetLe<std::uint16_t>(b + kMarkerCountOffset);
  if (n > limit) return Fail(error, Code::kTooManyMarkers, kMarkerCountOffset, limit, n);
  const std::size_t expected_size =
      authenticated ? AuthenticatedMarkerPacketSize(n) : MarkerPacketSize(n);
  if (size != expected_size) return Fail(error, Code::kSizeMismatch, 0, expected_size, size);
  if (authenticated) {
    const std::size_t body = MarkerPacketSize(n);
    if (!options.key->Verify(bytes.first(body), bytes.subspan(body).first<kMarkerTagSize>())) {
      return Fail(error, Code::kBadTag, body, 0, 0);
    }
  }

  const auto ts_bits = GetLe<std::uint64_t>(b + kMarkerTimestampOffset);
  const double ts = std::bit_cast<double>(ts_bits);
  if (!std::isfinite(ts)) return Fail(error, Code::kNonFinite, kMarkerTimestampOffset, 0, ts_bits);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t off = MarkerPositionOffset(i) + 4 * k;
      const auto bits = GetLe<std::uint32_t>(b + off);
      const float v = std::bit_cast<float>(bits);
      if (!std::isfinite(v)) {
        return Fail(error, Code::kNonFinite, off, 0, bits, static_cast<int>(i),
                    static_cast<int>(k));
      }
      out->positions[i][k] = v;
    }
  }
  const std::size_t vis_off = MarkerVisibilityOffset(n);
  const std::size_t vis_bytes = MarkerVisibilityBytes(n);
  if (n % 8 != 0) {
    const std::uint8_t last = b[vis_off + vis_bytes - 1];
    const auto used = static_cast<std::uint8_t>((1u << (n % 8)) - 1u);
    if ((last & ~used & 0xFFu) != 0) {
      int first = static_cast<int>(n % 8);
      while (((last >> first) & 1u) == 0) ++first;
      return Fail(error, Code::kVisibilityPadding, vis_off + vis_bytes - 1, 0, last,
                  static_cast<int>((vis_bytes - 1) * 8) + first);
    }
  }
  for (std::size_t i = 0; i < n; ++i) out->visible[i] = ((b[vis_off + i / 8] >> (i % 8)) & 1u) != 0;
  out->version = version;
  out->count = n;
  out->frame = GetLe<std::uint64_t>(b + kMarkerFrameOffset);
  out->timestamp = ts;
  return true;
}

MarkerDecodeResult DecodeMarkerPacket(std::span<const std::uint8_t> bytes,
                                      std::size_t max_markers) {
  return DecodeMarkerPacket(bytes, MarkerDecodeOptions{max_markers, nullptr, true});
}

MarkerDecodeResult DecodeMarkerPacket(std::span<const std::uint8_t> bytes,
                                      const MarkerDecodeOptions& options) {
  MarkerPacket p;
  MarkerDecodeError e;
  if (DecodeMarkerPacket(bytes, options, &p, &e)) return p;
  return e;
}

}  // namespace dac::hardware
