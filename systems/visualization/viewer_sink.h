#pragma once
/// ViewerSink — where a ViewerFeed hands its JSON messages (an SSE server, a replay file, a test).

#include <string>
#include <string_view>

namespace dac::visualization {

class ViewerSink {
 public:
  virtual ~ViewerSink() = default;
  /// Called on the feed thread, in order. type is "scene", "cloud", "surface" or "frame"; json is
  /// one message.
  virtual void Publish(std::string_view type, const std::string& json) = 0;
};

}  // namespace dac::visualization
