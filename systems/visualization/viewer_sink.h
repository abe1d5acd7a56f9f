#pragma once
/// ViewerSink — where a ViewerFeed hands its messages (an SSE server, a replay file, a test).
///
/// Every message can come as its JSON text (Publish). The two big ones, a cloud's points and a
/// surface's mesh, can also come as arrays: a sink that keeps numbers, not text (ReplayRecorder),
/// overrides PublishCloud / PublishSurface and returns true, and the feed then neither writes nor
/// hands it the text, which it would only parse back (a 30 s flagship's surfaces are tens of MB
/// of JSON). The arrays hold what the text holds: each number rounded to 1e-6, a non-finite one
/// as it is (the text writes it null).

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace dac::visualization {

class ViewerSink {
 public:
  virtual ~ViewerSink() = default;
  /// Called on the feed thread, in order. type is "scene", "cloud", "surface" or "frame"; json is
  /// one message.
  virtual void Publish(std::string_view type, const std::string& json) = 0;
  /// A cloud at t, its points as x0 y0 z0 x1 …; false (the default): send it as text instead.
  virtual bool PublishCloud(double /*t*/, std::span<const double> /*points*/) { return false; }
  /// A surface at t: vertices x0 y0 z0 …, triangles as vertex indices; false (the default): send
  /// it as text instead.
  virtual bool PublishSurface(double /*t*/, std::span<const double> /*vertices*/,
                              std::span<const std::uint32_t> /*indices*/) {
    return false;
  }
};

}  // namespace dac::visualization
