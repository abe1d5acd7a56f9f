#include "dac/systems/visualization/replay_recorder.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "dac/systems/visualization/replay_codec.h"
#include "dac/systems/visualization/viewer_page.h"

namespace dac::visualization {

namespace {

using nlohmann::json;

constexpr std::size_t kKeptRefusals = 20;
constexpr int kFormatVersion = 2;

// The value of the top-level "t" of a message, found as text ("t":<number>); NaN without one.
double TimeOf(const std::string& text) {
  const std::size_t at = text.find("\"t\":");
  if (at == std::string::npos) return std::nan("");
  const char* begin = text.c_str() + at + 4;
  while (*begin == ' ') ++begin;
  char* end = nullptr;
  const double t = std::strtod(begin, &end);
  return end == begin ? std::nan("") : t;
}

// A refusal: what was wrong, naming the field.
struct Bad : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

double Finite(const json& j, const std::string& field) {
  if (j.is_null()) throw Bad(field + " is null (not finite)");
  if (!j.is_number()) throw Bad(field + " is not a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw Bad(field + " is not finite");
  return x;
}

const json& Member(const json& m, const char* name) {
  static const json null_value;
  const auto it = m.find(name);
  return it == m.end() ? null_value : *it;
}

void Fixed(const json& m, const char* name, std::size_t n, double* out) {
  const json& a = Member(m, name);
  if (!a.is_array() || a.size() != n) {
    throw Bad(std::string(name) + " is not an array of " + std::to_string(n) + " numbers");
  }
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = Finite(a[i], std::string(name) + "[" + std::to_string(i) + "]");
  }
}

std::vector<double> Numbers(const json& a, const std::string& field, std::size_t multiple) {
  if (!a.is_array() || a.size() % multiple != 0) {
    throw Bad(field + " is not an array of a multiple of " + std::to_string(multiple) + " numbers");
  }
  std::vector<double> v(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    v[i] = Finite(a[i], field + "[" + std::to_string(i) + "]");
  }
  return v;
}

std::vector<std::uint32_t> Indices(const json& a, const std::string& field, std::size_t vertices) {
  if (!a.is_array() || a.size() % 3 != 0) {
    throw Bad(field + " is not an array of a multiple of 3 indices");
  }
  std::vector<std::uint32_t> v(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number_unsigned() || a[i].get<std::uint64_t>() >= vertices) {
      throw Bad(field + "[" + std::to_string(i) + "] is not an index of the " +
                std::to_string(vertices) + " vertices");
    }
    v[i] = a[i].get<std::uint32_t>();
  }
  return v;
}

// The typed paths' checks (ViewerSink::PublishCloud/PublishSurface), with the text path's names.
void CheckFinite(std::span<const double> v, const std::string& field, std::size_t multiple) {
  if (v.size() % multiple != 0) {
    throw Bad(field + " is not an array of a multiple of " + std::to_string(multiple) + " numbers");
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) throw Bad(field + "[" + std::to_string(i) + "] is not finite");
  }
}

void CheckIndices(std::span<const std::uint32_t> v, const std::string& field,
                  std::size_t vertices) {
  if (v.size() % 3 != 0) throw Bad(field + " is not an array of a multiple of 3 indices");
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] >= vertices) {
      throw Bad(field + "[" + std::to_string(i) + "] is not an index of the " +
                std::to_string(vertices) + " vertices");
    }
  }
}

std::vector<std::int64_t> QuantizedPositions(std::span<const double> v, const std::string& f) {
  try {
    return QuantizeValues(f, v, ReplaySteps::kPosition);
  } catch (const std::invalid_argument& e) {
    throw Bad(e.what());
  }
}

double QuantizedTime(double t) {
  const double one[1] = {t};
  try {
    return DequantizeValues(QuantizeValues("t", one, ReplaySteps::kTime), ReplaySteps::kTime)[0];
  } catch (const std::invalid_argument& e) {
    throw Bad(e.what());
  }
}

json ArrayJson(const EncodedArray& a) {
  return json::array({a.scale, a.stride, a.count, a.origin, a.width, a.at});
}

EncodedArray ArrayFromJson(const json& j) {
  if (!j.is_array() || j.size() != 6) throw std::invalid_argument("replay: a bad array entry");
  EncodedArray a;
  a.scale = j[0].get<double>();
  a.stride = j[1].get<std::size_t>();
  a.count = j[2].get<std::size_t>();
  a.origin = j[3].get<std::int64_t>();
  a.width = j[4].get<int>();
  a.at = j[5].get<std::size_t>();
  if (!(a.scale > 0)) throw std::invalid_argument("replay: a bad array scale");
  return a;
}

// Validates a scene's mesh visuals (finite vertices, indices of them); throws Bad naming one.
void CheckScene(const json& scene) {
  const json& links = Member(scene, "links");
  if (!links.is_array()) throw Bad("scene: links is not an array");
  for (std::size_t l = 0; l < links.size(); ++l) {
    const json& visuals = Member(links[l], "visuals");
    if (!visuals.is_array()) continue;
    for (std::size_t v = 0; v < visuals.size(); ++v) {
      if (Member(visuals[v], "shape") != "mesh") continue;
      const std::string f =
          "scene: links[" + std::to_string(l) + "].visuals[" + std::to_string(v) + "].";
      const auto vertices = Numbers(Member(visuals[v], "vertices"), f + "vertices", 3);
      QuantizedPositions(vertices, f + "vertices");
      Indices(Member(visuals[v], "indices"), f + "indices", vertices.size() / 3);
    }
  }
}

std::string EscapeLessThan(const std::string& text) {
  // In JSON, '<' only occurs inside strings, where \u003c is the same character: nothing in the
  // header can close its <script> element.
  std::string out;
  out.reserve(text.size() + 64);
  for (char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

// The fields of a frame message, each checked and named when refused. (A template over the
// recorder's private Frame, which Publish names; it is only ever ReplayRecorder::Frame.)
template <class FrameT>
FrameT ReadFrame(const json& m, double tq, bool have_frames, std::size_t links) {
  FrameT f;
  f.t = tq;
  const json& poses = Member(m, "link_poses");
  if (poses.is_null()) throw Bad("link_poses is null (the joint positions are not finite)");
  if (!poses.is_array()) throw Bad("link_poses is not an array");
  if (have_frames && poses.size() != links) {
    throw Bad("link_poses has " + std::to_string(poses.size()) + " links, the frames before " +
              std::to_string(links));
  }
  f.poses.resize(7 * poses.size());
  for (std::size_t l = 0; l < poses.size(); ++l) {
    const std::string name = "link_poses[" + std::to_string(l) + "]";
    if (!poses[l].is_array() || poses[l].size() != 7) throw Bad(name + " is not 7 numbers");
    for (std::size_t i = 0; i < 7; ++i) {
      f.poses[7 * l + i] = Finite(poses[l][i], name + "[" + std::to_string(i) + "]");
    }
  }
  Fixed(m, "tool", 3, f.tool);
  Fixed(m, "force", 3, f.force);
  const json& engaged = Member(m, "engaged");
  if (!engaged.is_boolean()) throw Bad("engaged is not true or false");
  f.engaged = engaged.get<bool>();
  f.level_set = Finite(Member(m, "level_set"), "level_set");
  const json& clearance = Member(m, "clearance");
  f.has_clearance = !clearance.is_null();
  if (f.has_clearance) f.clearance = Finite(clearance, "clearance");
  const json& dropped = Member(m, "dropped");
  if (!dropped.is_null()) {
    if (!dropped.is_number_unsigned() || dropped.get<std::uint64_t>() > 0xffffffffu) {
      throw Bad("dropped is not a count");
    }
    f.dropped = dropped.get<std::uint32_t>();
  }
  return f;
}

// The same fields from a frame's numbers (ViewerSink::PublishFrame), with the same names.
template <class FrameT>
FrameT FrameFromNumbers(const ViewerFrame& m, double tq, bool have_frames, std::size_t links) {
  FrameT f;
  f.t = tq;
  if (!m.have_link_poses) throw Bad("link_poses is null (the joint positions are not finite)");
  if (m.link_poses.size() % 7 != 0) throw Bad("link_poses is not 7 numbers per link");
  const std::size_t count = m.link_poses.size() / 7;
  if (have_frames && count != links) {
    throw Bad("link_poses has " + std::to_string(count) + " links, the frames before " +
              std::to_string(links));
  }
  f.poses.assign(m.link_poses.begin(), m.link_poses.end());
  for (std::size_t i = 0; i < f.poses.size(); ++i) {
    if (!std::isfinite(f.poses[i])) {
      throw Bad("link_poses[" + std::to_string(i / 7) + "][" + std::to_string(i % 7) +
                "] is not finite");
    }
  }
  for (int i = 0; i < 3; ++i) {
    f.tool[i] = m.tool[static_cast<std::size_t>(i)];
    f.force[i] = m.force[static_cast<std::size_t>(i)];
    if (!std::isfinite(f.tool[i])) throw Bad("tool[" + std::to_string(i) + "] is not finite");
    if (!std::isfinite(f.force[i])) throw Bad("force[" + std::to_string(i) + "] is not finite");
  }
  f.engaged = m.engaged;
  f.level_set = m.level_set;
  if (!std::isfinite(f.level_set)) throw Bad("level_set is not finite");
  f.has_clearance = m.clearance.has_value();
  if (f.has_clearance) {
    f.clearance = *m.clearance;
    if (!std::isfinite(f.clearance)) throw Bad("clearance is not finite");
  }
  if (m.dropped > 0xffffffffu) throw Bad("dropped is not a count");
  f.dropped = static_cast<std::uint32_t>(m.dropped);
  return f;
}

// Every number of a frame must also fit its step (the codec's check, named).
template <class FrameT>
void CheckFrameSteps(const FrameT& f) {
  for (const auto& [field, values, scale] :
       {std::tuple{"link_poses", std::span<const double>(f.poses), ReplaySteps::kPosition},
        std::tuple{"tool", std::span<const double>(f.tool), ReplaySteps::kPosition},
        std::tuple{"force", std::span<const double>(f.force), ReplaySteps::kForce},
        std::tuple{"level_set", std::span<const double>(&f.level_set, 1), ReplaySteps::kLevelSet},
        std::tuple{"clearance", std::span<const double>(&f.clearance, 1),
                   ReplaySteps::kClearance}}) {
    try {
      QuantizeValues(field, values, scale);
    } catch (const std::invalid_argument& e) {
      throw Bad(e.what());
    }
  }
}

// The header's description of the format: its name, version, steps and codec.
json HeaderStart() {
  json header;
  header["format"] = "dac-replay";
  header["version"] = kFormatVersion;
  header["steps"] = {{"t_s", 1 / ReplaySteps::kTime},
                     {"position_m", 1 / ReplaySteps::kPosition},
                     {"quaternion", 1 / ReplaySteps::kQuaternion},
                     {"force_N", 1 / ReplaySteps::kForce},
                     {"level_set", 1 / ReplaySteps::kLevelSet},
                     {"clearance_m", 1 / ReplaySteps::kClearance}};
  header["codec"] =
      "arrays: [scale, stride, count, origin, width, at]; q = round(x * scale) delta-coded over "
      "stride (the first from origin), zigzagged, width-byte planes at byte `at` of the payload; "
      "x = q / scale; payload: zlib, base64 (systems/visualization/replay_codec.h)";
  return header;
}

// The scene, its meshes' arrays moved to the payload.
json SceneWithMeshArrays(const std::string& scene_text, ReplayPayload& payload) {
  json scene = scene_text.empty() ? json() : json::parse(scene_text);
  if (!scene.is_object()) return scene;
  for (json& link : scene["links"]) {
    if (!link.contains("visuals")) continue;
    for (json& v : link["visuals"]) {
      if (Member(v, "shape") != "mesh") continue;
      const std::vector<double> vertices = v["vertices"].get<std::vector<double>>();
      const std::vector<std::uint32_t> indices = v["indices"].get<std::vector<std::uint32_t>>();
      const std::vector<std::int64_t> qi(indices.begin(), indices.end());
      v["vertices"] = {
          {"array", payload.AddValues("scene mesh vertices", vertices, ReplaySteps::kPosition, 3)}};
      v["indices"] = {{"array", payload.Add("scene mesh indices", qi, 1.0, 1)}};
    }
  }
  return scene;
}

// The frames, as columns in the payload.
template <class FrameT>
json FrameColumns(const std::vector<FrameT>& frames, std::size_t links, ReplayPayload& payload) {
  const std::size_t n = frames.size();
  std::vector<double> t(n), positions(3 * links * n), quaternions(4 * links * n), tool(3 * n),
      force(3 * n), level_set(n), clearance(n);
  std::vector<std::int64_t> engaged(n), has_clearance(n), dropped(n);
  double last_clearance = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const FrameT& f = frames[k];
    t[k] = f.t;
    for (std::size_t l = 0; l < links; ++l) {
      for (int i = 0; i < 3; ++i) positions[3 * (links * k + l) + i] = f.poses[7 * l + i];
      for (int i = 0; i < 4; ++i) quaternions[4 * (links * k + l) + i] = f.poses[7 * l + 3 + i];
    }
    for (int i = 0; i < 3; ++i) {
      tool[3 * k + i] = f.tool[i];
      force[3 * k + i] = f.force[i];
    }
    engaged[k] = f.engaged ? 1 : 0;
    level_set[k] = f.level_set;
    has_clearance[k] = f.has_clearance ? 1 : 0;
    if (f.has_clearance) last_clearance = f.clearance;
    clearance[k] = last_clearance;  // (none: the last one, which costs nothing to code)
    dropped[k] = f.dropped;
  }
  return {{"count", n},
          {"links", links},
          {"t", payload.AddValues("frames t", t, ReplaySteps::kTime)},
          {"link_positions",
           payload.AddValues("frames link positions", positions, ReplaySteps::kPosition,
                             std::max<std::size_t>(1, 3 * links))},
          {"link_quaternions",
           payload.AddValues("frames link quaternions", quaternions, ReplaySteps::kQuaternion,
                             std::max<std::size_t>(1, 4 * links))},
          {"tool", payload.AddValues("frames tool", tool, ReplaySteps::kPosition, 3)},
          {"force", payload.AddValues("frames force", force, ReplaySteps::kForce, 3)},
          {"engaged", payload.Add("frames engaged", engaged, 1.0)},
          {"level_set", payload.AddValues("frames level_set", level_set, ReplaySteps::kLevelSet)},
          {"has_clearance", payload.Add("frames has_clearance", has_clearance, 1.0)},
          {"clearance", payload.AddValues("frames clearance", clearance, ReplaySteps::kClearance)},
          {"dropped", payload.Add("frames dropped", dropped, 1.0)}};
}

// The distinct clouds in the payload, and each kept cloud's time and array.
template <class EntryT>
json CloudEntries(const std::vector<EntryT>& entries,
                  const std::vector<std::vector<std::int64_t>>& blocks, ReplayPayload& payload) {
  std::vector<std::size_t> arrays;
  for (const auto& q : blocks) {
    arrays.push_back(payload.Add("cloud points", q, ReplaySteps::kPosition, 3));
  }
  json clouds = json::array();
  for (const EntryT& e : entries) clouds.push_back({{"t", e.t}, {"points", arrays[e.block]}});
  return clouds;
}

// The distinct surfaces in the payload, and each kept surface's time and arrays.
template <class EntryT, class SurfaceBlockT>
json SurfaceEntries(const std::vector<EntryT>& entries, const std::vector<SurfaceBlockT>& blocks,
                    ReplayPayload& payload) {
  std::vector<std::size_t> vertex_arrays, index_arrays;
  for (const auto& s : blocks) {
    vertex_arrays.push_back(payload.Add("surface vertices", s.vertices, ReplaySteps::kPosition, 3));
    const std::vector<std::int64_t> qi(s.indices.begin(), s.indices.end());
    index_arrays.push_back(payload.Add("surface indices", qi, 1.0, 1));
  }
  json surfaces = json::array();
  for (const EntryT& e : entries) {
    surfaces.push_back(
        {{"t", e.t}, {"vertices", vertex_arrays[e.block]}, {"indices", index_arrays[e.block]}});
  }
  return surfaces;
}

}  // namespace

ReplayRecorder::ReplayRecorder(ReplayRecorderOptions options) : options_(options) {
  if (!(options.cloud_period >= 0) || !(options.surface_period >= 0)) {
    throw std::invalid_argument("ReplayRecorder: cloud_period and surface_period must be >= 0");
  }
}

void ReplayRecorder::Refuse(std::string_view what, double t, const std::string& reason) {
  ++refused_;
  std::string text = "ReplayRecorder: a " + std::string(what);
  if (std::isfinite(t)) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", t);
    text += std::string(" at t = ") + buffer + " s";
  }
  text += " is refused: " + reason;
  if (refusals_.size() < kKeptRefusals) refusals_.push_back(text);
  throw std::invalid_argument(text);
}

void ReplayRecorder::Publish(std::string_view type, const std::string& text) {
  std::lock_guard lock(mutex_);
  const bool frame = type == "frame", cloud = type == "cloud", surface = type == "surface";
  if (type == "scene") {
    KeepScene(text);
  } else if (!frame && !cloud && !surface) {
    KeepOther(type, text);
  } else {
    const double t = TimeOf(text);
    if (frame || !Thinned(cloud, t)) KeepSample(type, text, t);
  }
}

void ReplayRecorder::KeepScene(const std::string& text) {
  try {
    CheckScene(json::parse(text));
  } catch (const std::exception& e) {
    Refuse("scene", std::nan(""), e.what());
  }
  scene_ = text;
}

void ReplayRecorder::KeepOther(std::string_view type, const std::string& text) {
  try {
    other_.push_back(json::parse(text).dump());
  } catch (const std::exception& e) {
    Refuse(std::string(type) + " message", std::nan(""), e.what());
  }
}

bool ReplayRecorder::Thinned(bool cloud, double t) const {
  const bool have = cloud ? have_cloud_ : have_surface_;
  const double last = cloud ? last_cloud_t_ : last_surface_t_;
  const double period = cloud ? options_.cloud_period : options_.surface_period;
  // Kept: the first, then one at least `period` after the last kept (t < last: a rewound run).
  // (1e-9 s of slack: sample times k·dt are not exact multiples of the period in binary.)
  return have && std::isfinite(t) && t >= last && t < last + period - 1e-9;
}

void ReplayRecorder::KeepSample(std::string_view type, const std::string& text, double t) {
  try {
    const json m = json::parse(text);
    t = Finite(Member(m, "t"), "t");
    if (type == "frame") {
      KeepFrame(ReadFrame<Frame>(m, QuantizedTime(t), !frames_.empty(), links_));
    } else if (type == "cloud") {
      KeepCloud(t, Numbers(Member(m, "points"), "points", 3));
    } else {
      const std::vector<double> vertices = Numbers(Member(m, "vertices"), "vertices", 3);
      KeepSurface(t, vertices, Indices(Member(m, "indices"), "indices", vertices.size() / 3));
    }
  } catch (const Bad& e) {
    Refuse(type, t, e.what());
  } catch (const json::exception& e) {
    Refuse(type, t, std::string("not JSON: ") + e.what());
  }
}

void ReplayRecorder::KeepFrame(Frame f) {
  CheckFrameSteps(f);
  links_ = f.poses.size() / 7;
  frames_.push_back(std::move(f));
}

bool ReplayRecorder::PublishFrame(const ViewerFrame& frame) {
  std::lock_guard lock(mutex_);
  try {
    if (!std::isfinite(frame.t)) throw Bad("t is not finite");
    KeepFrame(FrameFromNumbers<Frame>(frame, QuantizedTime(frame.t), !frames_.empty(), links_));
  } catch (const Bad& e) {
    Refuse("frame", frame.t, e.what());
  }
  return true;
}

void ReplayRecorder::KeepCloud(double t, std::span<const double> points) {
  const double tq = QuantizedTime(t);
  std::vector<std::int64_t> q = QuantizedPositions(points, "points");
  if (cloud_blocks_.empty() || cloud_blocks_.back() != q) cloud_blocks_.push_back(std::move(q));
  clouds_.push_back({tq, cloud_blocks_.size() - 1});
  have_cloud_ = true;
  last_cloud_t_ = t;
}

void ReplayRecorder::KeepSurface(double t, std::span<const double> vertices,
                                 std::span<const std::uint32_t> indices) {
  const double tq = QuantizedTime(t);
  SurfaceBlock s{.vertices = QuantizedPositions(vertices, "vertices"),
                 .indices = std::vector<std::uint32_t>(indices.begin(), indices.end())};
  if (surface_blocks_.empty() || surface_blocks_.back().vertices != s.vertices ||
      surface_blocks_.back().indices != s.indices) {
    surface_blocks_.push_back(std::move(s));
  }
  surfaces_.push_back({tq, surface_blocks_.size() - 1});
  have_surface_ = true;
  last_surface_t_ = t;
}

bool ReplayRecorder::PublishCloud(double t, std::span<const double> points) {
  std::lock_guard lock(mutex_);
  if (Thinned(true, t)) return true;
  try {
    if (!std::isfinite(t)) throw Bad("t is not finite");
    CheckFinite(points, "points", 3);
    KeepCloud(t, points);
  } catch (const Bad& e) {
    Refuse("cloud", t, e.what());
  }
  return true;
}

bool ReplayRecorder::PublishSurface(double t, std::span<const double> vertices,
                                    std::span<const std::uint32_t> indices) {
  std::lock_guard lock(mutex_);
  if (Thinned(false, t)) return true;
  try {
    if (!std::isfinite(t)) throw Bad("t is not finite");
    CheckFinite(vertices, "vertices", 3);
    CheckIndices(indices, "indices", vertices.size() / 3);
    KeepSurface(t, vertices, indices);
  } catch (const Bad& e) {
    Refuse("surface", t, e.what());
  }
  return true;
}

ReplayRecorder::Data ReplayRecorder::Encode() const {
  std::lock_guard lock(mutex_);
  ReplayPayload payload;
  json header = HeaderStart();
  header["scene"] = SceneWithMeshArrays(scene_, payload);
  header["frames"] = FrameColumns(frames_, links_, payload);
  header["clouds"] = CloudEntries(clouds_, cloud_blocks_, payload);
  header["surfaces"] = SurfaceEntries(surfaces_, surface_blocks_, payload);
  json other = json::array();
  for (const auto& o : other_) other.push_back(json::parse(o));
  header["other"] = std::move(other);
  header["refused"] = {{"count", refused_}, {"first", refusals_}};
  json arrays = json::array();
  for (const EncodedArray& a : payload.arrays()) arrays.push_back(ArrayJson(a));
  header["arrays"] = std::move(arrays);
  header["payload_bytes"] = payload.bytes().size();
  return {header.dump(), Base64Encode(Deflate(payload.bytes()))};
}

std::string DecodeReplay(std::string_view header_json, std::string_view payload_base64) {
  const json h = json::parse(header_json);
  if (Member(h, "format") != "dac-replay" || Member(h, "version") != kFormatVersion) {
    throw std::invalid_argument("replay: not a dac-replay of version " +
                                std::to_string(kFormatVersion));
  }
  const std::string payload = Inflate(Base64Decode(payload_base64));
  std::vector<EncodedArray> arrays;
  for (const json& a : h.at("arrays")) arrays.push_back(ArrayFromJson(a));
  const auto array = [&](const json& k) -> const EncodedArray& {
    const std::size_t i = k.get<std::size_t>();
    if (i >= arrays.size()) throw std::invalid_argument("replay: no array " + std::to_string(i));
    return arrays[i];
  };
  const auto values = [&](const json& k) { return DecodeValues(array(k), payload); };
  const auto integers = [&](const json& k) { return DecodeIntegers(array(k), payload); };

  json messages = json::array();
  json scene = h.at("scene");
  if (scene.is_object()) {
    for (json& link : scene["links"]) {
      if (!link.contains("visuals")) continue;
      for (json& v : link["visuals"]) {
        if (Member(v, "shape") != "mesh") continue;
        v["vertices"] = values(v["vertices"].at("array"));
        v["indices"] = integers(v["indices"].at("array"));
      }
    }
    messages.push_back(std::move(scene));
  }
  const json& frames = h.at("frames");
  const std::size_t n = frames.at("count").get<std::size_t>();
  const std::size_t links = frames.at("links").get<std::size_t>();
  const auto t = values(frames.at("t")), positions = values(frames.at("link_positions")),
             quaternions = values(frames.at("link_quaternions")), tool = values(frames.at("tool")),
             force = values(frames.at("force")), level_set = values(frames.at("level_set")),
             clearance = values(frames.at("clearance"));
  const auto engaged = integers(frames.at("engaged")),
             has_clearance = integers(frames.at("has_clearance")),
             dropped = integers(frames.at("dropped"));
  if (t.size() != n || positions.size() != 3 * links * n || quaternions.size() != 4 * links * n ||
      tool.size() != 3 * n || force.size() != 3 * n || level_set.size() != n ||
      clearance.size() != n || engaged.size() != n || has_clearance.size() != n ||
      dropped.size() != n) {
    throw std::invalid_argument("replay: the frames' columns do not hold " + std::to_string(n) +
                                " frames");
  }
  for (std::size_t k = 0; k < n; ++k) {
    json poses = json::array();
    for (std::size_t l = 0; l < links; ++l) {
      const std::size_t p = 3 * (links * k + l), q = 4 * (links * k + l);
      poses.push_back({positions[p], positions[p + 1], positions[p + 2], quaternions[q],
                       quaternions[q + 1], quaternions[q + 2], quaternions[q + 3]});
    }
    messages.push_back({{"type", "frame"},
                        {"t", t[k]},
                        {"link_poses", std::move(poses)},
                        {"tool", {tool[3 * k], tool[3 * k + 1], tool[3 * k + 2]}},
                        {"force", {force[3 * k], force[3 * k + 1], force[3 * k + 2]}},
                        {"engaged", engaged[k] != 0},
                        {"level_set", level_set[k]},
                        {"clearance", has_clearance[k] != 0 ? json(clearance[k]) : json(nullptr)},
                        {"dropped", dropped[k]}});
  }
  for (const json& c : h.at("clouds")) {
    messages.push_back({{"type", "cloud"}, {"t", c.at("t")}, {"points", values(c.at("points"))}});
  }
  for (const json& s : h.at("surfaces")) {
    messages.push_back({{"type", "surface"},
                        {"t", s.at("t")},
                        {"vertices", values(s.at("vertices"))},
                        {"indices", integers(s.at("indices"))}});
  }
  for (const json& o : h.at("other")) messages.push_back(o);
  return messages.dump();
}

std::string DecodeReplayPage(std::string_view html) {
  const auto element = [&](std::string_view open) {
    const std::size_t begin = html.find(open);
    if (begin == std::string_view::npos) {
      throw std::invalid_argument("replay page: no " + std::string(open));
    }
    const std::size_t end = html.find("</script>", begin);
    if (end == std::string_view::npos) throw std::invalid_argument("replay page: cut short");
    return html.substr(begin + open.size(), end - begin - open.size());
  };
  return DecodeReplay(
      element("<script type=\"application/json\" id=\"dac-replay-data\">"),
      element("<script type=\"application/octet-stream\" id=\"dac-replay-payload\">"));
}

std::string ReplayRecorder::MessagesJson() const {
  const Data d = Encode();
  return DecodeReplay(d.header, d.payload);
}

void ReplayRecorder::WriteHtml(const std::filesystem::path& path, std::string_view title) const {
  if (!has_scene()) {
    throw std::runtime_error("ReplayRecorder: no scene was published; cannot write '" +
                             path.string() + "'");
  }
  const Data d = Encode();
  const std::string page = ReplayPage(title, EscapeLessThan(d.header), d.payload);
  std::ofstream f(path, std::ios::binary);
  f << page;
  f.close();
  if (!f) throw std::runtime_error("ReplayRecorder: cannot write '" + path.string() + "'");
}

std::size_t ReplayRecorder::num_frames() const {
  std::lock_guard lock(mutex_);
  return frames_.size();
}
std::size_t ReplayRecorder::num_clouds() const {
  std::lock_guard lock(mutex_);
  return clouds_.size();
}
std::size_t ReplayRecorder::num_surfaces() const {
  std::lock_guard lock(mutex_);
  return surfaces_.size();
}
std::size_t ReplayRecorder::num_cloud_blocks() const {
  std::lock_guard lock(mutex_);
  return cloud_blocks_.size();
}
std::size_t ReplayRecorder::num_surface_blocks() const {
  std::lock_guard lock(mutex_);
  return surface_blocks_.size();
}
std::size_t ReplayRecorder::num_refused() const {
  std::lock_guard lock(mutex_);
  return refused_;
}
std::vector<std::string> ReplayRecorder::refusals() const {
  std::lock_guard lock(mutex_);
  return refusals_;
}
bool ReplayRecorder::has_scene() const {
  std::lock_guard lock(mutex_);
  return !scene_.empty();
}

}  // namespace dac::visualization
