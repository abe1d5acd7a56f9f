#pragma once
/// ReplayRecorder — a ViewerSink that keeps a run's viewer messages and writes them as one
/// self-contained HTML file (WriteHtml): the viewer page with three.js (three.min.js, once),
/// OrbitControls, viewer.js and the run inlined, which plays the run back from disk with no server
/// and no network (play/pause, a timeline, a speed selector).
///
/// Kept: the scene (the last one published), every frame, and the clouds and surfaces thinned to
/// at most one per `cloud_period` / `surface_period` of sim time (a 30 s run at a 40 Hz cloud
/// would otherwise make a file of hundreds of MB); a kept cloud or surface that is, to the step,
/// the one kept before it is written once and referred to again.
///
/// The file holds binary arrays, not JSON numbers (replay_codec.h): every number quantised to a
/// step (ReplaySteps: 1 µs, 0.1 mm, 5e-5 per quaternion component, 1 mN, 1e-6 of level set, 1 µm
/// of clearance), delta-coded, packed in 1, 2 or 4 bytes, deflated, base64. Two script elements:
///   <script type="application/json" id="dac-replay-data">   the header: format, steps, scene,
///       the frames', clouds' and surfaces' arrays (indices into "arrays"), refused frames
///   <script type="application/octet-stream" id="dac-replay-payload">   the payload, base64
/// Frames hold columns: t, link positions and quaternions, tool, force, engaged, level set,
/// clearance (with a has_clearance column: null clearances are "none"), dropped.
///
/// Bad input is refused, never written as garbage: a frame with a non-finite or missing number
/// (null in the message: the feed writes a non-finite number so) is not kept, and Publish throws
/// std::invalid_argument naming the field ("tool[1]"); the refusals are counted, the first few
/// written in the file and shown by the page. So is a cloud or surface with such a number or an
/// index past its vertices.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dac/systems/visualization/viewer_sink.h"

namespace dac::visualization {

struct ReplayRecorderOptions {
  double cloud_period = 0.5;    ///< s of sim time between kept clouds (0: every cloud)
  double surface_period = 1.0;  ///< s of sim time between kept surfaces (0: every surface)
};

class ReplayRecorder final : public ViewerSink {
 public:
  explicit ReplayRecorder(ReplayRecorderOptions options = {});

  /// Thread-safe. A message of another type is kept as received (as JSON in the header).
  /// Throws std::invalid_argument (naming the field) for a frame, cloud or surface it refuses.
  void Publish(std::string_view type, const std::string& json) override;
  /// The same for a frame, a cloud or a surface handed as numbers (no text to parse); always
  /// true.
  bool PublishFrame(const ViewerFrame& frame) override;
  bool PublishCloud(double t, std::span<const double> points) override;
  bool PublishSurface(double t, std::span<const double> vertices,
                      std::span<const std::uint32_t> indices) override;

  /// The replay's data: {"header": the header's JSON text, "payload": base64}.
  struct Data {
    std::string header;
    std::string payload;
  };
  Data Encode() const;

  /// The kept messages as the page decodes them (quantised to the steps), one JSON array: the
  /// scene first, then the frames, the clouds, the surfaces, the other messages.
  std::string MessagesJson() const;

  /// Writes the replay page to `path` (titled `title`); throws std::runtime_error naming the path
  /// if it cannot be written, or if no scene was published.
  void WriteHtml(const std::filesystem::path& path, std::string_view title) const;

  std::size_t num_frames() const;
  std::size_t num_clouds() const;
  std::size_t num_surfaces() const;
  /// Distinct clouds and surfaces written (the others refer to one of these).
  std::size_t num_cloud_blocks() const;
  std::size_t num_surface_blocks() const;
  std::size_t num_refused() const;
  /// The first refusals' messages (at most 20).
  std::vector<std::string> refusals() const;
  bool has_scene() const;

 private:
  struct Frame {
    double t = 0;
    std::vector<double> poses;  // links × [px py pz qw qx qy qz]
    double tool[3] = {0, 0, 0};
    double force[3] = {0, 0, 0};
    bool engaged = false;
    double level_set = 0;
    bool has_clearance = false;
    double clearance = 0;
    std::uint32_t dropped = 0;
  };
  struct Entry {
    double t;
    std::size_t block;
  };
  struct SurfaceBlock {
    std::vector<std::int64_t> vertices;  // quantised
    std::vector<std::uint32_t> indices;
  };
  void Refuse(std::string_view what, double t, const std::string& reason);
  // The steps of Publish (under mutex_): a scene, another message, whether a cloud or surface at
  // t is dropped for the period, and a frame, cloud or surface parsed, checked and kept.
  void KeepScene(const std::string& text);
  void KeepOther(std::string_view type, const std::string& text);
  bool Thinned(bool cloud, double t) const;
  void KeepSample(std::string_view type, const std::string& text, double t);
  void KeepFrame(Frame f);                                   // checked against the steps
  void KeepCloud(double t, std::span<const double> points);  // checked: finite, whole points
  void KeepSurface(double t, std::span<const double> vertices,
                   std::span<const std::uint32_t> indices);

  ReplayRecorderOptions options_;
  mutable std::mutex mutex_;
  std::string scene_;
  std::vector<Frame> frames_;
  std::size_t links_ = 0;
  std::vector<Entry> clouds_, surfaces_;
  std::vector<std::vector<std::int64_t>> cloud_blocks_;
  std::vector<SurfaceBlock> surface_blocks_;
  std::vector<std::string> other_;
  std::vector<std::string> refusals_;
  std::size_t refused_ = 0;
  double last_cloud_t_ = 0, last_surface_t_ = 0;
  bool have_cloud_ = false, have_surface_ = false;
};

/// The messages of a replay page written by WriteHtml, decoded as the page decodes them (the C++
/// decoder of web/viewer.js's): a JSON array as MessagesJson(). Throws std::invalid_argument if
/// `html` holds no replay or a damaged one.
std::string DecodeReplayPage(std::string_view html);
/// The same from the data itself.
std::string DecodeReplay(std::string_view header_json, std::string_view payload_base64);

}  // namespace dac::visualization
