#pragma once
// Test support: a replay's decoded message against the one the C++ side sent, to the replay's
// quantisation steps (ReplaySteps: half a step of each kind of number, plus the rounding of the
// one multiplication and the one division of the codec); numbers the replay keeps as JSON (the
// scene's sizes, origins, colours) and integers exactly.
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dac/systems/visualization/replay_codec.h"

namespace dac::visualization::testing {

// Half the step of the numbers under `key` (element `index` of a link pose: 0..2 position,
// 3..6 quaternion); 0 for numbers kept exactly.
inline double HalfStep(const std::string& key, int index) {
  if (key == "t") return 0.5 / ReplaySteps::kTime;
  if (key == "link_pose") {
    return index < 3 ? 0.5 / ReplaySteps::kPosition : 0.5 / ReplaySteps::kQuaternion;
  }
  if (key == "tool" || key == "points" || key == "vertices") return 0.5 / ReplaySteps::kPosition;
  if (key == "force") return 0.5 / ReplaySteps::kForce;
  if (key == "level_set") return 0.5 / ReplaySteps::kLevelSet;
  if (key == "clearance") return 0.5 / ReplaySteps::kClearance;
  return 0.0;
}

inline void CompareToTheStep(const nlohmann::json& got, const nlohmann::json& sent,
                             const std::string& key, int index, const std::string& path,
                             std::string* out) {
  if (out->size() > 4000) return;
  if (sent.is_number()) {
    if (!got.is_number()) {
      *out += path + ": " + got.dump() + " for " + sent.dump() + "\n";
      return;
    }
    const double a = got.get<double>(), b = sent.get<double>();
    if (std::abs(a - b) > HalfStep(key, index) + 4e-16 * std::abs(b)) {
      char text[160];
      std::snprintf(text, sizeof text, "%.17g for %.17g (%.3g off, half a step %.3g)", a, b, a - b,
                    HalfStep(key, index));
      *out += path + ": " + text + "\n";
    }
    return;
  }
  if (sent.is_array()) {
    if (!got.is_array() || got.size() != sent.size()) {
      *out += path + ": " + std::to_string(got.size()) + " elements for " +
              std::to_string(sent.size()) + "\n";
      return;
    }
    const std::string inner = key == "link_poses" ? "link_pose" : key;
    for (std::size_t i = 0; i < sent.size(); ++i) {
      CompareToTheStep(got[i], sent[i], inner, static_cast<int>(i),
                       path + "[" + std::to_string(i) + "]", out);
    }
    return;
  }
  if (sent.is_object()) {
    if (!got.is_object() || got.size() != sent.size()) {
      *out += path + ": " + got.dump().substr(0, 200) + " for " + sent.dump().substr(0, 200) + "\n";
      return;
    }
    for (const auto& [name, value] : sent.items()) {
      if (!got.contains(name)) {
        *out += path + "." + name + " is missing\n";
        continue;
      }
      CompareToTheStep(got[name], value, name, 0, path + "." + name, out);
    }
    return;
  }
  if (got != sent) *out += path + ": " + got.dump() + " for " + sent.dump() + "\n";
}

/// The differences of `got` (decoded from a replay) from `sent` beyond the steps; "" if none.
inline std::string ToTheStep(const nlohmann::json& got, const nlohmann::json& sent) {
  std::string out;
  CompareToTheStep(got, sent, "", 0, "message", &out);
  return out;
}

inline void ExpectToTheStep(const nlohmann::json& got, const nlohmann::json& sent) {
  EXPECT_EQ(ToTheStep(got, sent), "") << sent.dump().substr(0, 300);
}

}  // namespace dac::visualization::testing
