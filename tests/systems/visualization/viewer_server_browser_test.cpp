// ViewerServer with a real browser: headless Chromium opens the live page
// (http://127.0.0.1:PORT/?test=1&frame=K&probe_surface=2), which reads /events and POSTs its test
// report once it shows the scene, a cloud, a surface and frame K. Checked: the link groups, the
// cloud's points, the surface's triangles, frame K's tool as the page holds it; what the renderer
// drew (the surface's triangles, the cloud's points, the tool and the robot, each in its own draw
// calls), the surface's and the tool's colours where the page sees them, the clearance shown.
#include <gtest/gtest.h>

#include "dac/systems/visualization/viewer_server.h"
#include "systems/visualization/headless_chromium.h"
#include "systems/visualization/viewer_messages.h"

namespace dac::visualization {
namespace {

using nlohmann::json;
namespace t = testing;

TEST(ViewerServerBrowser, TheLivePageShowsWhatWasPublishedAndReportsFrameK) {
  constexpr int kLinks = 9, kGrid = 12, kFrame = 5;
  ViewerServer server;
  auto publish = [&](const json& m) { server.Publish(m["type"].get<std::string>(), m.dump()); };
  publish(t::SceneMessage(kLinks));
  publish(t::CloudMessage(0.0, kGrid));
  publish(t::SurfaceMessage(0.0));

  const auto dir = t::FreshDir("viewer_server_browser");
  t::Chromium browser({"--window-size=800,600"},
                      server.url() + "?test=1&frame=" + std::to_string(kFrame) +
                          "&probe_surface=" + std::to_string(t::kSurfaceProbes),
                      dir);
  ASSERT_TRUE(browser.started());
  for (int i = 0; i < 600 && server.num_clients() < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(server.num_clients(), 1) << browser.Log();
  for (int k = 0; k < 12; ++k) publish(t::FrameMessage(k, kLinks));

  const std::optional<std::string> report = server.WaitForTestReport(60);
  ASSERT_TRUE(report.has_value()) << "no test report in 60 s\n" << browser.Log();
  browser.Kill();
  const json r = json::parse(*report);
  t::ExpectReportShowsFrame(r, kFrame, kLinks, kGrid * kGrid);
  EXPECT_EQ(server.ignored_messages(), 0u);
}

}  // namespace
}  // namespace dac::visualization
