#include "dac/systems/visualization/replay_codec.h"

#include <zlib.h>

#include <array>
#include <cmath>
#include <future>
#include <stdexcept>

namespace dac::visualization {

namespace {

constexpr double kMaxQ = 4503599627370496.0;  // 2^52: every q and sum exact in a double
constexpr std::uint64_t kMaxZigzag = 0xffffffffu;

std::string ElementText(std::string_view field, std::size_t i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

std::string Number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

constexpr std::string_view kAlphabet =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

constexpr std::array<int, 256> MakeBase64Table() {
  std::array<int, 256> table{};
  for (int& v : table) v = -1;
  for (std::size_t i = 0; i < kAlphabet.size(); ++i) {
    table[static_cast<unsigned char>(kAlphabet[i])] = static_cast<int>(i);
  }
  return table;
}
constexpr std::array<int, 256> kBase64Table = MakeBase64Table();

}  // namespace

std::vector<std::int64_t> QuantizeValues(std::string_view field, std::span<const double> values,
                                         double scale) {
  if (!(scale > 0) || !std::isfinite(scale)) {
    throw std::invalid_argument("replay codec: " + std::string(field) +
                                ": the scale must be positive and finite, is " + Number(scale));
  }
  std::vector<std::int64_t> q(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double x = values[i];
    if (!std::isfinite(x)) {
      throw std::invalid_argument("replay codec: " + ElementText(field, i) + " is not finite (" +
                                  Number(x) + ")");
    }
    const double r = std::round(x * scale);
    if (!(std::abs(r) < kMaxQ)) {
      throw std::invalid_argument("replay codec: " + ElementText(field, i) + " = " + Number(x) +
                                  " is too large for a step of 1/" + Number(scale));
    }
    q[i] = static_cast<std::int64_t>(r);
  }
  return q;
}

std::vector<double> DequantizeValues(std::span<const std::int64_t> q, double scale) {
  std::vector<double> x(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) x[i] = static_cast<double>(q[i]) / scale;
  return x;
}

std::size_t ReplayPayload::Add(std::string_view field, std::span<const std::int64_t> q,
                               double scale, std::size_t stride) {
  if (stride == 0)
    throw std::invalid_argument("replay codec: " + std::string(field) + ": stride 0");
  EncodedArray a;
  a.scale = scale;
  a.stride = stride;
  a.count = q.size();
  a.origin = q.empty() ? 0 : q[0];
  a.at = bytes_.size();
  std::vector<std::uint32_t> z(q.size());
  std::uint64_t largest = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (!(std::abs(static_cast<double>(q[i])) < kMaxQ)) {
      throw std::invalid_argument("replay codec: " + ElementText(field, i) + " = " +
                                  std::to_string(q[i]) + " steps is too large");
    }
    const std::int64_t d = q[i] - (i < stride ? a.origin : q[i - stride]);
    const std::uint64_t zz =
        d >= 0 ? 2 * static_cast<std::uint64_t>(d) : 2 * static_cast<std::uint64_t>(-d) - 1;
    if (zz > kMaxZigzag) {
      throw std::invalid_argument("replay codec: " + ElementText(field, i) + " jumps by " +
                                  std::to_string(d) + " steps of 1/" + Number(scale) +
                                  " (2^31 or more)");
    }
    z[i] = static_cast<std::uint32_t>(zz);
    largest = std::max(largest, zz);
  }
  a.width = largest <= 0xffu ? 1 : largest <= 0xffffu ? 2 : 4;
  bytes_.resize(a.at + q.size() * static_cast<std::size_t>(a.width));
  char* out = bytes_.data() + a.at;
  for (int p = 0; p < a.width; ++p) {
    for (std::size_t i = 0; i < z.size(); ++i) {
      *out++ = static_cast<char>((z[i] >> (8 * p)) & 0xffu);
    }
  }
  arrays_.push_back(a);
  return arrays_.size() - 1;
}

std::size_t ReplayPayload::AddValues(std::string_view field, std::span<const double> values,
                                     double scale, std::size_t stride) {
  const std::vector<std::int64_t> q = QuantizeValues(field, values, scale);
  return Add(field, q, scale, stride);
}

std::vector<std::int64_t> DecodeIntegers(const EncodedArray& a, std::string_view payload) {
  if ((a.width != 1 && a.width != 2 && a.width != 4) || a.stride == 0 || a.at > payload.size() ||
      (payload.size() - a.at) / static_cast<std::size_t>(a.width) < a.count) {
    throw std::invalid_argument("replay codec: the payload of " + std::to_string(payload.size()) +
                                " bytes does not hold " + std::to_string(a.count) + " values of " +
                                std::to_string(a.width) + " bytes at " + std::to_string(a.at));
  }
  const auto* in = reinterpret_cast<const unsigned char*>(payload.data()) + a.at;
  std::vector<std::int64_t> q(a.count);
  for (std::size_t i = 0; i < a.count; ++i) {
    std::uint64_t z = 0;
    for (int p = 0; p < a.width; ++p) {
      z |= static_cast<std::uint64_t>(in[static_cast<std::size_t>(p) * a.count + i]) << (8 * p);
    }
    const std::int64_t d =
        (z & 1u) ? -static_cast<std::int64_t>((z + 1) / 2) : static_cast<std::int64_t>(z / 2);
    q[i] = d + (i < a.stride ? a.origin : q[i - a.stride]);
  }
  return q;
}

std::vector<double> DecodeValues(const EncodedArray& a, std::string_view payload) {
  return DequantizeValues(DecodeIntegers(a, payload), a.scale);
}

namespace {

// Raw deflate (no zlib header or trailer) of `bytes` at zlib's default level, primed with
// `dictionary` (the 32 KiB before it, or empty); ends with a sync flush (byte-aligned, not the last
// block) or, when `last`, with the final block.
std::string RawDeflate(std::string_view bytes, std::string_view dictionary, bool last) {
  z_stream s{};
  if (deflateInit2(&s, Z_DEFAULT_COMPRESSION, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw std::runtime_error("replay codec: deflateInit2 failed");
  }
  if (!dictionary.empty()) {
    deflateSetDictionary(&s, reinterpret_cast<const Bytef*>(dictionary.data()),
                         static_cast<uInt>(dictionary.size()));
  }
  std::string out(deflateBound(&s, static_cast<uLong>(bytes.size())) + 16, '\0');
  s.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  s.avail_in = static_cast<uInt>(bytes.size());
  s.next_out = reinterpret_cast<Bytef*>(out.data());
  s.avail_out = static_cast<uInt>(out.size());
  const int r = deflate(&s, last ? Z_FINISH : Z_SYNC_FLUSH);
  const bool done = last ? r == Z_STREAM_END : (r == Z_OK && s.avail_in == 0);
  out.resize(out.size() - s.avail_out);
  deflateEnd(&s);
  if (!done) {
    throw std::runtime_error("replay codec: zlib deflate failed (" + std::to_string(r) + ")");
  }
  return out;
}

}  // namespace

std::string Deflate(std::string_view bytes) {
  // One zlib stream, its two halves deflated at once (pigz's way: the second primed with the
  // 32 KiB before it, the first ended by a sync flush): a large payload in about half the time
  // on two cores, the same bytes back from any inflate, a few bytes larger.
  constexpr std::size_t kWindow = 32768, kParallelFrom = std::size_t{1} << 20;
  if (bytes.size() > 0xffffffffu) {
    throw std::invalid_argument("replay codec: " + std::to_string(bytes.size()) +
                                " bytes to deflate (more than 4 GiB)");
  }
  std::string body;
  if (bytes.size() < kParallelFrom) {
    body = RawDeflate(bytes, {}, true);
  } else {
    const std::size_t half = bytes.size() / 2;
    auto second = std::async(std::launch::async, [&] {
      return RawDeflate(bytes.substr(half), bytes.substr(half - kWindow, kWindow), true);
    });
    body = RawDeflate(bytes.substr(0, half), {}, false);
    body += second.get();
  }
  const uLong adler = adler32(adler32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()),
                              static_cast<uInt>(bytes.size()));
  std::string out;
  out.reserve(body.size() + 6);
  out += static_cast<char>(0x78);  // deflate, 32 KiB window
  out += static_cast<char>(0x9c);  // default level, no dictionary; (0x78 · 256 + 0x9c) % 31 == 0
  out += body;
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((adler >> shift) & 0xffu);
  return out;
}

std::string Inflate(std::string_view data) {
  z_stream s{};
  if (inflateInit(&s) != Z_OK) throw std::runtime_error("replay codec: inflateInit failed");
  s.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  s.avail_in = static_cast<uInt>(data.size());
  std::string out;
  char buffer[1 << 16];
  int r = Z_OK;
  while (r == Z_OK) {
    s.next_out = reinterpret_cast<Bytef*>(buffer);
    s.avail_out = sizeof buffer;
    r = inflate(&s, Z_NO_FLUSH);
    out.append(buffer, sizeof buffer - s.avail_out);
    if (r == Z_BUF_ERROR && s.avail_in == 0) break;
  }
  const uInt left = s.avail_in;
  inflateEnd(&s);
  if (r != Z_STREAM_END) {
    throw std::invalid_argument("replay codec: the payload is not a whole zlib stream (" +
                                std::to_string(r) + ")");
  }
  if (left != 0) {
    throw std::invalid_argument("replay codec: " + std::to_string(left) +
                                " bytes after the end of the zlib stream");
  }
  return out;
}

std::string Base64Encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  const auto* in = reinterpret_cast<const unsigned char*>(bytes.data());
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t v =
        (std::uint32_t{in[i]} << 16) | (std::uint32_t{in[i + 1]} << 8) | in[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    const std::uint32_t v =
        (std::uint32_t{in[i]} << 16) | (rest == 2 ? std::uint32_t{in[i + 1]} << 8 : 0u);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string Base64Decode(std::string_view text) {
  if (text.size() % 4 != 0) {
    throw std::invalid_argument("base64: a length of " + std::to_string(text.size()) +
                                " is not a multiple of 4");
  }
  std::string out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    std::uint32_t v = 0;
    int pad = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const char c = text[i + k];
      int d = 0;
      if (c == '=' && i + 4 == text.size() && k >= 2) {
        ++pad;
      } else {
        d = kBase64Table[static_cast<unsigned char>(c)];
        if (d < 0 || pad > 0) {
          throw std::invalid_argument("base64: bad character at " + std::to_string(i + k));
        }
      }
      v = (v << 6) | static_cast<std::uint32_t>(d);
    }
    out += static_cast<char>((v >> 16) & 0xffu);
    if (pad < 2) out += static_cast<char>((v >> 8) & 0xffu);
    if (pad < 1) out += static_cast<char>(v & 0xffu);
  }
  return out;
}

}  // namespace dac::visualization
