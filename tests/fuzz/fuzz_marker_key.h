#pragma once
// The key of the marker fuzz target and of its version 2 seeds (make_seed_corpus): fixed, so the
// committed corpus holds datagrams whose tags verify. A test key, never a real one.
#include <array>
#include <cstdint>

#include "dac/hardware/markers/marker_key.h"

namespace dac::fuzz {

inline hardware::MarkerKey FuzzMarkerKey() {
  std::array<std::uint8_t, hardware::MarkerKey::kSize> bytes{};
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(0xA0 + i);
  return hardware::MarkerKey::FromBytes(bytes);
}

}  // namespace dac::fuzz
