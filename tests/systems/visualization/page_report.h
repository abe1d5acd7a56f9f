#pragma once
// Test support: the viewer page's test report (`?test=1&frame=K&probe_surface=N`, web/viewer.js)
// checked against what the C++ side sent. The page reports what three.js's renderer drew
// (renderer.info.render of a frame drawn with one kind of object alone: the helpers, the robot,
// the surface, the points, the tool, the force, the trail; and the whole scene), the colour of
// the pixels where it sees the tool and N points of the surface, and the clearance it shows. A
// screenshot's pixels are read by Debian's python3 with python3-matplotlib.
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace dac::visualization::testing {

using Rgb = std::array<int, 3>;

inline Rgb ToRgb(const nlohmann::json& a) {
  return {a[0].get<int>(), a[1].get<int>(), a[2].get<int>()};
}

inline std::string ToString(const Rgb& c) {
  return "(" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) +
         ")";
}

/// The surface's colour where it is seen: its material (green 0x3fbf5f free, red 0xe04040
/// engaged; 45 % opaque) over what is behind it (the background, the cloud's light blue
/// points), so its hue dominates. Neither the background, the grid, the points alone, the grey
/// links nor (free) the orange links pass.
inline bool LooksLikeSurface(const Rgb& c, bool engaged) {
  if (engaged) return c[0] >= c[1] + 30 && c[0] >= c[2] + 15;
  return c[1] >= c[0] + 40 && c[1] >= c[2] + 15;
}

/// The tool's colour (0xffd040, opaque and lit): bright, yellow.
inline bool LooksLikeTool(const Rgb& c) { return c[0] >= 180 && c[1] >= 140 && c[0] - c[2] >= 90; }

/// The draw calls the robot must take for `scene` (a scene message): one per visual the page
/// draws, one per link's joint marker, one for the skeleton through the links.
inline int RobotDrawCalls(const nlohmann::json& scene) {
  int calls = 1;
  for (const auto& link : scene["links"]) {
    calls += 1;
    for (const auto& v : link["visuals"]) {
      const std::string shape = v["shape"];
      if (shape == "box" || shape == "placeholder" || shape == "cylinder" || shape == "sphere" ||
          shape == "mesh") {
        ++calls;
      }
    }
  }
  return calls;
}

/// What the renderer drew for frame K is the scene that was sent: the surface in one call with
/// every triangle of the mesh, the cloud in one call with every point, the tool, the robot's
/// visuals; and the whole frame is the sum of its kinds of object (nothing drawn besides them).
inline void ExpectDrawnAsSent(const nlohmann::json& r, long points, long triangles,
                              int robot_calls) {
  ASSERT_TRUE(r.contains("drawn")) << r.dump();
  const nlohmann::json& d = r["drawn"];
  EXPECT_EQ(d["surface"]["calls"], 1);
  EXPECT_EQ(d["surface"]["triangles"], triangles);
  EXPECT_EQ(d["points"]["calls"], 1);
  EXPECT_EQ(d["points"]["points"], points);
  EXPECT_EQ(d["tool"]["calls"], 1);
  EXPECT_GT(d["tool"]["triangles"].get<long>(), 0);
  EXPECT_EQ(d["robot"]["calls"], robot_calls);
  EXPECT_GT(d["robot"]["triangles"].get<long>(), 0);
  EXPECT_GT(d["helpers"]["lines"].get<long>(), 0);  // the grid and the axes
  for (const char* count : {"calls", "triangles", "points", "lines"}) {
    long sum = 0;
    for (const char* kind : {"helpers", "robot", "surface", "points", "tool", "force", "trail"}) {
      sum += d[kind][count].get<long>();
    }
    EXPECT_EQ(d["scene"][count].get<long>(), sum) << count;
  }
}

/// The centroid of triangle k of a surface message.
inline std::array<double, 3> TriangleCentroid(const nlohmann::json& surface, int k) {
  std::array<double, 3> p{0, 0, 0};
  for (int c = 0; c < 3; ++c) {
    const int v = surface["indices"][3 * k + c].get<int>();
    for (int d = 0; d < 3; ++d) p[d] += surface["vertices"][3 * v + d].get<double>() / 3;
  }
  return p;
}

/// The report's surface probes are `count` points of `surface` (the message the C++ side sent,
/// if the page showed that one: null to skip this; its coordinates to `tolerance`), and at least
/// `min_seen` of them have the surface's colour in the page's drawing buffer (a probe may be
/// hidden behind the arm).
inline void ExpectSurfaceProbes(const nlohmann::json& r, const nlohmann::json& surface, int count,
                                int min_seen, bool engaged, double tolerance = 1e-9) {
  const nlohmann::json& probes = r["surface_probes"];
  ASSERT_EQ(probes.size(), static_cast<std::size_t>(count)) << r.dump();
  int seen = 0;
  std::string colours;
  for (const auto& p : probes) {
    if (!surface.is_null()) {
      const auto centroid = TriangleCentroid(surface, p["triangle"].get<int>());
      for (int d = 0; d < 3; ++d) {
        EXPECT_NEAR(p["point"][d].get<double>(), centroid[d], tolerance);
      }
    }
    const Rgb c = ToRgb(p["rgb"]);
    colours += " " + ToString(c);
    if (LooksLikeSurface(c, engaged)) ++seen;
  }
  EXPECT_GE(seen, min_seen) << "the surface's colour at" << colours;
}

/// The clearance as the page must show it for `frame` (a frame message; metres): millimetres to
/// 0.1 mm, "—" without one.
inline std::string ClearanceText(const nlohmann::json& frame) {
  const nlohmann::json& c = frame["clearance"];
  if (c.is_null()) return "—";
  char text[64];
  std::snprintf(text, sizeof text, "%.1f mm", 1000 * c.get<double>());
  return text;
}

/// The text of the element with id `id` in a dumped DOM (no markup inside it), or "".
inline std::string ElementText(const std::string& dom, const std::string& id) {
  const std::string open = "id=\"" + id + "\"";
  const std::size_t at = dom.find(open);
  if (at == std::string::npos) return "";
  const std::size_t begin = dom.find('>', at), end = dom.find('<', at);
  if (begin == std::string::npos || end == std::string::npos || end < begin) return "";
  return dom.substr(begin + 1, end - begin - 1);
}

/// The page shows frame K's clearance (the HUD's text, ClearanceText), and the plot's own
/// clearance axis (mm) holds it.
inline void ExpectClearanceShown(const nlohmann::json& r, const nlohmann::json& frame) {
  EXPECT_EQ(r["clearance_text"], ClearanceText(frame));
  if (frame["clearance"].is_null()) return;
  const double mm = 1000 * frame["clearance"].get<double>();
  ASSERT_TRUE(r["plot"].is_object()) << r.dump();
  const nlohmann::json& axis = r["plot"]["clearance_mm"];
  ASSERT_TRUE(axis.is_array()) << r["plot"].dump();
  EXPECT_LE(axis[0].get<double>(), mm);
  EXPECT_GE(axis[1].get<double>(), mm);
}

/// The pixel (x, y from the top left) of a width × height screenshot where the page saw a probe
/// (its normalised device coordinates) in a view of aspect `aspect`. The page's camera keeps its
/// vertical field of view and position when the window is resized (only the aspect changes), so
/// y is kept and x scales by aspect / (width / height).
inline std::array<int, 2> ScreenshotPixel(const nlohmann::json& probe, double aspect, int width,
                                          int height) {
  const double x = probe["ndc"][0].get<double>() * aspect * height / width;
  const double y = probe["ndc"][1].get<double>();
  return {static_cast<int>(std::floor((x + 1) / 2 * width)),
          static_cast<int>(std::floor((1 - y) / 2 * height))};
}

/// A PNG's width and height and its colours at `pixels` ({-1, -1, -1} outside it); empty if it
/// could not be read.
struct PngSample {
  int width = 0, height = 0;
  std::vector<Rgb> colours;
};
inline PngSample SamplePng(const std::filesystem::path& png,
                           const std::vector<std::array<int, 2>>& pixels) {
  std::string coordinates;
  for (const auto& p : pixels)
    coordinates += " " + std::to_string(p[0]) + "," + std::to_string(p[1]);
  const std::string command =
      "/usr/bin/python3 -c \"import sys, matplotlib.image as m; a = m.imread(sys.argv[1]);"
      "print(a.shape[1], a.shape[0]);"
      "[print(*((a[y, x, :3] * 255).round().astype(int) if 0 <= x < a.shape[1] and "
      "0 <= y < a.shape[0] else (-1, -1, -1))) for x, y in "
      "(tuple(map(int, q.split(','))) for q in sys.argv[2:])]\" '" +
      png.string() + "'" + coordinates + " 2>&1";
  PngSample sample;
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return sample;
  std::string out;
  char buffer[256];
  while (std::fgets(buffer, sizeof buffer, p) != nullptr) out += buffer;
  pclose(p);
  std::istringstream in(out);
  if (!(in >> sample.width >> sample.height)) return {};
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    Rgb c;
    if (!(in >> c[0] >> c[1] >> c[2])) return {};
    sample.colours.push_back(c);
  }
  return sample;
}

/// A screenshot of the page the report came from (same frame, any window size) shows the
/// surface's colour at no fewer of the report's surface probes than `min_seen`, and (if
/// `tool_visible`) the tool's colour where the tool is.
inline void ExpectScreenshotShows(const std::filesystem::path& png, const nlohmann::json& r,
                                  int min_seen, bool engaged, bool tool_visible) {
  // Probe the PNG's size first: the pixels depend on it.
  const PngSample size = SamplePng(png, {});
  ASSERT_GT(size.width, 0) << png;
  const double aspect = r["view"]["aspect"].get<double>();
  std::vector<std::array<int, 2>> pixels;
  for (const auto& p : r["surface_probes"]) {
    pixels.push_back(ScreenshotPixel(p, aspect, size.width, size.height));
  }
  pixels.push_back(ScreenshotPixel(r["tool_probe"], aspect, size.width, size.height));
  const PngSample sample = SamplePng(png, pixels);
  ASSERT_EQ(sample.colours.size(), pixels.size()) << png;
  int seen = 0;
  std::string colours;
  for (std::size_t i = 0; i + 1 < pixels.size(); ++i) {
    colours += " (" + std::to_string(pixels[i][0]) + ", " + std::to_string(pixels[i][1]) +
               "): " + ToString(sample.colours[i]);
    if (LooksLikeSurface(sample.colours[i], engaged)) ++seen;
  }
  EXPECT_GE(seen, min_seen) << png << ": the surface's colour at" << colours;
  if (tool_visible) {
    EXPECT_TRUE(LooksLikeTool(sample.colours.back()))
        << png << ": the tool at (" << pixels.back()[0] << ", " << pixels.back()[1] << ") is "
        << ToString(sample.colours.back());
  }
}

}  // namespace dac::visualization::testing
