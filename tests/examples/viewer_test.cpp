// The experiment examples' browser viewer, end to end in headless Chromium: dac_lwr_phantom
// --viewer 0 serves the live page (the run waits for the browser, then keeps serving until the
// page's test report comes), and DIR/lwr_phantom.html replays the same run from disk. Both
// pages' reports of frame K are checked against the run: the URDF's links, the cloud's points, a
// surface, frame K's tool as the replay file holds it, a canvas that is not blank.
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "examples/example_process.h"
#include "support/text_file.h"
#include "systems/visualization/headless_chromium.h"

namespace dac::examples {
namespace {

using test_support::CountOccurrences;
using test_support::ReadFile;

using nlohmann::json;
namespace vt = dac::visualization::testing;

constexpr int kFrame = 10;

// The messages inlined in a replay page.
json ReplayMessages(const std::filesystem::path& page) {
  const std::string text = ReadFile(page);
  const std::string open = "<script type=\"application/json\" id=\"dac-replay-data\">";
  const std::size_t begin = text.find(open);
  if (begin == std::string::npos) return json::array();
  const std::size_t end = text.find("</script>", begin);
  return json::parse(text.substr(begin + open.size(), end - begin - open.size()));
}

json FrameK(const json& messages, int k) {
  for (const json& m : messages) {
    if (m["type"] == "frame" && k-- == 0) return m;
  }
  return json();
}

void CheckReport(const json& r, const json& frame, const std::string& where) {
  SCOPED_TRACE(where);
  const int links = static_cast<int>(CountOccurrences(
      ReadFile(std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/lwr4plus.urdf"), "<link "));
  EXPECT_EQ(r["links"], links);
  EXPECT_GT(r["points"].get<int>(), 100);
  EXPECT_GT(r["surface_triangles"].get<int>(), 0);
  EXPECT_EQ(r["frame"], kFrame);
  ASSERT_TRUE(frame.is_object());
  EXPECT_DOUBLE_EQ(r["t"].get<double>(), frame["t"].get<double>());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r["tool"][i].get<double>(), frame["tool"][i].get<double>(), 1e-6) << i;
  }
  EXPECT_GT(r["nonblank_pixels"].get<long>(), 0);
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
      browser = std::make_unique<vt::Chromium>(
          std::vector<std::string>{"--window-size=800,600"},
          m[1].str() + "?test=1&frame=" + std::to_string(kFrame), out);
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
  const json frame = FrameK(messages, kFrame);

  // Live: the report the page POSTed, printed by the example.
  const std::regex report_line(R"(viewer: test report (\{[^\n]*\}))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(output, m, report_line)) << output << "\n" << browser_log;
  CheckReport(json::parse(m[1].str()), frame, "live");

  // Replay: the same run from the file, no server.
  const auto replay_dir = out / "replay";
  std::filesystem::create_directories(replay_dir);
  const std::string dom = vt::DumpDom(
      "file://" + page.string() + "?test=1&frame=" + std::to_string(kFrame), replay_dir);
  const std::string text = vt::TestReportFromDom(dom);
  ASSERT_FALSE(text.empty()) << dom.substr(0, 2000);
  CheckReport(json::parse(text), frame, "replay");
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
  const auto replay_dir = out / "replay";
  std::filesystem::create_directories(replay_dir);
  const std::string text = vt::TestReportFromDom(vt::DumpDom(
      "file://" + page.string() + "?test=1&frame=" + std::to_string(kFrame), replay_dir));
  ASSERT_FALSE(text.empty());
  CheckReport(json::parse(text), frame, "deploy replay");
}

}  // namespace
}  // namespace dac::examples
