#pragma once
/// The replay file's number codec (ReplayRecorder writes it, web/viewer.js and
/// DecodeReplayPage read it). An array of doubles is
///
///   quantised   q_i = round(x_i · scale)             (scale = 1 / step; |q_i| < 2^52)
///   delta-coded d_i = q_i − q_{i−stride}             (the first `stride`: q_i − origin, origin =
///   q_0;
///                                                     stride 3 for points: each coordinate from
///                                                     the last point's, L·3 for frames: from the
///                                                     last frame's)
///   zigzagged   z_i = 2 d_i (d_i ≥ 0), −2 d_i − 1    (every z_i < 2^32)
///   packed      in the narrowest width w of 1, 2, 4 bytes, as w byte planes (all low bytes, then
///               the next ones: what deflate compresses best)
///
/// and decoded x̂_i = q_i / scale: one IEEE division, so the page's JavaScript decodes the very
/// same double, and |x̂_i − x_i| ≤ step / 2 (plus that division's rounding).
/// All the arrays of a replay are appended to one payload, which is zlib-deflated and written as
/// base64 (the page inflates it with the browser's DecompressionStream).
///
/// The encoder refuses (std::invalid_argument naming the field and the element) a non-finite
/// value, a value too large for its step and a jump of 2^31 steps or more: never silently garbage.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dac::visualization {

/// The quantisation steps of the replay file, as scales (1 / step); written in its header.
struct ReplaySteps {
  static constexpr double kTime = 1e6;        ///< s: 1 µs
  static constexpr double kPosition = 1e4;    ///< m: 0.1 mm (links, tool, cloud, surface, meshes)
  static constexpr double kQuaternion = 2e4;  ///< quaternion components: 5e-5 (angles ≤ 1e-4 rad)
  static constexpr double kForce = 1e3;       ///< N: 1 mN
  static constexpr double kLevelSet = 1e6;    ///< the level set (dimensionless): 1e-6
  static constexpr double kClearance = 1e6;   ///< m: 1 µm (shown to 0.1 mm)
};

/// Where an array is in the payload and how to read it.
struct EncodedArray {
  double scale = 1.0;
  std::size_t stride = 1;
  std::size_t count = 0;
  std::int64_t origin = 0;
  int width = 1;       ///< bytes per value: 1, 2 or 4
  std::size_t at = 0;  ///< its first byte in the payload
};

/// `values` quantised at 1 / `scale`; `field` names them in the errors.
std::vector<std::int64_t> QuantizeValues(std::string_view field, std::span<const double> values,
                                         double scale);
/// x̂ = q / scale.
std::vector<double> DequantizeValues(std::span<const std::int64_t> q, double scale);

/// The payload the arrays of a replay are appended to.
class ReplayPayload {
 public:
  /// Appends `q` (delta-coded over `stride`, zigzagged, packed); returns its index in arrays().
  std::size_t Add(std::string_view field, std::span<const std::int64_t> q, double scale,
                  std::size_t stride = 1);
  /// Quantises `values` at `scale` and appends them.
  std::size_t AddValues(std::string_view field, std::span<const double> values, double scale,
                        std::size_t stride = 1);
  const std::vector<EncodedArray>& arrays() const { return arrays_; }
  const std::string& bytes() const { return bytes_; }

 private:
  std::vector<EncodedArray> arrays_;
  std::string bytes_;
};

/// The integers q of `a` in `payload`; throws std::invalid_argument if it does not hold them.
std::vector<std::int64_t> DecodeIntegers(const EncodedArray& a, std::string_view payload);
/// The decoded values q / scale.
std::vector<double> DecodeValues(const EncodedArray& a, std::string_view payload);

/// zlib (RFC 1950) at zlib's default level (6: on the flagship's 4.6 MB payload 1 % larger than
/// level 9, in a third of the time), from 1 MiB on as one stream whose two halves are deflated on
/// two threads; and back (throws std::invalid_argument on bad data, or past 4 GiB).
std::string Deflate(std::string_view bytes);
std::string Inflate(std::string_view data);

std::string Base64Encode(std::string_view bytes);
/// Throws std::invalid_argument on a character outside the alphabet or a bad length.
std::string Base64Decode(std::string_view text);

}  // namespace dac::visualization
