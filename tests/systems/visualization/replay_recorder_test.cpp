// ReplayRecorder: what it keeps (the scene first, every frame, clouds and surfaces thinned by sim
// time), the numbers it shortens, and the one self-contained page it writes (scripts and data
// inlined, nothing in the data able to close its <script> element).
#include "dac/systems/visualization/replay_recorder.h"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/visualization/viewer_page.h"
#include "support/text_file.h"
#include "systems/visualization/test_output_dir.h"
#include "systems/visualization/viewer_messages.h"

namespace dac::visualization {
namespace {

using test_support::CountOccurrences;
using test_support::ReadFile;

using nlohmann::json;
namespace t = testing;

void Publish(ViewerSink& s, const json& m) { s.Publish(m["type"].get<std::string>(), m.dump()); }

// The inlined messages of a replay page.
json InlinedMessages(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"dac-replay-data\">";
  const std::size_t begin = page.find(open);
  EXPECT_NE(begin, std::string::npos);
  const std::size_t end = page.find("</script>", begin);
  return json::parse(page.substr(begin + open.size(), end - begin - open.size()));
}

TEST(ReplayRecorder, KeepsTheSceneFirstEveryFrameAndThinsCloudsAndSurfacesBySimTime) {
  ReplayRecorderOptions o;
  o.cloud_period = 0.1;
  o.surface_period = 0.5;  // (the default is 1 s)
  ReplayRecorder r(o);
  Publish(r, t::SceneMessage(1));  // replaced by the later scene
  constexpr int kFrames = 90;      // 3 s at 30 Hz, a cloud and a surface with every frame
  for (int k = 0; k < kFrames; ++k) {
    if (k == 2) Publish(r, t::SceneMessage(4));
    Publish(r, t::CloudMessage(k / 30.0, 3));
    Publish(r, t::SurfaceMessage(k / 30.0));
    Publish(r, t::FrameMessage(k, 4));
  }
  EXPECT_EQ(r.num_frames(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(r.num_clouds(), 30u);   // t = 0, 0.1, 0.2, … (every third)
  EXPECT_EQ(r.num_surfaces(), 6u);  // t = 0, 0.5, …, 2.5
  const json all = json::parse(r.MessagesJson());
  ASSERT_EQ(all.size(), 1u + kFrames + 30u + 6u);
  EXPECT_EQ(all[0], t::SceneMessage(4));
  double last_cloud = -1, last_surface = -1;
  int frame = 0;
  for (std::size_t i = 1; i < all.size(); ++i) {
    const json& m = all[i];
    if (m["type"] == "frame") {
      EXPECT_EQ(m, t::FrameMessage(frame++, 4));  // frames exactly as published
    } else if (m["type"] == "cloud") {
      EXPECT_GE(m["t"].get<double>(), last_cloud + 0.1 - 1e-9);
      last_cloud = m["t"];
    } else {
      ASSERT_EQ(m["type"], "surface");
      EXPECT_GE(m["t"].get<double>(), last_surface + 0.5 - 1e-9);
      last_surface = m["t"];
    }
  }
}

TEST(ReplayRecorder, ZeroPeriodsKeepEveryCloudAndSurface) {
  ReplayRecorder r({.cloud_period = 0, .surface_period = 0});
  Publish(r, t::SceneMessage(1));
  for (int k = 0; k < 10; ++k) {
    Publish(r, t::CloudMessage(k / 30.0, 2));
    Publish(r, t::SurfaceMessage(k / 30.0));
  }
  EXPECT_EQ(r.num_clouds(), 10u);
  EXPECT_EQ(r.num_surfaces(), 10u);
  EXPECT_THROW(ReplayRecorder({.cloud_period = -1}), std::invalid_argument);
  EXPECT_THROW(ReplayRecorder({.digits = 1}), std::invalid_argument);
}

TEST(ShortenNumbers, ShortensLongNumbersOnlyOutsideStrings) {
  EXPECT_EQ(ShortenNumbers(R"({"a":[0.123456789012,-12.3456789,1e-7,42,"0.123456789012"]})", 6),
            R"({"a":[0.123457,-12.3457,1e-7,42,"0.123456789012"]})");
  EXPECT_EQ(ShortenNumbers(R"({"s":"a\"0.1234567890\"b","x":1.00000000001})", 6),
            R"({"s":"a\"0.1234567890\"b","x":1})");
}

RC_GTEST_PROP(ShortenNumbers, KeepsEveryNumberToItsDigits, (std::vector<double> values)) {
  json a = json::array();
  for (double v : values) a.push_back(std::isfinite(v) ? v : 0.0);
  const json b = json::parse(ShortenNumbers(a.dump(), 6));
  RC_ASSERT(b.size() == a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double x = a[i].get<double>(), y = b[i].get<double>();
    RC_ASSERT(std::abs(x - y) <= 1e-5 * std::abs(x) + 1e-300);
  }
}

TEST(ReplayRecorder, WritesOneSelfContainedPageThatNothingInTheDataCanBreak) {
  ReplayRecorder r;
  json scene = t::SceneMessage(2);
  // A warning that would end the data's <script> element and open another if copied raw.
  const std::string hostile = "mesh '</script><script>alert(1)</script><!--' missing";
  scene["warnings"] = json::array({hostile});
  Publish(r, scene);
  Publish(r, t::CloudMessage(0, 3));
  Publish(r, t::SurfaceMessage(0));
  Publish(r, t::FrameMessage(0, 2));
  const auto dir = t::FreshDir("replay_recorder_unit");
  const auto path = dir / "run.html";
  r.WriteHtml(path, "a <run> & its title");
  const std::string page = ReadFile(path);
  EXPECT_GT(page.size(), ThreeJs().size());
  EXPECT_NE(page.find(ThreeJs().substr(0, 200)), std::string::npos);
  EXPECT_NE(page.find("THREE.OrbitControls"), std::string::npos);
  EXPECT_NE(page.find(std::string(ViewerJs()).substr(0, 200)), std::string::npos);
  EXPECT_EQ(page.find("src=\""), std::string::npos) << "no file or URL is loaded";
  EXPECT_EQ(page.find("https://cdn"), std::string::npos);
  EXPECT_NE(page.find("a &lt;run&gt; &amp; its title"), std::string::npos);
  // Four script elements (data, three.js, OrbitControls, viewer.js): nothing else closes one.
  EXPECT_EQ(CountOccurrences(page, "</script"), 4u);
  EXPECT_EQ(CountOccurrences(page, "<script"), 4u);
  const json messages = InlinedMessages(page);
  ASSERT_EQ(messages.size(), 4u);
  EXPECT_EQ(messages[0]["warnings"][0], hostile);
  EXPECT_EQ(messages[3], t::FrameMessage(0, 2));
}

TEST(ReplayRecorder, WriteHtmlNamesThePathAtFaultAndNeedsAScene) {
  ReplayRecorder r;
  try {
    r.WriteHtml("/tmp/x.html", "t");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no scene"), std::string::npos) << e.what();
  }
  Publish(r, t::SceneMessage(1));
  try {
    r.WriteHtml("/no/such/folder/run.html", "t");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/folder/run.html"), std::string::npos);
  }
}

TEST(ViewerPage, EscapeScriptTextDefusesClosingTagsAndComments) {
  EXPECT_EQ(EscapeScriptText("a = '</script>'; b = '<!--';"), "a = '<\\/script>'; b = '<\\!--';");
  EXPECT_EQ(EscapeScriptText("x < y"), "x < y");
}

}  // namespace
}  // namespace dac::visualization
