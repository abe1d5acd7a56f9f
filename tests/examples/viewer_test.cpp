// The experiment examples' browser viewer, end to end in headless Chromium: dac_lwr_phantom
// --viewer 0 serves the live page (the run waits for the browser, then keeps serving until the
// page's test report comes), and DIR/lwr_phantom.html replays the same run from disk. Both
// pages' reports of frame K are checked against the run: the URDF's links, the cloud's points, a
// surface, frame K's tool as the replay file holds it (decoded by the C++ decoder, the page's
// twin: the replay page must show exactly that, the live page what it received, to the replay's
// 0.1 mm step); what the renderer drew (the mesh's
// triangles and the cloud's points as the C++ side sent them, the robot's visuals, the tool), the
// surface's colour at points of the mesh, in the page and in a screenshot of the replay, and the
// clearance the page shows (its HUD's text, the plot's own axis).
#include <cstdio>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dac/systems/visualization/replay_codec.h"
#include "dac/systems/visualization/replay_recorder.h"
#include "examples/example_process.h"
#include "support/text_file.h"
#include "systems/visualization/headless_chromium.h"
#include "systems/visualization/page_report.h"

namespace dac::experiments {
namespace {

using test_support::CountOccurrences;
using test_support::ReadFile;

using nlohmann::json;
namespace vt = dac::visualization::testing;

constexpr int kFrame = 10;
// Points of the surface whose colour is checked, and how many must show it: the arm may hide a
// few (the tool is not checked: it sits in the flange).
constexpr int kSurfaceProbes = 9, kSurfaceSeen = 5;

// The messages of a replay page, as its decoder makes them (DecodeReplayPage).
json ReplayMessages(const std::filesystem::path& page) {
  return json::parse(visualization::DecodeReplayPage(ReadFile(page)));
}

json FrameK(const json& messages, int k) {
  for (const json& m : messages) {
    if (m["type"] == "frame" && k-- == 0) return m;
  }
  return json();
}

// The last message of `type` in the replay at or before time t (as the replay page shows it).
json LatestAt(const json& messages, const std::string& type, double t) {
  json latest;
  for (const json& m : messages) {
    if (m["type"] == type && m["t"].get<double>() <= t &&
        (latest.is_null() || m["t"].get<double>() >= latest["t"].get<double>())) {
      latest = m;
    }
  }
  return latest;
}

// The replay's message of `type` at time t (to the replay's 1 µs: the live page has the exact
// time), or null.
json MessageAt(const json& messages, const std::string& type, double t) {
  for (const json& m : messages) {
    if (m["type"] == type &&
        std::abs(m["t"].get<double>() - t) <= 0.5 / visualization::ReplaySteps::kTime) {
      return m;
    }
  }
  return json();
}

std::string PageQuery(int k = kFrame) {
  return "?test=1&frame=" + std::to_string(k) + "&probe_surface=" + std::to_string(kSurfaceProbes);
}

/// The first frame index >= `k` at whose time the replay holds a cloud and a surface (what its
/// page shows at a frame is the latest of each at or before it). The feed sends a cloud at most
/// at its rate of frame time, and a lagging feed (a loaded machine) sends its first cloud later:
/// frame K of the run may come before it. The live page, which holds frame K, takes the first
/// cloud after it instead.
int ReplayFrameWithCloudAndSurface(const json& messages, int k) {
  double first_cloud = std::numeric_limits<double>::infinity(), first_surface = first_cloud;
  for (const json& m : messages) {
    if (m["type"] == "cloud") first_cloud = std::min(first_cloud, m["t"].get<double>());
    if (m["type"] == "surface") first_surface = std::min(first_surface, m["t"].get<double>());
  }
  int index = 0;
  for (const json& m : messages) {
    if (m["type"] != "frame") continue;
    if (index >= k && m["t"].get<double>() >= std::max(first_cloud, first_surface)) return index;
    ++index;
  }
  return k;
}

// The report `r` of a page showing frame K of the run whose replay holds `messages`: the
// cloud and surface it drew are the replay's of the same time when it has them (the replay page
// shows those; the live page may show one the replay thinned out: then what it drew is what it
// received).
// `tolerance`: of the tool and the surface's points, 0 for the replay page (it shows the file's
// numbers), half the replay's step for the live page (it shows the numbers the file quantised).
void CheckReport(const json& r, const json& messages, const std::string& where, double tolerance,
                 int k = kFrame) {
  SCOPED_TRACE(where);
  const json frame = FrameK(messages, k);
  const int links = static_cast<int>(CountOccurrences(
      ReadFile(std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/lwr4plus.urdf"), "<link "));
  EXPECT_EQ(r["links"], links);
  EXPECT_GT(r["points"].get<int>(), 100);
  EXPECT_GT(r["surface_triangles"].get<int>(), 0);
  EXPECT_EQ(r["frame"], k);
  ASSERT_TRUE(frame.is_object());
  // The time to the replay's step (1 µs), exactly in the replay.
  EXPECT_NEAR(r["t"].get<double>(), frame["t"].get<double>(),
              tolerance > 0 ? 0.5 / visualization::ReplaySteps::kTime : 0.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r["tool"][i].get<double>(), frame["tool"][i].get<double>(), tolerance + 1e-12) << i;
  }
  EXPECT_GT(r["nonblank_pixels"].get<long>(), 0);

  const json cloud = MessageAt(messages, "cloud", r["cloud_t"].get<double>());
  const json surface = MessageAt(messages, "surface", r["surface_t"].get<double>());
  if (!cloud.is_null()) {
    EXPECT_EQ(r["points"], cloud["points"].size() / 3);
  }
  if (!surface.is_null()) {
    EXPECT_EQ(r["surface_triangles"], surface["indices"].size() / 3);
  }
  vt::ExpectDrawnAsSent(r, r["points"].get<long>(), r["surface_triangles"].get<long>(),
                        vt::RobotDrawCalls(messages[0]));
  // The centroids of the file's triangles: the replay's exactly (up to the sum's rounding), the
  // live page's (full precision) to the replay's step.
  vt::ExpectSurfaceProbes(r, surface, kSurfaceProbes, kSurfaceSeen, frame["engaged"].get<bool>(),
                          tolerance + 1e-9);
  if (tolerance == 0) {
    vt::ExpectClearanceShown(r, frame);
    return;
  }
  // The live page shows the clearance it received (full precision) to 0.1 mm, the file has it to
  // 1 µm: the two texts may differ in the last digit at a rounding boundary, never by more.
  if (frame["clearance"].is_null()) {
    EXPECT_EQ(r["clearance_text"], "—");
    return;
  }
  const double mm = 1000 * frame["clearance"].get<double>();
  EXPECT_NEAR(std::atof(r["clearance_text"].get<std::string>().c_str()), mm, 0.05 + 1e-3)
      << r["clearance_text"];
  ASSERT_TRUE(r["plot"]["clearance_mm"].is_array()) << r["plot"].dump();
  EXPECT_LE(r["plot"]["clearance_mm"][0].get<double>(), mm + 1e-3);
  EXPECT_GE(r["plot"]["clearance_mm"][1].get<double>(), mm - 1e-3);
}

// The replay page of frame K from disk: its report (checked) and a screenshot of the same frame
// showing the surface's colour where the report saw it.
void CheckReplay(const std::filesystem::path& page, const json& messages,
                 const std::filesystem::path& dir, const std::string& where) {
  std::filesystem::create_directories(dir);
  const int k = ReplayFrameWithCloudAndSurface(messages, kFrame);
  SCOPED_TRACE("replay frame " + std::to_string(k));
  const std::string dom = vt::DumpDom("file://" + page.string() + PageQuery(k), dir);
  const std::string text = vt::TestReportFromDom(dom);
  ASSERT_FALSE(text.empty()) << "no report in the DOM:\n"
                             << vt::WithoutBusNoise(dom).substr(0, 3000);
  const json r = json::parse(text);
  EXPECT_EQ(vt::ElementText(dom, "dac-clearance"), vt::ClearanceText(FrameK(messages, k))) << where;
  // The replay shows the latest cloud and surface it kept at or before frame K.
  const double t = FrameK(messages, k)["t"].get<double>();
  const json surface = LatestAt(messages, "surface", t);
  ASSERT_TRUE(surface.is_object()) << where;
  EXPECT_EQ(r["surface_t"], surface["t"]) << where;
  EXPECT_EQ(r["cloud_t"], LatestAt(messages, "cloud", t)["t"]) << where;
  CheckReport(r, messages, where, 0.0, k);
  const auto png = dir / "frame.png";
  ASSERT_TRUE(vt::Screenshot("file://" + page.string() + "?frame=" + std::to_string(k), png, dir,
                             1280, 800))
      << where;
  SCOPED_TRACE(where);
  vt::ExpectScreenshotShows(png, r, kSurfaceSeen, FrameK(messages, k)["engaged"].get<bool>(),
                            false);
}

TEST(ExampleViewer, LwrPhantomLiveAndReplayPagesShowTheRun) {
  const auto out = testing::OutputDir("example_viewer");
  const std::string command = "timeout 120 " + testing::ExamplePath("dac_lwr_phantom") +
                              " --duration 1 --no-plots --out " + out.string() +
                              " --viewer 0 --viewer-wait 60 --viewer-keep 60 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  std::unique_ptr<vt::Chromium> browser;
  const std::regex url(R"(viewer: (http://127\.0\.0\.1:[0-9]+/)\n)");
  char line[8192];
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    output += line;
    std::cmatch m;
    if (!browser && std::regex_match(line, m, url)) {
      browser = std::make_unique<vt::Chromium>(std::vector<std::string>{"--window-size=800,600"},
                                               m[1].str() + PageQuery(), out);
    }
  }
  const int status = pclose(pipe);
  ASSERT_TRUE(browser) << "no viewer URL printed:\n" << output;
  const std::string browser_log = browser->Log();
  browser->Kill();
  ASSERT_EQ(WEXITSTATUS(status), 0) << output;

  const auto page = out / "lwr_phantom.html";
  ASSERT_TRUE(std::filesystem::exists(page)) << output;
  EXPECT_NE(output.find(page.string()), std::string::npos) << "the replay is listed in the files";
  const json messages = ReplayMessages(page);
  ASSERT_GT(messages.size(), static_cast<std::size_t>(kFrame + 1));
  EXPECT_EQ(messages[0]["type"], "scene");

  // Live: the report the page POSTed, printed by the example.
  const std::regex report_line(R"(viewer: test report (\{[^\n]*\}))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(output, m, report_line)) << output << "\n" << browser_log;
  CheckReport(json::parse(m[1].str()), messages, "live",
              0.5 / visualization::ReplaySteps::kPosition);

  // Replay: the same run from the file, no server.
  CheckReplay(page, messages, out / "replay", "replay");
}

TEST(ExampleViewer, APortInUseStopsTheExampleWithAClearError) {
  // A first run holds a port (it waits for a browser that never comes); a second on the same port
  // stops at once naming it.
  const auto out = testing::OutputDir("example_viewer_port");
  const std::string first = testing::ExamplePath("dac_lwr_phantom") +
                            " --duration 0.1 --no-plots --out " + (out / "a").string() +
                            " --viewer 0 --viewer-wait 3 2>&1";
  FILE* pipe = popen(first.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char line[4096];
  std::string port;
  while (port.empty() && std::fgets(line, sizeof line, pipe) != nullptr) {
    std::cmatch m;
    if (std::regex_search(line, m, std::regex(R"(127\.0\.0\.1:([0-9]+)/)"))) port = m[1];
  }
  ASSERT_FALSE(port.empty());
  const auto second = testing::RunProcess(testing::ExamplePath("dac_lwr_phantom") +
                                          " --duration 0.1 --no-plots --out " +
                                          (out / "b").string() + " --viewer " + port);
  EXPECT_EQ(second.exit_code, 1) << second.output;
  EXPECT_NE(second.output.find("127.0.0.1:" + port), std::string::npos) << second.output;
  EXPECT_NE(second.output.find("in use"), std::string::npos) << second.output;
  pclose(pipe);  // the first run gives up waiting after 3 s and finishes
}

TEST(ExampleViewer, LwrDeployWritesAReplayOfTheRobotItServedLive) {
  // dac_lwr_deploy against the emulated KRC and the marker stream (run_on_one_machine.sh, on
  // ports of its own), with the viewer's Visualizer in its real-time diagram.
  const auto out = testing::OutputDir("example_viewer_deploy");
  const auto script = std::string(DAC_SOURCE_DIR) + "/examples/lwr_deploy/run_on_one_machine.sh";
  const auto run = testing::RunProcess(
      "FRI_PORT=49738 MARKER_PORT=49750 DAC_BIN=" + std::string(DAC_BINARY_DIR) +
      "/bin timeout 120 bash " + script + " " + out.string() + " 2 -- --no-plots --viewer 0");
  const std::string log = ReadFile(out / "lwr_deploy.log");
  // 0, or 3 if a loaded machine made the emulated link fault at the end (the outputs are written
  // either way); this test is about the viewer, test_lwr_deploy about the run.
  ASSERT_TRUE(run.exit_code == 0 || run.exit_code == 3) << run.output << log;
  EXPECT_TRUE(std::regex_search(log, std::regex(R"(viewer: http://127\.0\.0\.1:[0-9]+/)"))) << log;
  const auto page = out / "lwr_deploy.html";
  ASSERT_TRUE(std::filesystem::exists(page)) << log;
  const json messages = ReplayMessages(page);
  const json frame = FrameK(messages, kFrame);
  ASSERT_TRUE(frame.is_object()) << "fewer than " << kFrame + 1 << " frames";
  // 30 Hz rounded to whole 1 ms FRI cycles: a frame every 33 ms of robot time.
  EXPECT_NEAR(frame["t"].get<double>(), kFrame * 0.033, 1e-9);
  CheckReplay(page, messages, out / "replay", "deploy replay");
}

}  // namespace
}  // namespace dac::experiments
