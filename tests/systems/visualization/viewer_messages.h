#pragma once
// Test support: hand-made viewer messages (the ViewerFeed's formats), the check of the page's
// test report against them (what its renderer drew, its colours, the clearance it shows), and an
// SSE client.
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "systems/visualization/page_report.h"

namespace dac::visualization::testing {

using nlohmann::json;

inline json Identity16() { return json::array({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}); }

/// A scene of `links` links, each a box and a cylinder.
inline json SceneMessage(int links) {
  json l = json::array();
  for (int i = 0; i < links; ++i) {
    json origin = Identity16();
    origin[14] = 0.05;
    l.push_back({{"name", "link_" + std::to_string(i)},
                 {"visuals", json::array({{{"shape", "box"},
                                           {"size", {0.06, 0.06, 0.06}},
                                           {"origin", Identity16()},
                                           {"color", {0.6, 0.6, 0.7, 1.0}}},
                                          {{"shape", "cylinder"},
                                           {"radius", 0.03},
                                           {"length", 0.1},
                                           {"origin", origin},
                                           {"color", {0.9, 0.5, 0.1, 1.0}}}})}});
  }
  return {{"type", "scene"},
          {"links", l},
          {"threshold", 0.5},
          {"level", 0.0},
          {"region", {{"lower", {0.3, -0.2, 0.0}}, {"upper", {0.7, 0.2, 0.2}}}},
          {"warnings", json::array()}};
}

/// A grid of n × n points around (0.5, 0, 0.1).
inline json CloudMessage(double t, int n) {
  std::vector<double> p;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      p.insert(p.end(), {0.4 + 0.2 * i / n, -0.1 + 0.2 * j / n, 0.1 + 0.01 * std::sin(t)});
    }
  }
  return {{"type", "cloud"}, {"t", t}, {"points", p}};
}

/// A square of two triangles over the cloud.
inline json SurfaceMessage(double t) {
  return {{"type", "surface"},
          {"t", t},
          {"vertices", {0.4, -0.1, 0.12, 0.6, -0.1, 0.12, 0.6, 0.1, 0.12, 0.4, 0.1, 0.12}},
          {"indices", {0, 1, 2, 0, 2, 3}}};
}

/// Frame k of a run: the links stacked on z, the tool moving on a circle (full-precision numbers).
inline json FrameMessage(int k, int links, double dt = 1.0 / 30.0) {
  const double t = k * dt;
  json poses = json::array();
  for (int i = 0; i < links; ++i) poses.push_back({0.0, 0.0, 0.1 * i, 1.0, 0.0, 0.0, 0.0});
  return {{"type", "frame"},
          {"t", t},
          {"link_poses", poses},
          {"tool",
           {0.5 + 0.05 * std::cos(1.3 * t + 0.1), 0.05 * std::sin(1.3 * t + 0.1) / 3.0,
            0.2 + 1e-3 / 7.0 * k}},
          {"force", {1.0, 2.0, 3.0}},
          {"engaged", k % 20 >= 10},
          {"level_set", 0.1 * std::sin(t)},
          {"clearance", k % 3 == 0 ? json(nullptr) : json(0.012 + 0.004 * std::cos(t))},
          {"dropped", 0}};
}

/// The page's report asks for this many probes of the surface (`probe_surface`): SurfaceMessage
/// has two triangles.
inline constexpr int kSurfaceProbes = 2;

/// The page's test report (`?test=1&frame=K&probe_surface=2`) shows FrameMessage(frame, links)
/// of a run whose cloud has `points` points and whose surface is SurfaceMessage's two triangles:
/// the renderer drew that cloud, that surface, the tool and SceneMessage(links)'s robot; the
/// surface's colour is seen at both triangles, the tool's where the tool is (nothing hides them:
/// the links stand at x = y = 0); the HUD shows the frame's clearance, the plot's clearance axis
/// holds it.
/// `shown`: the frame as the page has it (a replay's: FrameMessage decoded, quantised to the
/// replay's steps; null: FrameMessage itself, as the live page receives it), which the page's
/// time and tool must equal.
inline void ExpectReportShowsFrame(const json& r, int frame, int links, int points,
                                   const json& shown = json()) {
  EXPECT_EQ(r["links"], links);
  EXPECT_EQ(r["points"], points);
  EXPECT_EQ(r["surface_triangles"], 2);
  EXPECT_EQ(r["frame"], frame);
  const json expected = shown.is_null() ? FrameMessage(frame, links) : shown;
  EXPECT_DOUBLE_EQ(r["t"].get<double>(), expected["t"].get<double>());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r["tool"][i].get<double>(), expected["tool"][i].get<double>(), 1e-12) << i;
  }
  EXPECT_GT(r["nonblank_pixels"].get<long>(), 0);
  ExpectDrawnAsSent(r, points, 2, RobotDrawCalls(SceneMessage(links)));
  const bool engaged = expected["engaged"].get<bool>();
  ExpectSurfaceProbes(r, SurfaceMessage(0.0), kSurfaceProbes, kSurfaceProbes, engaged);
  EXPECT_TRUE(LooksLikeTool(ToRgb(r["tool_probe"]["rgb"]))) << r["tool_probe"].dump();
  ExpectClearanceShown(r, expected);
}

/// Reads /events of a server in a thread (httplib client): every event's data, in order.
class SseReader {
 public:
  SseReader(const std::string& host, int port) : client_(host, port) {
    client_.set_read_timeout(10, 0);
    thread_ = std::thread([this] {
      client_.Get("/events", [this](const char* data, std::size_t size) {
        std::lock_guard lock(mutex_);
        buffer_.append(data, size);
        for (std::size_t end = buffer_.find("\n\n"); end != std::string::npos;
             end = buffer_.find("\n\n")) {
          std::string event = buffer_.substr(0, end);
          buffer_.erase(0, end + 2);
          if (event.rfind("data: ", 0) == 0) events_.push_back(event.substr(6));
        }
        changed_.notify_all();
        return !stop_.load();
      });
      std::lock_guard lock(mutex_);
      ended_ = true;
      changed_.notify_all();
    });
  }
  ~SseReader() { Close(); }

  /// Waits up to `timeout_s` until at least `n` events came; returns how many did.
  std::size_t WaitFor(std::size_t n, double timeout_s) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                      [&] { return events_.size() >= n || ended_; });
    return events_.size();
  }
  std::vector<std::string> events() {
    std::lock_guard lock(mutex_);
    return events_;
  }
  void Close() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  httplib::Client client_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::string buffer_;
  std::vector<std::string> events_;
  std::atomic<bool> stop_{false};
  bool ended_ = false;
};

}  // namespace dac::visualization::testing
