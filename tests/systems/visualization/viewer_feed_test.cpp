// ViewerFeed: the messages of a simulated run parse as JSON with the protocol's fields, in
// order (scene first, then time order), with one pose per link and the tool exact; the surface
// is made when a cloud is sent, at most surface_rate times a second; clouds go out at most
// cloud_rate times a second (the newest then, and the last at Stop); Stop drains; NaN input
// gives nulls and a counted fault; a throwing sink is counted.
#include "dac/systems/visualization/viewer_feed.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "dac/systems/analysis/simulator.h"
#include "visualization_test_support.h"

namespace dac::visualization {
namespace {

using nlohmann::json;

class CollectingSink final : public ViewerSink {
 public:
  void Publish(std::string_view type, const std::string& text) override {
    std::lock_guard lock(mutex_);
    messages_.emplace_back(std::string(type), json::parse(text));
  }
  std::vector<std::pair<std::string, json>> messages() const {
    std::lock_guard lock(mutex_);
    return messages_;
  }
  std::vector<json> Of(const std::string& type) const {
    std::vector<json> out;
    for (const auto& [t, m] : messages()) {
      if (t == type) out.push_back(m);
    }
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, json>> messages_;
};

class ThrowingSink final : public ViewerSink {
 public:
  void Publish(std::string_view, const std::string&) override { throw std::runtime_error("down"); }
};

// Takes frames, clouds and surfaces as numbers (as ReplayRecorder), the scene as text.
class ArraySink final : public ViewerSink {
 public:
  bool PublishFrame(const ViewerFrame& f) override {
    std::lock_guard lock(mutex_);
    json poses = nullptr;
    if (f.have_link_poses) {
      poses = json::array();
      for (std::size_t l = 0; l < f.link_poses.size() / 7; ++l) {
        poses.push_back(
            std::vector<double>(f.link_poses.begin() + 7 * l, f.link_poses.begin() + 7 * (l + 1)));
      }
    }
    arrays_.push_back({{"type", "frame"},
                       {"t", f.t},
                       {"link_poses", poses},
                       {"tool", f.tool},
                       {"force", f.force},
                       {"engaged", f.engaged},
                       {"level_set", f.level_set},
                       {"clearance", f.clearance ? json(*f.clearance) : json(nullptr)},
                       {"dropped", f.dropped}});
    return true;
  }
  void Publish(std::string_view type, const std::string& text) override {
    std::lock_guard lock(mutex_);
    texts_.emplace_back(type, json::parse(text));
  }
  bool PublishCloud(double t, std::span<const double> points) override {
    std::lock_guard lock(mutex_);
    arrays_.push_back({{"type", "cloud"},
                       {"t", t},
                       {"points", std::vector<double>(points.begin(), points.end())}});
    return true;
  }
  bool PublishSurface(double t, std::span<const double> vertices,
                      std::span<const std::uint32_t> indices) override {
    std::lock_guard lock(mutex_);
    arrays_.push_back({{"type", "surface"},
                       {"t", t},
                       {"vertices", std::vector<double>(vertices.begin(), vertices.end())},
                       {"indices", std::vector<std::uint32_t>(indices.begin(), indices.end())}});
    return true;
  }
  std::vector<json> arrays() const {
    std::lock_guard lock(mutex_);
    return arrays_;
  }
  std::vector<std::pair<std::string, json>> texts() const {
    std::lock_guard lock(mutex_);
    return texts_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<json> arrays_;
  std::vector<std::pair<std::string, json>> texts_;
};

struct Robot {
  multibody::RobotModel model;
  RobotVisuals visuals;
};

Robot Load(const std::string& file) {
  auto model = multibody::RobotModel::FromUrdfFile(test::ModelPath(file));
  RobotVisuals visuals = LoadRobotVisuals(test::ModelPath(file), model);
  return {model, std::move(visuals)};
}

TEST(ViewerFeed, SimulatedRunGivesTheProtocolsMessagesInOrder) {
  const Robot lwr = Load("lwr4plus.urdf");
  // The cloud moves 1 mm every 0.1 s; surfaces at most 5 per second.
  auto d = test::MakeVisualizerDiagram(7, {}, test::BlobField(), 0.1, 1e-3);
  auto sink = std::make_shared<CollectingSink>();
  ViewerFeed feed(d.visualizer->channel(), lwr.model, lwr.visuals);
  feed.AddSink(sink);
  feed.Start();
  systems::Simulator simulator(*d.diagram);
  for (int k = 0; k < 30; ++k) {  // the feed takes each frame before the next is written
    simulator.AdvanceTo(k / 30.0 + 0.01);
    feed.Flush();
  }

  const auto messages = sink->messages();
  ASSERT_FALSE(messages.empty());
  EXPECT_EQ(messages[0].first, "scene");
  double last_t = -1;
  for (std::size_t i = 1; i < messages.size(); ++i) {
    const json& m = messages[i].second;
    EXPECT_EQ(m.at("type"), messages[i].first);
    EXPECT_NE(messages[i].first, "scene");
    EXPECT_GE(m.at("t").get<double>(), last_t) << "time order";
    last_t = m.at("t").get<double>();
  }

  const json& scene = messages[0].second;
  ASSERT_EQ(scene.at("links").size(), lwr.model.link_names().size());
  EXPECT_EQ(scene["links"][1]["name"], "link_1");
  const json& cylinder = scene["links"][1]["visuals"][1];
  EXPECT_EQ(cylinder["shape"], "cylinder");
  EXPECT_DOUBLE_EQ(cylinder["radius"].get<double>(), 0.06);
  EXPECT_EQ(cylinder["origin"].size(), 16u);
  EXPECT_DOUBLE_EQ(cylinder["origin"][14].get<double>(), 0.1);  // column-major: z of the origin
  EXPECT_EQ(cylinder["color"].size(), 4u);
  const constraints::ImplicitField field = test::BlobField();
  EXPECT_DOUBLE_EQ(scene["threshold"].get<double>(), field.threshold());
  EXPECT_EQ(scene["level"].get<double>(), kConstraintSurfaceLevel);
  EXPECT_EQ(scene["region"]["lower"].size(), 3u);
  EXPECT_TRUE(scene["warnings"].empty());

  const auto frames = sink->Of("frame");
  ASSERT_EQ(frames.size(), 30u);
  EXPECT_EQ(feed.frames_published(), 30u);
  auto workspace = lwr.model.MakeWorkspace();
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const json& f = frames[k];
    const double t = static_cast<double>(k) * (1.0 / 30.0);
    EXPECT_EQ(f["t"].get<double>(), t);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(f["tool"][i].get<double>(), test::Ramp::Value(1.0, i, t)) << "exact";
      EXPECT_EQ(f["force"][i].get<double>(), test::Ramp::Value(2.0, i, t));
    }
    EXPECT_EQ(f["engaged"].get<bool>(), t > 0.5);
    EXPECT_EQ(f["level_set"].get<double>(), 3.0 * t);
    EXPECT_TRUE(f["clearance"].is_null());
    EXPECT_EQ(f["dropped"].get<int>(), 0);
    ASSERT_EQ(f["link_poses"].size(), lwr.model.link_names().size());
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q[i] = test::Ramp::Value(0.1, i, t);
    const Eigen::Isometry3d pose = lwr.model.LinkPose(workspace, q, 7);
    const json& p = f["link_poses"][7];
    ASSERT_EQ(p.size(), 7u);
    EXPECT_NEAR(p[0].get<double>(), pose.translation().x(), 1e-12);
    EXPECT_NEAR(p[2].get<double>(), pose.translation().z(), 1e-12);
    const Eigen::Quaterniond r(p[3].get<double>(), p[4].get<double>(), p[5].get<double>(),
                               p[6].get<double>());
    EXPECT_TRUE(r.toRotationMatrix().isApprox(pose.rotation(), 1e-12));
  }

  // 10 clouds (one per 0.1 s), surfaces at most every 0.2 s of frame time.
  const auto clouds = sink->Of("cloud");
  EXPECT_EQ(clouds.size(), 10u);
  EXPECT_EQ(clouds[0]["points"].size(), 3u * 27u);
  const auto surfaces = sink->Of("surface");
  ASSERT_GE(surfaces.size(), 4u);  // from t = 0, at least 0.2 s of frame time apart
  ASSERT_LE(surfaces.size(), 5u);
  EXPECT_EQ(feed.surfaces_made(), surfaces.size());
  EXPECT_EQ(surfaces[0]["t"].get<double>(), 0.0);
  for (std::size_t i = 1; i < surfaces.size(); ++i) {
    EXPECT_GE(surfaces[i]["t"].get<double>() - surfaces[i - 1]["t"].get<double>(), 0.2 - 1e-9);
  }
  for (const json& s : surfaces) {
    EXPECT_FALSE(s["vertices"].empty());
    EXPECT_EQ(s["indices"].size() % 3, 0u);
    for (const json& x : s["vertices"]) {
      const double v = x.get<double>();
      EXPECT_NEAR(v * 1e6, std::round(v * 1e6), 1e-6) << "rounded to 1e-6 m";
    }
  }
  feed.Stop();
  // After Stop the last surface is that of the last cloud (Stop makes one the rate held back).
  const auto all = sink->messages();
  std::size_t last_cloud = 0, last_surface = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (all[i].first == "cloud") last_cloud = i;
    if (all[i].first == "surface") last_surface = i;
  }
  EXPECT_GT(last_surface, last_cloud);
}

TEST(ViewerFeed, ASinkThatTakesNumbersGetsTheNumbersTheTextSinkGets) {
  const Robot lwr = Load("lwr4plus.urdf");
  auto d = test::MakeVisualizerDiagram(7, {}, test::BlobField(), 0.1, 1e-3);
  auto text = std::make_shared<CollectingSink>();
  auto arrays = std::make_shared<ArraySink>();
  ViewerFeed feed(d.visualizer->channel(), lwr.model, lwr.visuals);
  feed.AddSink(arrays);  // first: the text is still written for the sink after it
  feed.AddSink(text);
  feed.Start();
  systems::Simulator simulator(*d.diagram);
  for (int k = 0; k < 15; ++k) {
    simulator.AdvanceTo(k / 30.0 + 0.01);
    feed.Flush();
  }
  feed.Stop();
  // The frames, clouds and surfaces of the text, in order, are the numbers' (the same doubles:
  // the text holds each one's shortest exact form); the number sink got only the scene as text.
  std::vector<json> expected;
  for (const auto& [type, m] : text->messages()) {
    if (type != "scene") expected.push_back(m);
  }
  ASSERT_GE(expected.size(), 15u + 6u);
  EXPECT_EQ(arrays->arrays(), expected);
  ASSERT_EQ(arrays->texts().size(), 1u);
  EXPECT_EQ(arrays->texts()[0].first, "scene");
}

TEST(ViewerFeed, StopDrainsEverythingWrittenSoFar) {
  const Robot planar = Load("planar2.urdf");
  auto channel = std::make_shared<VisualizerChannel>(2, 256, 100);
  auto sink = std::make_shared<CollectingSink>();
  ViewerFeedOptions options;
  options.poll_period = std::chrono::milliseconds(1000);  // only Stop wakes it
  ViewerFeed feed(channel, planar.model, planar.visuals, options);
  feed.AddSink(sink);
  feed.Start();
  const double q[2] = {0.1, 0.2};
  for (int k = 0; k < 200; ++k) {
    channel->WriteFrame(k * 0.01, q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), false, 0.0,
                        false, 0.0);
  }
  feed.Stop();
  EXPECT_EQ(sink->Of("frame").size(), 200u);
  EXPECT_EQ(sink->messages().front().first, "scene");
  EXPECT_TRUE(sink->messages().front().second["threshold"].is_null()) << "no cloud came";
  EXPECT_EQ(sink->Of("frame")[0]["link_poses"].size(), planar.model.link_names().size());
  feed.Stop();   // idempotent
  feed.Flush();  // after Stop: returns
}

TEST(ViewerFeed, NonFiniteInputGivesNullsAndACountedFault) {
  const Robot planar = Load("planar2.urdf");
  auto channel = std::make_shared<VisualizerChannel>(2, 16, 100);
  auto sink = std::make_shared<CollectingSink>();
  ViewerFeed feed(channel, planar.model, planar.visuals);
  feed.AddSink(sink);
  feed.Start();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double bad_q[2] = {nan, 0.0};
  const double good_q[2] = {0.0, 0.0};
  channel->WriteFrame(0.0, bad_q, Eigen::Vector3d(nan, 1, 2), Eigen::Vector3d::Zero(), true,
                      std::numeric_limits<double>::infinity(), true, nan);
  channel->WriteFrame(0.1, good_q, Eigen::Vector3d(0, 1, 2), Eigen::Vector3d::Zero(), true, 0.5,
                      true, 0.25);
  feed.Flush();
  const auto frames = sink->Of("frame");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(frames[0]["link_poses"].is_null());
  EXPECT_TRUE(frames[0]["tool"][0].is_null());
  EXPECT_EQ(frames[0]["tool"][1].get<double>(), 1.0);
  EXPECT_TRUE(frames[0]["level_set"].is_null());
  EXPECT_TRUE(frames[0]["clearance"].is_null());
  EXPECT_EQ(frames[1]["link_poses"].size(), 4u);
  EXPECT_EQ(frames[1]["clearance"].get<double>(), 0.25);
  EXPECT_EQ(feed.stats().faulty_frames, 1u);
}

TEST(ViewerFeed, DroppedFramesAreReportedAndAThrowingSinkIsCounted) {
  const Robot planar = Load("planar2.urdf");
  auto channel = std::make_shared<VisualizerChannel>(2, 4, 100);
  const double q[2] = {0.0, 0.0};
  for (int k = 0; k < 10; ++k) {
    channel->WriteFrame(k, q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), false, 0.0, false,
                        0.0);
  }
  auto sink = std::make_shared<CollectingSink>();
  ViewerFeed feed(channel, planar.model, planar.visuals);
  feed.AddSink(std::make_shared<ThrowingSink>());
  feed.AddSink(sink);
  feed.Start();
  feed.Flush();
  const auto frames = sink->Of("frame");
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(frames[0]["t"].get<double>(), 6.0);
  EXPECT_EQ(frames[0]["dropped"].get<int>(), 6);
  EXPECT_EQ(feed.frames_dropped(), 6u);
  EXPECT_EQ(feed.stats().sink_errors, 5u);  // the scene and four frames
  EXPECT_THROW(feed.AddSink(sink), std::logic_error);
}

TEST(ViewerFeed, MismatchesAreNamed) {
  const Robot planar = Load("planar2.urdf");
  const Robot lwr = Load("lwr4plus.urdf");
  EXPECT_THROW(ViewerFeed(nullptr, planar.model, planar.visuals), std::invalid_argument);
  EXPECT_THROW(
      ViewerFeed(std::make_shared<VisualizerChannel>(7, 8, 10), planar.model, planar.visuals),
      std::invalid_argument);
  EXPECT_THROW(ViewerFeed(std::make_shared<VisualizerChannel>(7, 8, 10), lwr.model, planar.visuals),
               std::invalid_argument);
  ViewerFeedOptions bad;
  bad.surface_rate = 0.0;
  EXPECT_THROW(
      ViewerFeed(std::make_shared<VisualizerChannel>(2, 8, 10), planar.model, planar.visuals, bad),
      std::invalid_argument);
  ViewerFeedOptions bad_cloud_rate;
  bad_cloud_rate.cloud_rate = std::numeric_limits<double>::infinity();
  try {
    ViewerFeed(std::make_shared<VisualizerChannel>(2, 8, 10), planar.model, planar.visuals,
               bad_cloud_rate);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cloud_rate"), std::string::npos) << e.what();
  }
  ViewerFeedOptions bad_nice;
  bad_nice.thread_nice = -1;
  EXPECT_THROW(ViewerFeed(std::make_shared<VisualizerChannel>(2, 8, 10), planar.model,
                          planar.visuals, bad_nice),
               std::invalid_argument);
  ViewerFeed feed(std::make_shared<VisualizerChannel>(2, 8, 10), planar.model, planar.visuals);
  EXPECT_THROW(feed.Flush(), std::logic_error);
}

TEST(ViewerFeed, CloudsGoOutAtMostCloudRateTheNewestThenAndStopSendsTheLastOne) {
  // The cloud moves at every 30 Hz frame (1 mm per 1/30 s), for 1 s: 30 clouds written.
  const Robot lwr = Load("lwr4plus.urdf");
  // Every changed cloud written into the channel: the feed's rate alone thins them.
  auto d =
      test::MakeVisualizerDiagram(7, {.cloud_period = 0.0}, test::BlobField(), 1.0 / 30.0, 1e-3);
  auto sink = std::make_shared<CollectingSink>();
  ViewerFeedOptions options;
  options.cloud_rate = 4.0;  // at most one per 0.25 s of frame time
  options.surface_rate = 100.0;
  ViewerFeed feed(d.visualizer->channel(), lwr.model, lwr.visuals, options);
  feed.AddSink(sink);
  feed.Start();
  systems::Simulator simulator(*d.diagram);
  for (int k = 0; k < 30; ++k) {  // the feed takes each frame before the next is written
    simulator.AdvanceTo(k / 30.0 + 0.01);
    feed.Flush();
  }
  feed.Stop();
  const auto clouds = sink->Of("cloud");
  const auto surfaces = sink->Of("surface");
  // At t = 0, 0.2667, 0.5333, 0.8 (the first frames 0.25 s after the last sent), and at Stop
  // the newest, that of the last frame (t = 29/30).
  ASSERT_EQ(clouds.size(), 5u);
  for (std::size_t i = 1; i + 1 < clouds.size(); ++i) {
    EXPECT_GE(clouds[i]["t"].get<double>() - clouds[i - 1]["t"].get<double>(), 0.25 - 1e-9);
  }
  EXPECT_DOUBLE_EQ(clouds.back()["t"].get<double>(), 29.0 / 30.0);
  EXPECT_EQ(feed.stats().clouds_published, 5u);
  // Each cloud sent is that of its frame: the blob moved 1 mm per frame in x.
  const double x0 = clouds[0]["points"][0].get<double>();
  for (const json& c : clouds) {
    const double frame = std::round(c["t"].get<double>() * 30.0);
    EXPECT_NEAR(c["points"][0].get<double>() - x0, 1e-3 * frame, 1e-6) << c["t"];
  }
  // A surface per cloud sent (the surface rate allows it), none of a cloud not sent.
  EXPECT_EQ(surfaces.size(), clouds.size());
}

}  // namespace
}  // namespace dac::visualization
