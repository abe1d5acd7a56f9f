#include "dac/systems/visualization/replay_recorder.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "dac/systems/visualization/viewer_page.h"

namespace dac::visualization {

namespace {

// The value of the top-level "t" of a message, found as text ("t":<number>); NaN without one.
double TimeOf(const std::string& json) {
  const std::size_t at = json.find("\"t\":");
  if (at == std::string::npos) return std::nan("");
  const char* begin = json.c_str() + at + 4;
  while (*begin == ' ') ++begin;
  char* end = nullptr;
  const double t = std::strtod(begin, &end);
  return end == begin ? std::nan("") : t;
}

bool IsNumberChar(char c) {
  return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.' ||
         c == 'e' || c == 'E';
}

}  // namespace

std::string ShortenNumbers(std::string_view json, int digits) {
  std::string out;
  out.reserve(json.size());
  bool in_string = false;
  for (std::size_t i = 0; i < json.size();) {
    const char c = json[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < json.size()) {
        out += json[i + 1];
        i += 2;
        continue;
      }
      if (c == '"') in_string = false;
      ++i;
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      ++i;
      continue;
    }
    if (c == '-' || std::isdigit(static_cast<unsigned char>(c))) {
      std::size_t j = i;
      while (j < json.size() && IsNumberChar(json[j])) ++j;
      const std::string_view token = json.substr(i, j - i);
      if (static_cast<int>(token.size()) > digits + 2) {
        double value = 0;
        const auto r = std::from_chars(token.data(), token.data() + token.size(), value);
        if (r.ec == std::errc() && r.ptr == token.data() + token.size()) {
          char buffer[32];
          const int n = std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
          out.append(buffer, static_cast<std::size_t>(n));
          i = j;
          continue;
        }
      }
      out += token;
      i = j;
      continue;
    }
    out += c;
    ++i;
  }
  return out;
}

ReplayRecorder::ReplayRecorder(ReplayRecorderOptions options) : options_(options) {
  if (!(options.cloud_period >= 0) || !(options.surface_period >= 0)) {
    throw std::invalid_argument("ReplayRecorder: cloud_period and surface_period must be >= 0");
  }
  if (options.digits < 3 || options.digits > 17) {
    throw std::invalid_argument("ReplayRecorder: digits must be in 3..17");
  }
}

void ReplayRecorder::Publish(std::string_view type, const std::string& json) {
  std::lock_guard lock(mutex_);
  if (type == "scene") {
    scene_ = json;
    return;
  }
  if (type == "frame") {
    messages_.push_back(json);
    ++frames_;
    return;
  }
  const bool cloud = type == "cloud";
  const bool surface = type == "surface";
  if (!cloud && !surface) {
    messages_.push_back(json);
    return;
  }
  const double t = TimeOf(json);
  bool& have = cloud ? have_cloud_ : have_surface_;
  double& last = cloud ? last_cloud_t_ : last_surface_t_;
  const double period = cloud ? options_.cloud_period : options_.surface_period;
  // Kept: the first, then one at least `period` after the last kept (t < last: a rewound run).
  // (1e-9 s of slack: sample times k·dt are not exact multiples of the period in binary.)
  if (have && std::isfinite(t) && t >= last && t < last + period - 1e-9) return;
  have = true;
  if (std::isfinite(t)) last = t;
  messages_.push_back(ShortenNumbers(json, options_.digits));
  ++(cloud ? clouds_ : surfaces_);
}

std::string ReplayRecorder::MessagesJson() const {
  std::lock_guard lock(mutex_);
  std::size_t size = scene_.size() + 4;
  for (const auto& m : messages_) size += m.size() + 2;
  std::string s;
  s.reserve(size);
  s += '[';
  if (!scene_.empty()) s += scene_;
  for (const auto& m : messages_) {
    if (s.size() > 1) s += ",\n";
    s += m;
  }
  s += "]";
  return s;
}

void ReplayRecorder::WriteHtml(const std::filesystem::path& path, std::string_view title) const {
  if (!has_scene()) {
    throw std::runtime_error("ReplayRecorder: no scene was published; cannot write '" +
                             path.string() + "'");
  }
  const std::string page = ReplayPage(title, MessagesJson());
  std::ofstream f(path, std::ios::binary);
  f << page;
  f.close();
  if (!f) throw std::runtime_error("ReplayRecorder: cannot write '" + path.string() + "'");
}

std::size_t ReplayRecorder::num_frames() const {
  std::lock_guard lock(mutex_);
  return frames_;
}
std::size_t ReplayRecorder::num_clouds() const {
  std::lock_guard lock(mutex_);
  return clouds_;
}
std::size_t ReplayRecorder::num_surfaces() const {
  std::lock_guard lock(mutex_);
  return surfaces_;
}
bool ReplayRecorder::has_scene() const {
  std::lock_guard lock(mutex_);
  return !scene_.empty();
}

}  // namespace dac::visualization
