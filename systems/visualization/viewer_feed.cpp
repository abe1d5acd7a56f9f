#include "dac/systems/visualization/viewer_feed.h"

#include <sys/resource.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "dac/systems/constraints/point_cloud.h"
#include "dac/systems/framework/event_engine.h"

namespace dac::visualization {
namespace {

using nlohmann::json;

double Round6(double x) { return std::round(x * 1e6) / 1e6; }

// Slack of the rate limits: frame times k·p are not exact multiples of 1/rate in binary (the
// ReplayRecorder's thinning uses the same, so it keeps every cloud the feed sends at its period).
constexpr double kRateSlack = 1e-9;

// The big arrays (cloud points, surface vertices and indices) are written straight into the
// message text with std::to_chars (the shortest text that reads back as the same double), not
// built as json values: a 40 Hz cloud of thousands of points would cost more in nlohmann's
// allocations than in the numbers. A non-finite number is written null, as json does.
void AppendNumber(std::string* s, double x) {
  if (!std::isfinite(x)) {
    s->append("null");
    return;
  }
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, x);
  s->append(buffer, r.ptr);
}

void AppendNumbers(std::string* s, const std::vector<double>& values) {
  s->push_back('[');
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) s->push_back(',');
    AppendNumber(s, values[i]);
  }
  s->push_back(']');
}

void AppendIndices(std::string* s, const std::vector<std::uint32_t>& indices) {
  s->push_back('[');
  char buffer[16];
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (i > 0) s->push_back(',');
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, indices[i]);
    s->append(buffer, r.ptr);
  }
  s->push_back(']');
}

// {"type":"<type>","t":<t>,  — the start of a cloud or surface message.
void StartMessage(std::string* s, std::string_view type, double t) {
  s->clear();
  s->append("{\"type\":\"").append(type).append("\",\"t\":");
  AppendNumber(s, t);
}

json Rounded(const double* data, std::size_t n) {
  json a = json::array();
  a.get_ref<json::array_t&>().reserve(n);
  for (std::size_t i = 0; i < n; ++i) a.push_back(Round6(data[i]));
  return a;
}

template <class Vector>
json Array(const Vector& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

json Indices(const std::vector<std::uint32_t>& indices) { return json(indices); }

json VisualJson(const Visual& v) {
  json j;
  j["shape"] = ToString(v.shape);
  switch (v.shape) {
    case VisualShape::kBox:
      j["size"] = Array(v.size);
      break;
    case VisualShape::kCylinder:
      j["radius"] = v.radius;
      j["length"] = v.length;
      break;
    case VisualShape::kSphere:
      j["radius"] = v.radius;
      break;
    case VisualShape::kMesh:
      j["vertices"] = Rounded(v.vertices.data(), v.vertices.size());
      j["indices"] = Indices(v.indices);
      break;
    case VisualShape::kPlaceholder:
      j["size"] = Array(v.size);
      j["file"] = v.file;
      break;
  }
  json origin = json::array();
  for (int i = 0; i < 16; ++i) origin.push_back(v.origin.data()[i]);  // column-major
  j["origin"] = std::move(origin);
  j["color"] = Array(v.color);
  return j;
}

// The "frame" message of `f` (json turns a non-finite double into null).
std::string FrameText(const ViewerFrame& f) {
  json poses = nullptr;
  if (f.have_link_poses) {
    poses = json::array();
    for (std::size_t l = 0; l < f.link_poses.size() / 7; ++l) {
      poses.push_back(json(
          std::vector<double>(f.link_poses.begin() + 7 * l, f.link_poses.begin() + 7 * (l + 1))));
    }
  }
  const json message = {{"type", "frame"},
                        {"t", f.t},
                        {"link_poses", std::move(poses)},
                        {"tool", f.tool},
                        {"force", f.force},
                        {"engaged", f.engaged},
                        {"level_set", f.level_set},
                        {"clearance", f.clearance ? json(*f.clearance) : json(nullptr)},
                        {"dropped", f.dropped}};
  return message.dump();
}

}  // namespace

struct ViewerFeed::Impl {
  Impl(std::shared_ptr<VisualizerChannel> c, multibody::RobotModel m, RobotVisuals v,
       ViewerFeedOptions o)
      : channel(std::move(c)),
        model(std::move(m)),
        workspace(model.MakeWorkspace()),
        visuals(std::move(v)),
        options(o) {}

  void Run();
  void Drain();
  void Process(const VisualizerFrame& frame);
  void Finish();
  void PublishScene();
  void PublishCloud(double t);
  void MakeSurface(double t);
  void Send(std::string_view type, const json& message);
  void SendText(std::string_view type, const std::string& text);
  /// A cloud or surface (`rounded` holds its numbers, Round6): to each sink as arrays if it takes
  /// them (typed(sink) returns true), else as the message's text, written by write_text into
  /// big_text once, for the first sink that needs it.
  template <class Typed, class WriteText>
  void SendArrays(std::string_view type, Typed typed, WriteText write_text);
  /// Reports a sink's exception (the first one; the others are counted).
  void SinkFailed(std::string_view type);

  std::shared_ptr<VisualizerChannel> channel;
  multibody::RobotModel model;
  multibody::RobotWorkspace workspace;
  RobotVisuals visuals;
  ViewerFeedOptions options;
  std::vector<std::shared_ptr<ViewerSink>> sinks;

  std::thread thread;
  std::mutex mutex;
  std::condition_variable wake;
  std::condition_variable done;
  bool started = false;
  bool stopping = false;
  bool finished = false;
  bool flush_requested = false;
  std::uint64_t processed_through = 0;  ///< frames consumed by the last finished drain

  std::atomic<std::uint64_t> frames_published{0};
  std::atomic<std::uint64_t> surfaces_made{0};
  std::atomic<std::uint64_t> clouds_published{0};
  std::atomic<std::uint64_t> faulty_frames{0};
  std::atomic<std::uint64_t> sink_errors{0};

  // Feed thread only.
  VisualizerFrame frame;
  std::optional<VisualizerCloud> cloud;
  std::uint64_t sent_cloud_revision = 0;  ///< the revision of `cloud` (taken, maybe not sent)
  std::uint64_t pending_revision = 0;     ///< the newest cloud revision a frame named
  bool scene_sent = false;
  bool cloud_pending = false;  ///< `cloud` is newer than the last cloud sent
  bool surface_pending = false;
  double last_cloud_t = -std::numeric_limits<double>::infinity();
  double last_surface_t = -std::numeric_limits<double>::infinity();
  double last_t = 0.0;
  std::string big_text;         ///< the cloud and surface messages' text, its capacity kept
  std::vector<double> rounded;  ///< their numbers, rounded as the text writes them
  std::vector<double> poses;    ///< a frame's link poses, 7 per link
};

void ViewerFeed::Impl::Send(std::string_view type, const json& message) {
  SendText(type, message.dump());
}

void ViewerFeed::Impl::SinkFailed(std::string_view type) {
  if (sink_errors.fetch_add(1) == 0) {
    std::cerr << "ViewerFeed: a sink threw on a '" << type
              << "' message: " << systems::CurrentExceptionMessage()
              << " (further errors are only counted)\n";
  }
}

void ViewerFeed::Impl::SendText(std::string_view type, const std::string& text) {
  for (const auto& sink : sinks) {
    try {
      sink->Publish(type, text);
    } catch (...) {
      SinkFailed(type);
    }
  }
}

template <class Typed, class WriteText>
void ViewerFeed::Impl::SendArrays(std::string_view type, Typed typed, WriteText write_text) {
  bool text_written = false;
  for (const auto& sink : sinks) {
    try {
      if (typed(*sink)) continue;
      if (!text_written) write_text();
      text_written = true;
      sink->Publish(type, big_text);
    } catch (...) {
      SinkFailed(type);
    }
  }
}

void ViewerFeed::Impl::PublishScene() {
  json links = json::array();
  for (const LinkVisuals& link : visuals.links) {
    json vs = json::array();
    for (const Visual& v : link.visuals) vs.push_back(VisualJson(v));
    links.push_back({{"name", link.name}, {"visuals", std::move(vs)}});
  }
  json scene = {{"type", "scene"}, {"links", std::move(links)}};
  scene["threshold"] = nullptr;
  scene["level"] = options.level;
  scene["region"] = nullptr;
  if (cloud) {
    constraints::ImplicitFieldOptions field_options;
    field_options.radius = cloud->field_options.radius;
    field_options.r_min = cloud->field_options.r_min;
    try {
      scene["threshold"] = constraints::ImplicitField(field_options).threshold();  // eq. (3)
      const SurfaceRegion region =
          ChooseSurfaceRegion(cloud->points, field_options.radius, options.region);
      if (!region.box.isEmpty()) {
        scene["region"] = {{"lower", Array(region.box.min())}, {"upper", Array(region.box.max())}};
      }
    } catch (const std::exception& e) {
      std::cerr << "ViewerFeed: scene without threshold/region: " << e.what() << "\n";
    }
  }
  scene["warnings"] = visuals.warnings;
  Send("scene", scene);
  scene_sent = true;
}

void ViewerFeed::Impl::MakeSurface(double t) {
  surface_pending = false;
  last_surface_t = t;
  SurfaceMesh mesh;
  try {
    const SurfaceRegion region =
        ChooseSurfaceRegion(cloud->points, cloud->field_options.radius, options.region);
    if (!region.box.isEmpty()) {
      constraints::ImplicitFieldOptions field_options;
      field_options.radius = cloud->field_options.radius;
      field_options.r_min = cloud->field_options.r_min;
      field_options.max_points =
          std::max<std::size_t>(field_options.max_points, cloud->points.cols());
      const constraints::ImplicitField field(constraints::PointCloud(cloud->points), field_options);
      mesh = ExtractLevelSurface(field, region.box, region.cell_size, options.level);
    }
  } catch (const std::exception& e) {
    std::cerr << "ViewerFeed: no surface at t = " << t << ": " << e.what() << "\n";
    return;
  }
  rounded.resize(mesh.vertices.size());
  for (std::size_t i = 0; i < rounded.size(); ++i) rounded[i] = Round6(mesh.vertices[i]);
  SendArrays(
      "surface", [&](ViewerSink& sink) { return sink.PublishSurface(t, rounded, mesh.indices); },
      [&] {
        StartMessage(&big_text, "surface", t);
        big_text.append(",\"vertices\":");
        AppendNumbers(&big_text, rounded);
        big_text.append(",\"indices\":");
        AppendIndices(&big_text, mesh.indices);
        big_text.push_back('}');
      });
  surfaces_made.fetch_add(1);
}

void ViewerFeed::Impl::PublishCloud(double t) {
  cloud_pending = false;
  last_cloud_t = t;
  const double* points = cloud->points.data();
  rounded.resize(static_cast<std::size_t>(cloud->points.size()));
  for (std::size_t i = 0; i < rounded.size(); ++i) rounded[i] = Round6(points[i]);
  SendArrays(
      "cloud", [&](ViewerSink& sink) { return sink.PublishCloud(t, rounded); },
      [&] {
        StartMessage(&big_text, "cloud", t);
        big_text.append(",\"points\":");
        AppendNumbers(&big_text, rounded);
        big_text.push_back('}');
      });
  clouds_published.fetch_add(1);
  surface_pending = true;  // the surface shown is that of a cloud sent
}

void ViewerFeed::Impl::Process(const VisualizerFrame& f) {
  last_t = f.t;
  const bool cloud_due = f.t >= last_cloud_t + 1.0 / options.cloud_rate - kRateSlack;
  // The frame's own cloud, read only when one may be sent (the rate). If two newer ones have
  // replaced it in the channel meanwhile (the feed lagged), the newest is read instead and held
  // until a frame of its time comes: a cloud never comes before its time, and a lagging feed
  // still sends the clouds the rate allows. A cloud the rate holds back is read at the first
  // frame the rate allows, the newest then (or at Stop).
  if (cloud_due && !cloud_pending && f.cloud_revision > sent_cloud_revision) {
    VisualizerCloud c;
    if (channel->ReadCloud(f.cloud_revision, &c) ||
        channel->ReadCloud(channel->latest_cloud_revision(), &c)) {
      sent_cloud_revision = c.revision;
      cloud = std::move(c);
      cloud_pending = true;
    }
  }
  pending_revision = std::max(pending_revision, f.cloud_revision);
  if (!scene_sent) PublishScene();
  if (cloud_pending && f.cloud_revision >= sent_cloud_revision) PublishCloud(f.t);
  if (surface_pending && f.t >= last_surface_t + 1.0 / options.surface_rate - kRateSlack) {
    MakeSurface(f.t);
  }

  const bool q_finite = f.q.allFinite();
  bool faulty = !q_finite || !f.tool.allFinite() || !f.force.allFinite() ||
                !std::isfinite(f.level_set) || !std::isfinite(f.t) ||
                (f.has_clearance && !std::isfinite(f.clearance));
  poses.clear();
  if (q_finite) {
    const int links = static_cast<int>(visuals.links.size());
    for (int l = 0; l < links; ++l) {
      const Eigen::Isometry3d pose = model.LinkPose(workspace, f.q, l);
      const Eigen::Quaterniond r(pose.rotation());
      const Eigen::Vector3d& p = pose.translation();
      poses.insert(poses.end(), {p.x(), p.y(), p.z(), r.w(), r.x(), r.y(), r.z()});
    }
  }
  ViewerFrame numbers{.t = f.t,
                      .link_poses = poses,
                      .have_link_poses = q_finite,
                      .tool = {f.tool.x(), f.tool.y(), f.tool.z()},
                      .force = {f.force.x(), f.force.y(), f.force.z()},
                      .engaged = f.engaged,
                      .level_set = f.level_set,
                      .clearance = std::nullopt,
                      .dropped = channel->dropped_frames()};
  if (f.has_clearance) numbers.clearance = f.clearance;
  std::string text;  // written for the first sink that takes text
  for (const auto& sink : sinks) {
    try {
      if (sink->PublishFrame(numbers)) continue;
      if (text.empty()) text = FrameText(numbers);
      sink->Publish("frame", text);
    } catch (...) {
      SinkFailed("frame");
    }
  }
  frames_published.fetch_add(1);
  if (faulty) faulty_frames.fetch_add(1);
}

void ViewerFeed::Impl::Drain() {
  while (channel->TryTakeFrame(&frame)) Process(frame);
}

void ViewerFeed::Impl::Finish() {
  // The newest cloud the rate held back (if the channel still has it), then its surface.
  if (pending_revision > sent_cloud_revision) {
    VisualizerCloud c;
    if (channel->ReadCloud(pending_revision, &c)) {
      sent_cloud_revision = c.revision;
      cloud = std::move(c);
      cloud_pending = true;
    }
  }
  if (!scene_sent) PublishScene();
  if (cloud_pending && cloud) PublishCloud(last_t);
  if (surface_pending && cloud) MakeSurface(last_t);
}

void ViewerFeed::Impl::Run() {
  // This thread only (Linux: a thread id names one thread for setpriority); failure (a nice
  // below the process's needs a privilege) leaves the priority as it is.
  if (options.thread_nice > 0) {
    setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), options.thread_nice);
  }
  std::unique_lock lock(mutex);
  while (true) {
    const bool stop_now = stopping;
    lock.unlock();
    Drain();
    if (stop_now) Finish();
    const std::uint64_t through = channel->frames_consumed();
    lock.lock();
    processed_through = through;
    if (stop_now) {
      finished = true;
      done.notify_all();
      return;
    }
    done.notify_all();
    wake.wait_for(lock, options.poll_period, [this] { return stopping || flush_requested; });
    flush_requested = false;
  }
}

ViewerFeed::ViewerFeed(std::shared_ptr<VisualizerChannel> channel, multibody::RobotModel model,
                       RobotVisuals visuals, ViewerFeedOptions options) {
  if (!channel) throw std::invalid_argument("ViewerFeed: the channel is null");
  if (channel->num_joints() != model.num_joints()) {
    throw std::invalid_argument("ViewerFeed: the channel carries " +
                                std::to_string(channel->num_joints()) + " joints, model '" +
                                model.name() + "' has " + std::to_string(model.num_joints()));
  }
  if (visuals.links.size() != model.link_names().size()) {
    throw std::invalid_argument(
        "ViewerFeed: the visuals have " + std::to_string(visuals.links.size()) + " links, model '" +
        model.name() + "' has " + std::to_string(model.link_names().size()));
  }
  for (std::size_t l = 0; l < visuals.links.size(); ++l) {
    if (visuals.links[l].name != model.link_names()[l]) {
      throw std::invalid_argument("ViewerFeed: visuals link " + std::to_string(l) + " is '" +
                                  visuals.links[l].name + "', model '" + model.name() + "' has '" +
                                  model.link_names()[l] + "' there");
    }
  }
  if (!std::isfinite(options.surface_rate) || options.surface_rate <= 0.0) {
    throw std::invalid_argument(
        "ViewerFeed: options.surface_rate must be positive and finite, is " +
        std::to_string(options.surface_rate));
  }
  if (!std::isfinite(options.cloud_rate) || options.cloud_rate <= 0.0) {
    throw std::invalid_argument("ViewerFeed: options.cloud_rate must be positive and finite, is " +
                                std::to_string(options.cloud_rate));
  }
  if (!std::isfinite(options.level)) {
    throw std::invalid_argument("ViewerFeed: options.level is not finite");
  }
  if (options.thread_nice < 0 || options.thread_nice > 19) {
    throw std::invalid_argument("ViewerFeed: options.thread_nice must be in 0..19, is " +
                                std::to_string(options.thread_nice));
  }
  if (options.poll_period.count() < 0) {
    throw std::invalid_argument("ViewerFeed: options.poll_period is negative");
  }
  ChooseSurfaceRegion(Eigen::Matrix3Xd(3, 0), 1.0, options.region);  // checks the options
  impl_ = std::make_unique<Impl>(std::move(channel), std::move(model), std::move(visuals), options);
}

ViewerFeed::~ViewerFeed() { Stop(); }

void ViewerFeed::AddSink(std::shared_ptr<ViewerSink> sink) {
  if (!sink) throw std::invalid_argument("ViewerFeed::AddSink: null sink");
  std::lock_guard lock(impl_->mutex);
  if (impl_->started) throw std::logic_error("ViewerFeed::AddSink: the feed is already started");
  impl_->sinks.push_back(std::move(sink));
}

void ViewerFeed::Start() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->started) throw std::logic_error("ViewerFeed::Start: already started");
  impl_->started = true;
  impl_->thread = std::thread([impl = impl_.get()] { impl->Run(); });
}

void ViewerFeed::Stop() {
  {
    std::lock_guard lock(impl_->mutex);
    if (!impl_->started) return;
    impl_->stopping = true;
  }
  impl_->wake.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void ViewerFeed::Flush() {
  const std::uint64_t target = impl_->channel->frames_written();
  std::unique_lock lock(impl_->mutex);
  if (!impl_->started) throw std::logic_error("ViewerFeed::Flush: the feed is not started");
  if (impl_->finished) return;
  impl_->flush_requested = true;
  impl_->wake.notify_all();
  impl_->done.wait(lock, [&] { return impl_->processed_through >= target || impl_->finished; });
}

ViewerFeedStats ViewerFeed::stats() const {
  ViewerFeedStats s;
  s.frames_published = impl_->frames_published.load();
  s.frames_dropped = impl_->channel->dropped_frames();
  s.surfaces_made = impl_->surfaces_made.load();
  s.clouds_published = impl_->clouds_published.load();
  s.faulty_frames = impl_->faulty_frames.load();
  s.sink_errors = impl_->sink_errors.load();
  return s;
}

}  // namespace dac::visualization
