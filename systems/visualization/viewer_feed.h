#pragma once
/// ViewerFeed — the thread, outside the real-time loop, that turns what a Visualizer block
/// publishes into the viewer's messages and hands them to its sinks: as JSON text, or as numbers
/// to a sink that takes them (ViewerSink::PublishFrame/Cloud/Surface; the text is then written
/// only for the sinks that want it).
///
/// It drains the VisualizerChannel (every poll_period, or at once on Flush/Stop), computes the
/// link poses from q with the RobotModel (its own workspace), sends the cloud when it changed —
/// at most cloud_rate times per second of the frames' time (the newest one then: a live browser
/// is sent only the latest, a replay keeps one per ReplayRecorderOptions::cloud_period) —,
/// remakes the surface mesh of the field (ExtractLevelSurface over ChooseSurfaceRegion) when a
/// cloud was sent — at most surface_rate times per second of the frames' time — and publishes,
/// in this order:
///
///   scene    once, first (on the first frame, or at Stop if none came):
///            {"type":"scene","links":[{"name":s,"visuals":[V,…]},…],"threshold":T,"level":L,
///             "region":{"lower":[x,y,z],"upper":[x,y,z]},"warnings":[s,…]}
///            V = {"shape":"box","size":[x,y,z]} | {"shape":"cylinder","radius":r,"length":l}
///              | {"shape":"sphere","radius":r}
///              | {"shape":"mesh","vertices":[x,y,z,…],"indices":[i,j,k,…]}
///              | {"shape":"placeholder","size":[x,y,z],"file":s}
///            each with "origin":[16 numbers, column-major 4×4 in the link frame] and
///            "color":[r,g,b,a]. T is the field's threshold (eq. 3), L the level shown
///            (options.level), region the box of the first surface; threshold and region are null
///            when no cloud came.
///   then, in time order, per frame:
///   cloud    {"type":"cloud","t":t,"points":[x,y,z,…]}       when the cloud changed and the
///            rate allows, t that of the frame it came with (a cloud that two newer ones
///            replaced in the channel before the feed read it is skipped for the newest, sent
///            with the frame of its time; Stop sends one the rate held back)
///   surface  {"type":"surface","t":t,"vertices":[x,y,z,…],"indices":[i,j,k,…]}  when remade
///   frame    {"type":"frame","t":t,"link_poses":[[px,py,pz,qw,qx,qy,qz] per link],
///             "tool":[x,y,z],"force":[fx,fy,fz],"engaged":true|false,"level_set":f,
///             "clearance":c or null,"dropped":n}
///
/// Numbers: the tool, force, level, clearance and link poses at full double precision; cloud and
/// surface coordinates rounded to 1e-6 m (written with std::to_chars: the shortest text that reads
/// back as the rounded double). "dropped" counts the channel's lost frames so far.
/// Bad input: a number that is not finite becomes null in its message (JSON has no NaN), and a
/// frame with any non-finite number is counted in stats().faulty_frames; a non-finite q gives
/// "link_poses":null. A sink that throws is counted (stats().sink_errors, first message on
/// stderr) and keeps receiving.
///
/// Threads: Start() starts the feed thread (at options.thread_nice); sinks are called on it only.
/// Stop() (also from the destructor) drains every frame written so far, makes a pending surface,
/// and joins. Flush() blocks until every frame written before the call has been handed to the
/// sinks. The channel's consumer side belongs to the feed thread while it runs.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/visualization/level_surface.h"
#include "dac/systems/visualization/robot_visuals.h"
#include "dac/systems/visualization/viewer_sink.h"
#include "dac/systems/visualization/visualizer_channel.h"

namespace dac::visualization {

struct ViewerFeedOptions {
  double surface_rate = 5.0;  ///< Hz (of frame time), > 0: the most surfaces made per second
  double cloud_rate = 10.0;   ///< Hz (of frame time), > 0: the most clouds sent per second
  double level = kConstraintSurfaceLevel;    ///< the level set drawn (f = 0: the constraint)
  SurfaceRegionOptions region;               ///< the surface's working box and cell
  std::chrono::milliseconds poll_period{5};  ///< how often the thread looks at the channel
  /// The feed thread's nice value (Linux, 0..19; best effort: kept at the process's if it cannot
  /// be set): the viewer is best effort, so on a busy machine the loop's thread goes first.
  int thread_nice = 10;
};

struct ViewerFeedStats {
  std::uint64_t frames_published = 0;  ///< "frame" messages handed to the sinks
  std::uint64_t frames_dropped = 0;    ///< the channel's lost frames (overwritten before taken)
  std::uint64_t surfaces_made = 0;
  std::uint64_t clouds_published = 0;
  std::uint64_t faulty_frames = 0;  ///< frames with a non-finite number (published with nulls)
  std::uint64_t sink_errors = 0;    ///< exceptions thrown by sinks
};

class ViewerFeed {
 public:
  /// Throws std::invalid_argument when the channel is null, its joint count is not the model's,
  /// the visuals do not have one entry per link of the model, or an option is bad (naming it).
  ViewerFeed(std::shared_ptr<VisualizerChannel> channel, multibody::RobotModel model,
             RobotVisuals visuals, ViewerFeedOptions options = {});
  ViewerFeed(const ViewerFeed&) = delete;
  ViewerFeed& operator=(const ViewerFeed&) = delete;
  ~ViewerFeed();

  /// Before Start (else std::logic_error).
  void AddSink(std::shared_ptr<ViewerSink> sink);
  /// Starts the thread (once; a second call throws std::logic_error).
  void Start();
  /// Drains what was written so far, then joins. Idempotent.
  void Stop();
  /// Blocks until every frame written before the call is handed to the sinks (or skipped as
  /// dropped). Returns at once if the feed was stopped; std::logic_error before Start.
  void Flush();

  ViewerFeedStats stats() const;
  std::uint64_t frames_published() const { return stats().frames_published; }
  std::uint64_t frames_dropped() const { return stats().frames_dropped; }
  std::uint64_t surfaces_made() const { return stats().surfaces_made; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dac::visualization
