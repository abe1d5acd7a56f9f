// ReplayRecorder: what it keeps (the scene first, every frame, clouds and surfaces thinned by sim
// time, a cloud or surface unchanged to the step written once), what it refuses (a non-finite
// number, named), and the one self-contained page it writes (scripts and data inlined, nothing in
// the data able to close its <script> element); its codec (replay_codec.h): decode(encode(x)) is
// x to the step (rapidcheck), non-finite input refused naming the element.
#include "dac/systems/visualization/replay_recorder.h"

#include <array>
#include <cmath>
#include <limits>

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/visualization/replay_codec.h"
#include "dac/systems/visualization/viewer_page.h"
#include "support/text_file.h"
#include "systems/visualization/replay_checks.h"
#include "systems/visualization/test_output_dir.h"
#include "systems/visualization/viewer_messages.h"

namespace dac::visualization {
namespace {

using test_support::CountOccurrences;
using test_support::ReadFile;

using nlohmann::json;
namespace t = testing;

void Publish(ViewerSink& s, const json& m) { s.Publish(m["type"].get<std::string>(), m.dump()); }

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
  t::ExpectToTheStep(all[0], t::SceneMessage(4));
  double last_cloud = -1, last_surface = -1;
  int frame = 0;
  for (std::size_t i = 1; i < all.size(); ++i) {
    const json& m = all[i];
    if (m["type"] == "frame") {
      t::ExpectToTheStep(m, t::FrameMessage(frame++, 4));  // every frame, to the steps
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
}

TEST(ReplayRecorder, AnUnchangedCloudOrSurfaceIsWrittenOnceAndReferredToAgain) {
  ReplayRecorder r({.cloud_period = 0, .surface_period = 0});
  Publish(r, t::SceneMessage(1));
  for (int k = 0; k < 6; ++k) {
    json cloud = t::CloudMessage(0.0, 3);  // the same points every time (t = 0 in the motion)
    cloud["t"] = k / 30.0;
    if (k >= 4) cloud["points"][0] = cloud["points"][0].get<double>() + 2e-4;  // moved: 2 steps
    // Moved by less than half a step: the same to the step.
    if (k == 2) cloud["points"][1] = cloud["points"][1].get<double>() + 1e-6;
    Publish(r, cloud);
    Publish(r, t::SurfaceMessage(k / 30.0));
    Publish(r, t::FrameMessage(k, 1));
  }
  EXPECT_EQ(r.num_clouds(), 6u);
  EXPECT_EQ(r.num_cloud_blocks(), 2u);
  EXPECT_EQ(r.num_surfaces(), 6u);
  EXPECT_EQ(r.num_surface_blocks(), 1u);
  const json all = json::parse(r.MessagesJson());
  int clouds = 0;
  for (const json& m : all) {
    if (m["type"] == "cloud") {
      EXPECT_NEAR(m["t"].get<double>(), clouds / 30.0, 0.5e-6);
      EXPECT_NEAR(m["points"][0].get<double>(), clouds >= 4 ? 0.4002 : 0.4, 1e-12) << clouds;
      ++clouds;
    }
  }
  EXPECT_EQ(clouds, 6);
}

TEST(ReplayRecorder, RefusesAFrameWithANonFiniteNumberNamingTheField) {
  ReplayRecorder r;
  Publish(r, t::SceneMessage(2));
  Publish(r, t::FrameMessage(0, 2));
  const auto refused = [&](json m, const std::string& field) {
    try {
      Publish(r, m);
      ADD_FAILURE() << "kept: " << m.dump();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  json f = t::FrameMessage(1, 2);
  f["tool"][1] = std::numeric_limits<double>::quiet_NaN();  // json writes it null, as the feed
  refused(f, "tool[1]");
  f = t::FrameMessage(2, 2);
  f["link_poses"] = nullptr;  // the feed's frame of a non-finite q
  refused(f, "link_poses");
  f = t::FrameMessage(3, 2);
  f["link_poses"][1][5] = nullptr;
  refused(f, "link_poses[1][5]");
  f = t::FrameMessage(4, 2);
  f["level_set"] = nullptr;
  refused(f, "level_set");
  f = t::FrameMessage(5, 2);
  f["force"][2] = 1e300;  // finite, too large for its step
  refused(f, "force");
  // The raw text of a non-finite number is not JSON.
  try {
    r.Publish("frame", R"({"type":"frame","t":0.2,"tool":[NaN,0,0]})");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not JSON"), std::string::npos) << e.what();
  }
  json cloud = t::CloudMessage(0.0, 2);
  cloud["points"][4] = std::numeric_limits<double>::infinity();
  refused(cloud, "points[4]");
  json surface = t::SurfaceMessage(0.0);
  surface["indices"][5] = 4;  // 4 vertices: 0..3
  refused(surface, "indices[5]");
  Publish(r, t::FrameMessage(6, 2));
  EXPECT_EQ(r.num_frames(), 2u);
  EXPECT_EQ(r.num_refused(), 8u);
  ASSERT_EQ(r.refusals().size(), 8u);
  EXPECT_NE(r.refusals()[0].find("t = 0.0333333 s"), std::string::npos) << r.refusals()[0];
  // The file says so (the page shows it in its status line).
  const auto dir = t::FreshDir("replay_recorder_refused");
  r.WriteHtml(dir / "run.html", "refused");
  const std::string page = ReadFile(dir / "run.html");
  EXPECT_NE(page.find("\"refused\":{\"count\":8"), std::string::npos);
  EXPECT_NE(page.find("tool[1] is null (not finite)"), std::string::npos);
  const json messages = json::parse(DecodeReplayPage(page));
  ASSERT_EQ(messages.size(), 3u);  // the scene and the two good frames
  t::ExpectToTheStep(messages[2], t::FrameMessage(6, 2));
}

// The numbers of a frame, cloud or surface message, as the feed hands them to a sink that takes
// numbers.
void PublishArrays(ViewerSink& s, const json& m) {
  const auto values = [&](const char* key) { return m[key].get<std::vector<double>>(); };
  bool taken = false;
  if (m["type"] == "frame") {
    std::vector<double> poses;
    for (const json& p : m["link_poses"]) {
      for (const json& x : p) poses.push_back(x.is_null() ? std::nan("") : x.get<double>());
    }
    const auto three = [&](const char* key) {
      std::array<double, 3> a{};
      for (int i = 0; i < 3; ++i)
        a[i] = m[key][i].is_null() ? std::nan("") : m[key][i].get<double>();
      return a;
    };
    ViewerFrame f{
        .t = m["t"].get<double>(),
        .link_poses = poses,
        .have_link_poses = !m["link_poses"].is_null(),
        .tool = three("tool"),
        .force = three("force"),
        .engaged = m["engaged"].get<bool>(),
        .level_set = m["level_set"].is_null() ? std::nan("") : m["level_set"].get<double>(),
        .clearance = std::nullopt,
        .dropped = m["dropped"].get<std::uint64_t>()};
    if (!m["clearance"].is_null()) f.clearance = m["clearance"].get<double>();
    taken = s.PublishFrame(f);
  } else if (m["type"] == "cloud") {
    taken = s.PublishCloud(m["t"].get<double>(), values("points"));
  } else {
    taken = s.PublishSurface(m["t"].get<double>(), values("vertices"),
                             m["indices"].get<std::vector<std::uint32_t>>());
  }
  EXPECT_TRUE(taken) << "the recorder takes arrays";
}

TEST(ReplayRecorder, FramesCloudsAndSurfacesAsNumbersAreKeptAsTheirTextIs) {
  // The same run, its frames, clouds and surfaces once as text and once as numbers (the feed's
  // two paths): the same data, byte for byte, thinned alike (a cloud every 0.1 s, a surface every
  // 0.5 s, an unchanged one referred to again).
  ReplayRecorder text({.cloud_period = 0.1, .surface_period = 0.5});
  ReplayRecorder arrays({.cloud_period = 0.1, .surface_period = 0.5});
  for (ReplayRecorder* r : {&text, &arrays}) Publish(*r, t::SceneMessage(2));
  for (int k = 0; k < 60; ++k) {
    const json cloud = t::CloudMessage(k < 40 ? k / 30.0 : 40 / 30.0, 3);
    json moved = cloud;
    moved["t"] = k / 30.0;
    const json surface = t::SurfaceMessage(k / 30.0);
    for (const json& m : {moved, surface}) {
      Publish(text, m);
      PublishArrays(arrays, m);
    }
    Publish(text, t::FrameMessage(k, 2));
    PublishArrays(arrays, t::FrameMessage(k, 2));
  }
  EXPECT_EQ(arrays.num_frames(), 60u);
  EXPECT_EQ(arrays.num_clouds(), text.num_clouds());
  EXPECT_EQ(arrays.num_cloud_blocks(), text.num_cloud_blocks());
  EXPECT_EQ(arrays.num_surfaces(), 4u);
  EXPECT_EQ(arrays.num_surface_blocks(), 1u);
  const ReplayRecorder::Data a = arrays.Encode(), b = text.Encode();
  EXPECT_EQ(a.header, b.header);
  EXPECT_EQ(a.payload, b.payload);
}

TEST(ReplayRecorder, RefusesNumbersThatAreNotFiniteOrABadIndexNamingTheElement) {
  ReplayRecorder r({.cloud_period = 0, .surface_period = 0});
  Publish(r, t::SceneMessage(2));
  const auto refused = [&](const json& m, const std::string& field) {
    try {
      PublishArrays(r, m);
      ADD_FAILURE() << "kept: " << m.dump();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  json cloud = t::CloudMessage(0.0, 2);
  cloud["points"][4] = std::numeric_limits<double>::quiet_NaN();
  refused(cloud, "points[4] is not finite");
  cloud = t::CloudMessage(0.1, 2);
  cloud["points"].erase(cloud["points"].size() - 1);  // 11 numbers: not whole points
  refused(cloud, "points is not an array of a multiple of 3");
  cloud = t::CloudMessage(0.2, 2);
  cloud["t"] = std::numeric_limits<double>::infinity();
  refused(cloud, "t is not finite");
  json surface = t::SurfaceMessage(0.0);
  surface["indices"][5] = 4;  // 4 vertices: 0..3
  refused(surface, "indices[5] is not an index of the 4 vertices");
  surface = t::SurfaceMessage(0.1);
  surface["vertices"][7] = -std::numeric_limits<double>::infinity();
  refused(surface, "vertices[7] is not finite");
  surface = t::SurfaceMessage(0.2);
  surface["vertices"][0] = 1e300;  // finite, too large for its step
  refused(surface, "vertices");
  PublishArrays(r, t::FrameMessage(0, 2));
  json frame = t::FrameMessage(1, 2);
  frame["tool"][1] = nullptr;  // NaN
  refused(frame, "tool[1] is not finite");
  frame = t::FrameMessage(2, 2);
  frame["link_poses"] = nullptr;
  refused(frame, "link_poses is null");
  refused(t::FrameMessage(3, 3), "link_poses has 3 links, the frames before 2");
  frame = t::FrameMessage(4, 2);
  frame["link_poses"][1][5] = nullptr;
  refused(frame, "link_poses[1][5] is not finite");
  frame = t::FrameMessage(5, 2);
  frame["dropped"] = std::uint64_t{1} << 40;
  refused(frame, "dropped is not a count");
  frame = t::FrameMessage(6, 2);
  frame["force"][2] = 1e300;  // finite, too large for its step
  refused(frame, "force");
  EXPECT_EQ(r.num_frames(), 1u);
  EXPECT_EQ(r.num_clouds(), 0u);
  EXPECT_EQ(r.num_surfaces(), 0u);
  EXPECT_EQ(r.num_refused(), 12u);
  PublishArrays(r, t::CloudMessage(0.3, 2));  // a good one after them is kept
  EXPECT_EQ(r.num_clouds(), 1u);
}

// ---- the codec --------------------------------------------------------------------------------

// Doubles in ±span with every kind of spacing (small steps, jumps of any size).
rc::Gen<std::vector<double>> Values(double span) {
  return rc::gen::container<std::vector<double>>(rc::gen::map(
      rc::gen::pair(rc::gen::inRange(-1000000, 1000001), rc::gen::inRange(0, 4)),
      [span](const std::pair<int, int>& p) {
        const double unit = p.second == 0 ? 1e-6 : p.second == 1 ? 1e-3 : p.second == 2 ? 0.1 : 1;
        return std::clamp(p.first * 1e-6 * span * unit + 0.0, -span, span);
      }));
}

RC_GTEST_PROP(ReplayCodec, DecodeOfEncodeIsTheInputToTheStep, ()) {
  const double scale = *rc::gen::element(1.0, 1e3, ReplaySteps::kPosition, ReplaySteps::kQuaternion,
                                         ReplaySteps::kTime);
  const std::size_t stride = *rc::gen::inRange<std::size_t>(1, 9);
  const std::vector<double> before = *Values(1000.0);
  // Within what the codec holds: a jump of less than 2^31 steps (RefusesWhatItCannotHold has
  // the rest).
  const double span = std::min(*rc::gen::element(1e-3, 1.0, 30.0, 2000.0), 1e9 / scale);
  const std::vector<double> x = *Values(span);
  ReplayPayload p;
  p.AddValues("before", before, 1e4);  // the array under test does not start at byte 0
  const std::size_t k = p.AddValues("x", x, scale, stride);
  // Through the file's text: deflate, base64, and back.
  const std::string payload = Inflate(Base64Decode(Base64Encode(Deflate(p.bytes()))));
  RC_ASSERT(payload == p.bytes());
  const EncodedArray& a = p.arrays()[k];
  RC_ASSERT(a.count == x.size());
  RC_ASSERT(DecodeIntegers(a, payload) == QuantizeValues("x", x, scale));
  const std::vector<double> y = DecodeValues(a, payload);
  RC_ASSERT(y.size() == x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    // Half a step, and the rounding of x · scale and of q / scale.
    RC_ASSERT(std::abs(y[i] - x[i]) <= 0.5 / scale + 4e-16 * std::abs(x[i]));
  }
  RC_ASSERT(a.width == 1 || a.width == 2 || a.width == 4);
}

RC_GTEST_PROP(ReplayCodec, IntegersComeBackExactly, (std::vector<std::uint32_t> indices)) {
  for (auto& i : indices) i %= 1u << 31;  // a jump must stay under 2^31
  std::vector<std::int64_t> q(indices.begin(), indices.end());
  ReplayPayload p;
  const std::size_t k = p.Add("indices", q, 1.0, *rc::gen::inRange<std::size_t>(1, 4));
  RC_ASSERT(DecodeIntegers(p.arrays()[k], p.bytes()) == q);
}

RC_GTEST_PROP(ReplayCodec, ANonFiniteValueIsRefusedNamingItsElement, (std::vector<double> x)) {
  for (double& v : x) v = std::isfinite(v) ? std::clamp(v, -1e3, 1e3) : 0.0;
  const std::size_t at = *rc::gen::inRange<std::size_t>(0, x.size() + 1);
  x.insert(x.begin() + static_cast<std::ptrdiff_t>(at),
           *rc::gen::element(std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity()));
  ReplayPayload p;
  try {
    p.AddValues("tool", x, ReplaySteps::kPosition, 3);
    RC_FAIL("not refused");
  } catch (const std::invalid_argument& e) {
    RC_ASSERT(std::string(e.what()).find("tool[" + std::to_string(at) + "]") != std::string::npos);
  }
}

RC_GTEST_PROP(ReplayCodec, Base64ComesBackExactly, (std::string bytes)) {
  const std::string text = Base64Encode(bytes);
  RC_ASSERT(text.size() == (bytes.size() + 2) / 3 * 4);
  RC_ASSERT(Base64Decode(text) == bytes);
}

TEST(ReplayCodec, ALargePayloadDeflatedInTwoHalvesInflatesToItself) {
  // 3 MB of the kind a replay holds (small deltas, repeats across the halves' seam), and a
  // 1 MiB one at the threshold: one zlib stream either way, byte for byte back.
  for (std::size_t size :
       {std::size_t{3} << 20, std::size_t{1} << 20, (std::size_t{1} << 20) - 1}) {
    std::string bytes(size, '\0');
    std::uint32_t x = 12345;
    for (std::size_t i = 0; i < size; ++i) {
      x = x * 1664525u + 1013904223u;
      bytes[i] = static_cast<char>((i % 7 == 0) ? (x >> 24) : (i / 4096) & 0x3f);
    }
    const std::string deflated = Deflate(bytes);
    EXPECT_EQ(static_cast<unsigned char>(deflated[0]), 0x78u);
    EXPECT_LT(deflated.size(), size / 2) << "it still compresses";
    EXPECT_EQ(Inflate(deflated), bytes) << size;
    std::string corrupted = deflated;
    corrupted[corrupted.size() - 1] ^= 1;  // the Adler-32 of the whole
    EXPECT_THROW(Inflate(corrupted), std::invalid_argument) << size;
    EXPECT_THROW(Inflate(deflated + "x"), std::invalid_argument) << "a byte past its end";
  }
}

TEST(ReplayCodec, RefusesWhatItCannotHold) {
  const std::vector<double> far = {0.0, 1e6};  // 1000 km in one jump at 0.1 mm: 2^33 steps
  ReplayPayload p;
  EXPECT_THROW(p.AddValues("jump", far, 1e4), std::invalid_argument);
  const std::vector<double> huge = {1e12};
  EXPECT_THROW(QuantizeValues("huge", huge, 1e4), std::invalid_argument);
  EXPECT_THROW(Base64Decode("abc"), std::invalid_argument);
  EXPECT_THROW(Base64Decode("ab!d"), std::invalid_argument);
  EXPECT_THROW(Inflate("not zlib"), std::invalid_argument);
  EncodedArray a;
  a.count = 10;
  a.width = 2;
  EXPECT_THROW(DecodeIntegers(a, std::string(19, '\0')), std::invalid_argument);
}

RC_GTEST_PROP(ReplayRecorder, FramesComeBackToTheStep, ()) {
  const int links = *rc::gen::inRange(1, 9);
  const int n = *rc::gen::inRange(1, 40);
  ReplayRecorder r;
  Publish(r, t::SceneMessage(links));
  std::vector<json> sent;
  for (int k = 0; k < n; ++k) {
    json f = t::FrameMessage(k, links, *rc::gen::element(1e-3, 1.0 / 30.0, 0.1));
    for (auto& pose : f["link_poses"]) {
      for (int i = 0; i < 3; ++i) pose[i] = *rc::gen::inRange(-20000, 20000) * 1.234567e-4;
      // A unit quaternion of any orientation.
      double q[4], norm = 0;
      for (double& c : q) {
        c = *rc::gen::inRange(-1000, 1001) * 1e-3 + 1e-9;
        norm += c * c;
      }
      for (int i = 0; i < 4; ++i) pose[3 + i] = q[i] / std::sqrt(norm);
    }
    f["force"] = {*rc::gen::inRange(-30000, 30000) * 1.1e-3, 0.0, -2.5};
    f["level_set"] = *rc::gen::inRange(-2000000, 2000000) * 1.3e-7;
    f["dropped"] = *rc::gen::inRange(0, 100000);
    Publish(r, f);
    sent.push_back(f);
  }
  const json all = json::parse(r.MessagesJson());
  RC_ASSERT(all.size() == 1u + sent.size());
  for (std::size_t k = 0; k < sent.size(); ++k) {
    RC_ASSERT(t::ToTheStep(all[k + 1], sent[k]).empty());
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
  // Five script elements (header, payload, three.js, OrbitControls, viewer.js): nothing else
  // closes one; three.js once.
  EXPECT_EQ(CountOccurrences(page, "</script"), 5u);
  EXPECT_EQ(CountOccurrences(page, "<script"), 5u);
  EXPECT_EQ(CountOccurrences(page, std::string(ThreeJs().substr(0, 200))), 1u);
  const json messages = json::parse(DecodeReplayPage(page));
  ASSERT_EQ(messages.size(), 4u);
  EXPECT_EQ(messages[0]["warnings"][0], hostile);
  t::ExpectToTheStep(messages[1], t::FrameMessage(0, 2));
  // The header states its steps.
  EXPECT_NE(page.find("\"position_m\":0.0001"), std::string::npos);
  EXPECT_NE(page.find("\"quaternion\":5e-05"), std::string::npos);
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
