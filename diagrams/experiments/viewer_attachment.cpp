#include "dac/diagrams/experiments/viewer_attachment.h"

#include "dac/diagrams/package_data.h"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <thread>

#include "dac/systems/visualization/robot_visuals.h"

namespace dac::experiments {

namespace vis = dac::visualization;

ViewerAttachmentOptions ViewerOptionsFrom(const ExperimentOptions& options) {
  ViewerAttachmentOptions o;
  o.port = options.viewer_port;
  o.host = options.viewer_host;
  o.wait_for_client_s = options.viewer_wait;
  o.keep_s = options.viewer_keep;
  return o;
}

std::string UrdfFromConfig(const nlohmann::json& config) {
  const auto arm = config.find("arm");
  if (arm == config.end() || !arm->is_object()) return "";
  const auto urdf = arm->find("urdf");
  return urdf != arm->end() && urdf->is_string() ? urdf->get<std::string>() : "";
}

namespace {

vis::RobotVisuals LoadVisuals(const multibody::RobotModel& model, const std::string& urdf) {
  if (!urdf.empty()) {
    try {
      // A model shipped in the library has no mesh files (package_data.h).
      if (diagrams::IsPackageUri(urdf)) {
        return vis::ParseRobotVisuals(std::string(diagrams::PackageFile(urdf)), urdf, {}, model);
      }
      return vis::LoadRobotVisuals(urdf, model);
    } catch (const std::exception& e) {
      std::cerr << "viewer: the robot is drawn without its visuals: " << e.what() << "\n";
    }
  }
  vis::RobotVisuals v;
  for (const auto& name : model.link_names()) v.links.push_back({name, {}});
  v.warnings.push_back("no visual geometry: '" + urdf + "' could not be read");
  return v;
}

}  // namespace

ViewerAttachment::ViewerAttachment(std::string urdf, ViewerAttachmentOptions options)
    : urdf_(std::move(urdf)),
      options_(std::move(options)),
      recorder_(std::make_shared<vis::ReplayRecorder>()) {
  if (options_.port >= 0) {
    vis::ViewerServerOptions so;
    so.bind_address = options_.host;
    so.port = options_.port;
    server_ = std::make_shared<vis::ViewerServer>(so);
    std::cout << "viewer: " << server_->url() << std::endl;  // flushed: a script may wait for it
  }
}

ViewerAttachment::~ViewerAttachment() {
  if (feed_) feed_->Stop();
  if (server_) server_->Stop();
}

void ViewerAttachment::Attach(systems::DiagramBuilder& builder,
                              const vis::VisualizerSources& sources,
                              const multibody::RobotModel& model) {
  if (feed_) throw std::logic_error("ViewerAttachment: the viewer is already attached");
  vis::VisualizerOptions vo;
  vo.publish_period = options_.publish_period;
  // Without a browser the clouds only go to the replay, which keeps one per cloud_period.
  if (!server_) vo.cloud_period = vis::ReplayRecorderOptions{}.cloud_period;
  const vis::Visualizer& viewer =
      vis::AddVisualizer(builder, sources, model.num_joints(), vo, options_.surface_normal);
  Start(viewer, model);
}

void ViewerAttachment::Start(const visualization::Visualizer& viewer,
                             const multibody::RobotModel& model) {
  // Without a browser the clouds and surfaces only go to the replay, which keeps one per
  // cloud_period and surface_period: the feed sends no more than that.
  vis::ViewerFeedOptions fo;
  // That little work runs at the loop's priority: a feed that a busy machine starves lags behind
  // the channel's two cloud buffers and the replay loses clouds. With a browser the feed (clouds
  // at 10 Hz, surfaces at 5 Hz) is niced (ViewerFeedOptions::thread_nice): the live view is best
  // effort, the run's wall time comes first.
  if (!server_) {
    fo.cloud_rate = 1.0 / vis::ReplayRecorderOptions{}.cloud_period;
    fo.surface_rate = 1.0 / vis::ReplayRecorderOptions{}.surface_period;
    fo.thread_nice = 0;
  }
  feed_ = std::make_unique<vis::ViewerFeed>(viewer.channel(), model, LoadVisuals(model, urdf_), fo);
  feed_->AddSink(recorder_);
  if (server_) feed_->AddSink(server_);
  feed_->Start();
  if (server_ && options_.wait_for_client_s > 0) {
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::duration<double>(options_.wait_for_client_s);
    std::cout << "viewer: waiting up to " << options_.wait_for_client_s << " s for a browser on "
              << server_->url() << std::endl;
    while (server_->num_clients() == 0 && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

std::filesystem::path ViewerAttachment::Finish(const std::filesystem::path& out,
                                               const std::string& name, const std::string& title) {
  if (feed_) feed_->Stop();
  if (server_) {
    if (options_.keep_s > 0) {
      std::cout << "viewer: serving " << server_->url() << " for " << options_.keep_s << " s more"
                << std::endl;
      server_->WaitForTestReport(options_.keep_s);
      // A browser's test report (?test=1) ends the wait early and is printed for scripts.
      if (const auto report = server_->last_test_report()) {
        std::cout << "viewer: test report " << *report << std::endl;
      }
    }
    server_->Stop();
    if (server_->refused_requests() > 0) {
      std::cout << "viewer: " << server_->refused_requests()
                << " requests refused (403: without the token)" << std::endl;
    }
    if (server_->dropped_frames() > 0) {
      std::cout << "viewer: " << server_->dropped_frames()
                << " frames not delivered to slow browsers" << std::endl;
    }
  }
  const std::filesystem::path page = out / (name + ".html");
  recorder_->WriteHtml(page, title);
  if (recorder_->num_refused() > 0) {
    // Numbers the replay cannot show (non-finite): left out of it, named (the page says so too).
    std::cout << "viewer: the replay refused " << recorder_->num_refused()
              << " messages; the first: " << recorder_->refusals().front() << std::endl;
  }
  return page;
}

}  // namespace dac::experiments
