#pragma once
/// MarkerKey — the shared secret of the authenticated marker stream (version 2 of the marker
/// datagram, hardware/markers/marker_packet.h): 32 bytes, read from a key file, and the message
/// authentication code it computes and checks.
///
/// The MAC is libsodium's crypto_auth (HMAC-SHA-512 truncated to 32 bytes, HMAC-SHA-512-256);
/// Verify uses crypto_auth_verify, which compares in constant time. No cryptography is written
/// here: this class only holds the key and calls the library.
///
/// The key file holds exactly 32 raw bytes (e.g. `head -c 32 /dev/urandom > marker.key &&
/// chmod 600 marker.key`). FromFile refuses, with std::invalid_argument naming the file:
///   - a file it cannot open or stat (the errno text), or one that is not a regular file;
///   - a file readable or writable by its group or by others (mode & 077 ≠ 0), as ssh refuses a
///     private key (the message gives the mode and the chmod that fixes it);
///   - a file of another size than 32 bytes (the message gives the size found).
/// The key bytes are wiped (sodium_memzero) when a MarkerKey is destroyed. Sign and Verify
/// allocate nothing and never throw; any number of threads may call them at once.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>

namespace dac::hardware {

class MarkerKey {
 public:
  static constexpr std::size_t kSize = 32;     ///< bytes of the key
  static constexpr std::size_t kTagSize = 32;  ///< bytes of the tag (crypto_auth_BYTES)

  /// Reads and checks a key file (see above).
  static MarkerKey FromFile(const std::filesystem::path& path);
  /// A key from its bytes (tests, and senders that hold the key already).
  static MarkerKey FromBytes(std::span<const std::uint8_t, kSize> bytes);

  MarkerKey(const MarkerKey& other);
  MarkerKey& operator=(const MarkerKey& other);
  ~MarkerKey();

  /// The tag of `message` under this key.
  void Sign(std::span<const std::uint8_t> message, std::span<std::uint8_t, kTagSize> tag) const;
  /// True if `tag` is the tag of `message` under this key (constant-time comparison).
  bool Verify(std::span<const std::uint8_t> message,
              std::span<const std::uint8_t, kTagSize> tag) const;

 private:
  MarkerKey();
  std::array<std::uint8_t, kSize> key_{};
};

}  // namespace dac::hardware
