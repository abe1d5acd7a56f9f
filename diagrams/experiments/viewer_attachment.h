#pragma once
/// ViewerAttachment — the browser viewer of an experiment run: a Visualizer block on the
/// experiment's exported outputs (robot_state, tool_position, field, engaged, user_force,
/// level_set; 30 Hz) and on the clearance of the tool to the true surface (a ClearanceSensor
/// "clearance" on true_field and tool_position, signed by options.surface_normal), its ViewerFeed
/// thread with a ReplayRecorder (always) and, with --viewer, a ViewerServer (the URL is printed
/// on stdout when it is up).
///
///   Attach(builder, sources, model)   adds and wires the Visualizer (before Build) with
///                                     visualization::AddVisualizer and starts the feed; with
///                                     --viewer-wait, waits for a first browser. The sources:
///                                     an experiment subsystem's outputs (simulation) or what the
///                                     deploy builder exported (its extension hook)
///   Finish(out, name, title)          stops the feed, keeps the server up --viewer-keep s
///                                     (prints a browser's test report if one came), writes
///                                     DIR/<name>.html
///
/// The run is not paced: it goes at full speed while the browser watches (--viewer-keep keeps the
/// last state on screen; the replay file plays the whole run at any speed).

#include <filesystem>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "dac/diagrams/experiments/experiment_options.h"
#include "dac/systems/framework/diagram.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/visualization/add_visualizer.h"
#include "dac/systems/visualization/replay_recorder.h"
#include "dac/systems/visualization/viewer_feed.h"
#include "dac/systems/visualization/viewer_server.h"
#include "dac/systems/visualization/visualizer.h"

namespace dac::experiments {

struct ViewerAttachmentOptions {
  int port = -1;  ///< -1: no live server; 0: a free port
  std::string host = "127.0.0.1";
  double wait_for_client_s = 0.0;
  double keep_s = 0.0;
  double publish_period = 1.0 / 30.0;  ///< s (a whole number of ticks under the RealtimeExecutor)
  /// The true surface's normal on the tool's side (ExperimentDiagram::surface_normal): the
  /// clearance shown is signed by it; zero: unsigned.
  Eigen::Vector3d surface_normal = Eigen::Vector3d::Zero();
};

/// The viewer options of the common command line.
ViewerAttachmentOptions ViewerOptionsFrom(const ExperimentOptions& options);
/// The robot's URDF of an effective experiment config (its "arm"."urdf"), or "".
std::string UrdfFromConfig(const nlohmann::json& config);

class ViewerAttachment {
 public:
  /// `urdf`: the robot's file, for its visual geometry ("" or unreadable: links without visuals,
  /// and a warning in the scene). Starts the server (with options.port ≥ 0) and prints its URL.
  ViewerAttachment(std::string urdf, ViewerAttachmentOptions options);
  ~ViewerAttachment();
  ViewerAttachment(const ViewerAttachment&) = delete;
  ViewerAttachment& operator=(const ViewerAttachment&) = delete;

  /// Adds the Visualizer ("viewer") on `sources` (visualization::AddVisualizer: a clearance when
  /// they include a true_field, signed by options.surface_normal), then starts the feed of
  /// `model`'s links. Once per attachment.
  void Attach(systems::DiagramBuilder& builder, const visualization::VisualizerSources& sources,
              const multibody::RobotModel& model);

  /// Stops the feed (every frame published), serves --viewer-keep s more, stops the server and
  /// writes the replay page DIR/<name>.html; returns its path.
  std::filesystem::path Finish(const std::filesystem::path& out, const std::string& name,
                               const std::string& title);

  const visualization::ReplayRecorder& recorder() const { return *recorder_; }
  /// Null without --viewer.
  const visualization::ViewerServer* server() const { return server_.get(); }

 private:
  void Start(const visualization::Visualizer& viewer, const multibody::RobotModel& model);

  std::string urdf_;
  ViewerAttachmentOptions options_;
  std::shared_ptr<visualization::ReplayRecorder> recorder_;
  std::shared_ptr<visualization::ViewerServer> server_;
  std::unique_ptr<visualization::ViewerFeed> feed_;
};

}  // namespace dac::experiments
