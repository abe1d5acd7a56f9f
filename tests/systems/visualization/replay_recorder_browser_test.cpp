// ReplayRecorder's page in a real browser, opened from disk (file://, no server, no network):
// headless Chromium's --dump-dom of run.html?test=1&frame=K&probe_surface=2 gives the page's test
// report (what it shows and what its renderer drew: the C++ side's frame decoded, which is the
// frame sent to the replay's steps), and a screenshot of frame K shows the surface's and the
// tool's colours where the report says they are seen. With ?test=decode the page writes what
// its JavaScript decoder made of the file: the C++ decoder's messages exactly.
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "dac/systems/visualization/replay_codec.h"
#include "dac/systems/visualization/replay_recorder.h"
#include "support/text_file.h"
#include "systems/visualization/headless_chromium.h"
#include "systems/visualization/replay_checks.h"
#include "systems/visualization/viewer_messages.h"

namespace dac::visualization {
namespace {

using nlohmann::json;
namespace t = testing;

void Publish(ViewerSink& s, const json& m) { s.Publish(m["type"].get<std::string>(), m.dump()); }

// A 3 s run at 30 Hz whose cloud grows with time (so the cloud shown tells which one it is).
constexpr int kLinks = 8, kFrames = 90;
int GridAt(int k) { return 4 + k / 3; }

std::filesystem::path RecordRun(const std::filesystem::path& dir) {
  // A cloud kept every 0.1 s (every third frame), a surface every 0.5 s.
  ReplayRecorder r({.cloud_period = 0.1, .surface_period = 0.5});
  Publish(r, t::SceneMessage(kLinks));
  for (int k = 0; k < kFrames; ++k) {
    Publish(r, t::CloudMessage(k / 30.0, GridAt(k)));
    Publish(r, t::SurfaceMessage(k / 30.0));
    Publish(r, t::FrameMessage(k, kLinks));
  }
  const auto path = dir / "run.html";
  r.WriteHtml(path, "replay test");
  return path;
}

// The page's test report of frame k of the recorded run (and the DOM it came in).
json ReportOfFrame(const std::filesystem::path& page, int k, const std::filesystem::path& dir,
                   std::string* dom_out = nullptr) {
  const std::string dom =
      t::DumpDom("file://" + page.string() + "?test=1&frame=" + std::to_string(k) +
                     "&probe_surface=" + std::to_string(t::kSurfaceProbes),
                 dir);
  if (dom_out != nullptr) *dom_out = dom;
  const std::string text = t::TestReportFromDom(dom);
  EXPECT_FALSE(text.empty()) << "no report in the DOM:\n"
                             << t::WithoutBusNoise(dom).substr(0, 3000);
  return text.empty() ? json() : json::parse(text);
}

TEST(ReplayRecorderBrowser, TheReplayPageFromDiskShowsFrameKWithTheLatestCloudBeforeIt) {
  const auto dir = t::FreshDir("replay_recorder_browser");
  const auto page = RecordRun(dir);
  constexpr int kFrame = 47;  // t = 1.5667 s: the latest kept cloud is frame 45's (t = 1.5)
  std::string dom;
  const json r = ReportOfFrame(page, kFrame, dir, &dom);
  ASSERT_TRUE(r.is_object());
  // Frame K as the file holds it (the C++ decoder's): the frame sent, to the steps.
  const json messages = json::parse(DecodeReplayPage(test_support::ReadFile(page)));
  const json shown = messages[1 + kFrame];
  ASSERT_EQ(shown["type"], "frame");
  t::ExpectToTheStep(shown, t::FrameMessage(kFrame, kLinks));
  t::ExpectReportShowsFrame(r, kFrame, kLinks, GridAt(45) * GridAt(45), shown);
  // The HUD's clearance in the page's DOM: frame K's (12.0 mm), as the C++ side sent it.
  EXPECT_EQ(t::ElementText(dom, "dac-clearance"), t::ClearanceText(shown));
  EXPECT_EQ(t::ClearanceText(shown), t::ClearanceText(t::FrameMessage(kFrame, kLinks)));
}

// A run of awkward numbers: a scene with a mesh, frames whose numbers need 1, 2 and 4 bytes
// (still, slow, and jumps of metres and of hours), negative and fractional values at every step,
// frames without clearance, a cloud unchanged (written once), an empty surface, a refused frame;
// seed 2 adds a cloud of 200 000 scattered points, so that the payload passes the 1 MiB from
// which it is deflated in two halves at once (replay_codec.h).
std::filesystem::path RecordAwkwardRun(const std::filesystem::path& dir, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  ReplayRecorder r({.cloud_period = 0, .surface_period = 0});
  json scene = t::SceneMessage(3);
  json mesh = {{"shape", "mesh"}, {"origin", t::Identity16()}, {"color", {0.5, 0.5, 0.5, 1.0}}};
  std::vector<double> vertices;
  for (int i = 0; i < 30; ++i) vertices.push_back(0.1 * unit(random));
  mesh["vertices"] = vertices;
  mesh["indices"] = {0, 1, 2, 9, 8, 7, 3, 4, 5};
  scene["links"][1]["visuals"].push_back(mesh);
  Publish(r, scene);
  double t = 0;
  for (int k = 0; k < 40; ++k) {
    t += k == 20 ? 2000.0 : 1.0 / 30.0;  // a jump of 2000 s: 4-byte time deltas
    json f = t::FrameMessage(k, 3);
    f["t"] = t;
    for (auto& pose : f["link_poses"]) {
      for (int i = 0; i < 7; ++i) pose[i] = (k % 7 == 0 ? 3.0 : 0.01) * unit(random);
    }
    f["tool"] = {unit(random), -2.0 * unit(random), k == 30 ? 150.0 : 0.0};
    f["force"] = {20 * unit(random), 1e-4, -1e-3 * k};
    f["level_set"] = unit(random) * (k % 2 ? 1e-5 : 2.0);
    f["dropped"] = k * k * 1000;
    if (k == 11) f["tool"][0] = std::nan("");  // refused (written null)
    try {
      Publish(r, f);
    } catch (const std::invalid_argument&) {
      EXPECT_EQ(k, 11);
    }
    if (seed == 2 && k == 35) {
      std::vector<double> points(3 * 200'000);
      for (double& x : points) x = 0.05 * unit(random);
      Publish(r, json{{"type", "cloud"}, {"t", t}, {"points", points}});
    }
    if (k % 10 == 0) {
      json cloud = t::CloudMessage(k < 20 ? 0.0 : t, 5);
      cloud["t"] = t;
      Publish(r, cloud);
      json surface = t::SurfaceMessage(t);
      if (k == 30) surface["vertices"] = json::array(), surface["indices"] = json::array();
      Publish(r, surface);
    }
  }
  EXPECT_EQ(r.num_refused(), 1u);
  EXPECT_EQ(r.num_cloud_blocks(), seed == 2 ? 4u : 3u);  // t = 0 and 10 the same, then moving
  const auto path = dir / ("awkward_" + std::to_string(seed) + ".html");
  r.WriteHtml(path, "awkward numbers");
  return path;
}

TEST(ReplayRecorderBrowser, ThePagesDecoderDecodesTheFileAsTheCppDecoderDoes) {
  const auto dir = t::FreshDir("replay_recorder_decode");
  for (unsigned seed : {1u, 2u}) {
    const auto page = RecordAwkwardRun(dir, seed);
    const json cpp = json::parse(DecodeReplayPage(test_support::ReadFile(page)));
    const std::string dom = t::DumpDom("file://" + page.string() + "?test=decode", dir);
    const std::string text = t::TestReportFromDom(dom);
    ASSERT_FALSE(text.empty()) << "no decode in the DOM:\n"
                               << t::WithoutBusNoise(dom).substr(0, 3000);
    const json js = json::parse(text);
    ASSERT_EQ(js.size(), cpp.size());
    for (std::size_t i = 0; i < cpp.size(); ++i) {
      // Every number the very same double (json's == compares numbers by value).
      EXPECT_EQ(js[i], cpp[i]) << "message " << i << " (seed " << seed << ")";
    }
    EXPECT_EQ(cpp[0]["links"][1]["visuals"][2]["indices"], json({0, 1, 2, 9, 8, 7, 3, 4, 5}));
  }
}

// The fraction of a PNG's pixels that differ from its most common colour (Debian's python3 with
// python3-matplotlib decodes it); negative if it could not be read.
double NonBackgroundFraction(const std::filesystem::path& png) {
  const std::string command =
      "/usr/bin/python3 -c \"import sys, numpy as np, matplotlib.image as m; a = "
      "m.imread(sys.argv[1]);"
      "a = (a[..., :3] * 255).round().astype(int).reshape(-1, 3);"
      "v, c = np.unique(a, axis=0, return_counts=True); bg = v[c.argmax()];"
      "print((np.abs(a - bg).max(axis=1) > 3).mean())\" '" +
      png.string() + "' 2>&1";
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return -1;
  char buffer[256] = {0};
  const bool got = std::fgets(buffer, sizeof buffer, p) != nullptr;
  pclose(p);
  return got ? std::atof(buffer) : -1;
}

TEST(ReplayRecorderBrowser, AScreenshotOfTheReplayShowsTheSurfaceAndTheToolWhereTheyAre) {
  const auto dir = t::FreshDir("replay_recorder_screenshot");
  const auto page = RecordRun(dir);
  constexpr int kFrame = 60;  // free: the surface green
  const json r = ReportOfFrame(page, kFrame, dir);
  ASSERT_TRUE(r.is_object());
  const auto png = dir / "replay.png";
  ASSERT_TRUE(t::Screenshot("file://" + page.string() + "?frame=" + std::to_string(kFrame), png,
                            dir, 1280, 800));
  const double fraction = NonBackgroundFraction(png);
  EXPECT_GT(fraction, 0.01) << png;  // the robot, the cloud, the grid, the HUD and the plot
  EXPECT_LT(fraction, 0.99) << png;
  t::ExpectScreenshotShows(png, r, t::kSurfaceProbes,
                           t::FrameMessage(kFrame, kLinks)["engaged"].get<bool>(), true);
  // Frame 60 has no clearance: the HUD says so.
  t::ExpectClearanceShown(r, t::FrameMessage(kFrame, kLinks));
  EXPECT_EQ(r["clearance_text"], "—");
}

}  // namespace
}  // namespace dac::visualization
