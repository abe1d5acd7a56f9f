#pragma once
/// ReplayRecorder — a ViewerSink that keeps a run's viewer messages and writes them as one
/// self-contained HTML file (WriteHtml): the viewer page with three.js, OrbitControls, viewer.js
/// and the messages inlined, which plays the run back from disk with no server and no network
/// (play/pause, a timeline, a speed selector).
///
/// Kept: the scene (the last one published), every frame, and the clouds and surfaces thinned to
/// at most one per `cloud_period` / `surface_period` of sim time (a 30 s run at a 40 Hz cloud
/// would otherwise make a file of hundreds of MB). The coordinates of kept clouds and surfaces are
/// written with `digits` significant digits; frames are kept exactly as published.

#include <cstddef>
#include <filesystem>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "dac/systems/visualization/viewer_sink.h"

namespace dac::visualization {

struct ReplayRecorderOptions {
  double cloud_period = 0.5;    ///< s of sim time between kept clouds (0: every cloud)
  double surface_period = 1.0;  ///< s of sim time between kept surfaces (0: every surface)
  int digits = 5;               ///< significant digits of cloud and surface coordinates
};

class ReplayRecorder final : public ViewerSink {
 public:
  explicit ReplayRecorder(ReplayRecorderOptions options = {});

  /// Thread-safe. A message without a numeric "t" (other than the scene) is kept as received.
  void Publish(std::string_view type, const std::string& json) override;

  /// The kept messages as one JSON array: the scene first, then the rest in publishing order.
  std::string MessagesJson() const;

  /// Writes the replay page to `path` (titled `title`); throws std::runtime_error naming the path
  /// if it cannot be written, or if no scene was published.
  void WriteHtml(const std::filesystem::path& path, std::string_view title) const;

  std::size_t num_frames() const;
  std::size_t num_clouds() const;
  std::size_t num_surfaces() const;
  bool has_scene() const;

 private:
  ReplayRecorderOptions options_;
  mutable std::mutex mutex_;
  std::string scene_;
  std::vector<std::string> messages_;  // frames, clouds, surfaces in publishing order
  std::size_t frames_ = 0, clouds_ = 0, surfaces_ = 0;
  double last_cloud_t_ = 0, last_surface_t_ = 0;
  bool have_cloud_ = false, have_surface_ = false;
};

/// `json` with every number of more than `digits` significant digits written with `digits`
/// (strings untouched).
std::string ShortenNumbers(std::string_view json, int digits);

}  // namespace dac::visualization
