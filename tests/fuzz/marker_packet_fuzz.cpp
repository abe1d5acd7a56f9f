// libFuzzer target: DecodeMarkerPacket on arbitrary bytes, in the three ways a receiver runs it:
//   version 1 only (no key, accept_unauthenticated), version 2 only (the fuzz key), and version 2
//   with the input re-signed first (its last 32 bytes replaced by the right tag over the rest), so
//   that the checks behind the tag (non-finite values, visibility padding) are fuzzed too: a
//   fuzzer cannot forge a tag, so without re-signing every version 2 input would stop at kBadTag.
// Checks, beyond "no crash / no UB": an accepted datagram re-encodes byte-identically (with the
// key for version 2) and decodes to the same packet, within the size its count gives; a stricter
// marker limit rejects exactly the frames above it; a rejected one is rejected for the reason its
// size and header say; the version 1 decoder never accepts a version 2 datagram and the version 2
// decoder never a version 1 one; flipping one bit of an accepted version 2 datagram is rejected.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "dac/hardware/markers/marker_packet.h"
#include "fuzz_marker_key.h"

namespace hw = dac::hardware;

namespace {

const hw::MarkerKey& Key() {
  static const hw::MarkerKey key = dac::fuzz::FuzzMarkerKey();
  return key;
}

hw::MarkerDecodeOptions Options(bool v2, std::size_t max_markers = hw::kMaxMarkers) {
  hw::MarkerDecodeOptions o;
  o.max_markers = max_markers;
  o.key = v2 ? &Key() : nullptr;
  o.accept_unauthenticated = !v2;
  return o;
}

void CheckAccepted(std::span<const std::uint8_t> bytes, const hw::MarkerPacket& p, bool v2) {
  const std::size_t size = bytes.size();
  const std::size_t expected =
      v2 ? hw::AuthenticatedMarkerPacketSize(p.count) : hw::MarkerPacketSize(p.count);
  if (p.count > hw::kMaxMarkers || size != expected) std::abort();
  if (p.version != (v2 ? hw::kMarkerAuthenticatedVersion : hw::kMarkerProtocolVersion)) {
    std::abort();
  }
  const auto again_bytes = v2 ? hw::Encode(p, Key()) : hw::Encode(p);
  if (again_bytes.size() != size || std::memcmp(again_bytes.data(), bytes.data(), size) != 0) {
    std::abort();
  }
  const auto again = hw::DecodeMarkerPacket(again_bytes, Options(v2));
  if (!again.ok() || !(again.value() == p)) std::abort();
  // A stricter receiver limit rejects exactly the frames above it.
  if (p.count > 0) {
    const auto strict = hw::DecodeMarkerPacket(bytes, Options(v2, p.count - 1));
    if (strict.ok() || strict.error().code != hw::MarkerDecodeErrorCode::kTooManyMarkers) {
      std::abort();
    }
  }
  // The other decoder refuses it.
  if (hw::DecodeMarkerPacket(bytes, Options(!v2)).ok()) std::abort();
  if (v2) {
    // One flipped bit (position from the first bytes) is never accepted.
    std::vector<std::uint8_t> flipped(bytes.begin(), bytes.end());
    const std::size_t bit = (static_cast<std::size_t>(bytes[8]) * 131u + bytes[16]) % (8 * size);
    flipped[bit / 8] = static_cast<std::uint8_t>(flipped[bit / 8] ^ (1u << (bit % 8)));
    if (hw::DecodeMarkerPacket(flipped, Options(true)).ok()) std::abort();
  }
}

void CheckRejected(std::size_t size, const hw::MarkerDecodeError& e) {
  using Code = hw::MarkerDecodeErrorCode;
  if ((e.code == Code::kTooShort) != (size < hw::kMarkerHeaderSize)) std::abort();
  if (e.code == Code::kSizeMismatch && e.actual != size) std::abort();
  if (e.code != Code::kTooShort && e.code != Code::kSizeMismatch && e.byte_offset >= size) {
    std::abort();
  }
  if (e.Message().empty()) std::abort();
}

void Run(std::span<const std::uint8_t> bytes, bool v2) {
  const auto d = hw::DecodeMarkerPacket(bytes, Options(v2));
  if (d.ok()) {
    CheckAccepted(bytes, d.value(), v2);
  } else {
    CheckRejected(bytes.size(), d.error());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  // The version 1 decoder with the default overload must agree with its options form.
  const auto v1 = hw::DecodeMarkerPacket(bytes);
  if (v1.ok() != hw::DecodeMarkerPacket(bytes, Options(false)).ok()) std::abort();
  Run(bytes, false);
  Run(bytes, true);
  if (size >= hw::kMarkerHeaderSize + hw::kMarkerTagSize) {
    std::vector<std::uint8_t> signed_copy(bytes.begin(), bytes.end());
    const std::size_t body = size - hw::kMarkerTagSize;
    Key().Sign(
        std::span<const std::uint8_t>(signed_copy.data(), body),
        std::span<std::uint8_t, hw::kMarkerTagSize>(signed_copy.data() + body, hw::kMarkerTagSize));
    Run(signed_copy, true);
  }
  return 0;
}
