#include "dac/hardware/markers/marker_key.h"

#include <sodium.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace dac::hardware {

static_assert(MarkerKey::kSize == crypto_auth_KEYBYTES);
static_assert(MarkerKey::kTagSize == crypto_auth_BYTES);

namespace {

[[noreturn]] void Refuse(const std::filesystem::path& path, const std::string& why) {
  throw std::invalid_argument("marker key file '" + path.string() + "': " + why);
}

std::string Octal(unsigned mode) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", mode & 07777u);
  return buf;
}

}  // namespace

MarkerKey::MarkerKey() {
  if (sodium_init() < 0) throw std::runtime_error("MarkerKey: libsodium failed to initialise");
}

MarkerKey::MarkerKey(const MarkerKey& other) : key_(other.key_) {}

MarkerKey& MarkerKey::operator=(const MarkerKey& other) {
  key_ = other.key_;
  return *this;
}

MarkerKey::~MarkerKey() { sodium_memzero(key_.data(), key_.size()); }

MarkerKey MarkerKey::FromBytes(std::span<const std::uint8_t, kSize> bytes) {
  MarkerKey k;
  std::memcpy(k.key_.data(), bytes.data(), kSize);
  return k;
}

MarkerKey MarkerKey::FromFile(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) Refuse(path, std::strerror(errno));
  if (!S_ISREG(st.st_mode)) Refuse(path, "not a regular file");
  if ((st.st_mode & 077) != 0) {
    Refuse(path, "mode " + Octal(st.st_mode) +
                     " lets its group or others read or write it; a key must be private to its "
                     "owner: chmod 600 '" +
                     path.string() + "'");
  }
  if (st.st_size != static_cast<off_t>(kSize)) {
    Refuse(path, std::to_string(st.st_size) + " bytes, a key is exactly " + std::to_string(kSize) +
                     " (e.g. head -c 32 /dev/urandom > marker.key && chmod 600 marker.key)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) Refuse(path, std::string("cannot open: ") + std::strerror(errno));
  MarkerKey k;
  in.read(reinterpret_cast<char*>(k.key_.data()), static_cast<std::streamsize>(kSize));
  if (in.gcount() != static_cast<std::streamsize>(kSize)) {
    Refuse(path, "read " + std::to_string(in.gcount()) + " bytes of " + std::to_string(kSize));
  }
  return k;
}

void MarkerKey::Sign(std::span<const std::uint8_t> message,
                     std::span<std::uint8_t, kTagSize> tag) const {
  crypto_auth(tag.data(), message.data(), message.size(), key_.data());
}

bool MarkerKey::Verify(std::span<const std::uint8_t> message,
                       std::span<const std::uint8_t, kTagSize> tag) const {
  return crypto_auth_verify(tag.data(), message.data(), message.size(), key_.data()) == 0;
}

}  // namespace dac::hardware
