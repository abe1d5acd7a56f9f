#pragma once
/// ViewerSink — where a ViewerFeed hands its messages (an SSE server, a replay file, a test).
///
/// Every message can come as its JSON text (Publish). A frame, a cloud's points and a surface's
/// mesh can also come as numbers: a sink that keeps numbers, not text (ReplayRecorder), overrides
/// PublishFrame / PublishCloud / PublishSurface and returns true, and the feed then neither writes
/// nor hands it the text, which it would only parse back (a 30 s flagship's surfaces are tens of
/// MB of JSON, its frames a thousand messages). The numbers are those the text holds: a cloud's
/// and a surface's each rounded to 1e-6, a frame's exact; a non-finite one as it is (the text
/// writes it null).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace dac::visualization {

/// A "frame" message's numbers.
struct ViewerFrame {
  double t = 0.0;
  /// Per link px py pz qw qx qy qz (7 each).
  std::span<const double> link_poses;
  /// false when the joint positions were not finite: no poses (the message's "link_poses": null).
  bool have_link_poses = true;
  std::array<double, 3> tool{}, force{};
  bool engaged = false;
  double level_set = 0.0;
  std::optional<double> clearance;  ///< none: the message's "clearance": null
  std::uint64_t dropped = 0;
};

class ViewerSink {
 public:
  virtual ~ViewerSink() = default;
  /// Called on the feed thread, in order. type is "scene", "cloud", "surface" or "frame"; json is
  /// one message.
  virtual void Publish(std::string_view type, const std::string& json) = 0;
  /// A frame; false (the default): send it as text instead.
  virtual bool PublishFrame(const ViewerFrame& /*frame*/) { return false; }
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
