#include "dac/diagrams/campaign/spec.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace dac::campaign {

namespace {

using experiments::ConfigError;
using nlohmann::json;

class SpecReader {
 public:
  explicit SpecReader(const experiments::ConfigTree& tree) : tree_(tree) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& message) const {
    std::string where = tree_.source + ": '" + path + "'";
    if (auto it = tree_.key_lines.find(path); it != tree_.key_lines.end()) {
      where += " (line " + std::to_string(it->second) + ")";
    }
    throw ConfigError(where + ": " + message);
  }

  static std::string TypeOf(const json& j) {
    if (j.is_null()) return "null";
    if (j.is_boolean()) return "a boolean";
    if (j.is_number()) return "a number (" + j.dump() + ")";
    if (j.is_string()) return "a string (" + j.dump() + ")";
    if (j.is_array()) return "a list";
    return "a map";
  }

  // Rejects the keys of `node` (a map at `path`) not in `known`.
  void OnlyKeys(const json& node, const std::string& path,
                const std::vector<std::string>& known) const {
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        Fail(Join(path, it.key()), "unknown key (known keys here: " + list + ")");
      }
    }
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  long long Integer(const json& j, const std::string& path, long long lo) const {
    if (!j.is_number_integer()) Fail(path, "must be an integer, got " + TypeOf(j));
    const long long v = j.get<long long>();
    if (v < lo)
      Fail(path, "must be an integer >= " + std::to_string(lo) + ", got " + std::to_string(v));
    return v;
  }

  double Number(const json& j, const std::string& path) const {
    if (!j.is_number()) Fail(path, "must be a number, got " + TypeOf(j));
    const double x = j.get<double>();
    if (!std::isfinite(x)) Fail(path, "must be finite");
    return x;
  }

  std::string String(const json& j, const std::string& path) const {
    if (!j.is_string()) Fail(path, "must be a string, got " + TypeOf(j));
    return j.get<std::string>();
  }

  const json& Map(const json& j, const std::string& path) const {
    if (!j.is_object()) Fail(path, "must be a map of keys, got " + TypeOf(j));
    return j;
  }

 private:
  const experiments::ConfigTree& tree_;
};

}  // namespace

const std::vector<std::string>& KnownMetrics() {
  static const std::vector<std::string> k = {"min_clearance_m",
                                             "min_signed_clearance_m",
                                             "penetration",
                                             "time_inside_s",
                                             "first_engage_s",
                                             "last_disengage_s",
                                             "level_set_rms_engaged",
                                             "level_set_min_engaged",
                                             "max_abs_torque_nm",
                                             "tracking_rms_m",
                                             "settling_time_s",
                                             "overshoot_frac",
                                             "sim_time_s",
                                             "wall_time_s",
                                             "realtime_factor"};
  return k;
}

const std::vector<std::string>& DefaultMetrics() {
  static const std::vector<std::string> k = {
      "min_clearance_m",  "penetration",           "time_inside_s",     "first_engage_s",
      "last_disengage_s", "level_set_rms_engaged", "max_abs_torque_nm", "realtime_factor"};
  return k;
}

bool IsTimingMetric(const std::string& metric) {
  return metric == "wall_time_s" || metric == "realtime_factor";
}

namespace {

// name: a file stem.
std::string ReadName(const SpecReader& r, const json& root) {
  const std::string name = r.String(root["name"], "name");
  const bool stem =
      !name.empty() && name != "." && name != ".." &&
      std::all_of(name.begin(), name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
      });
  if (!stem) {
    r.Fail("name", "must be a file stem (letters, digits, '_', '-', '.'), got '" + name + "'");
  }
  return name;
}

// parameters.<key>.range: [lower, upper], lower < upper.
void ReadRange(const SpecReader& r, const json& range, const std::string& path, Parameter* p) {
  const std::string rp = path + ".range";
  if (!range.is_array()) r.Fail(rp, "must be [lower, upper], got " + SpecReader::TypeOf(range));
  if (range.empty()) r.Fail(rp, "is empty: must be [lower, upper]");
  if (range.size() != 2) {
    r.Fail(rp, "must be [lower, upper], got " + std::to_string(range.size()) + " entries");
  }
  p->is_range = true;
  p->lower = r.Number(range[0], rp + "[0]");
  p->upper = r.Number(range[1], rp + "[1]");
  if (p->lower > p->upper) {
    r.Fail(rp, "lower (" + range[0].dump() + ") is greater than upper (" + range[1].dump() + ")");
  }
  if (p->lower == p->upper) {
    r.Fail(rp, "is empty (lower == upper = " + range[0].dump() + "): a single value is 'values: [" +
                   range[0].dump() + "]'");
  }
}

// parameters.<key>: exactly one of range / values, and levels for a range.
Parameter ReadParameter(const SpecReader& r, const std::string& key, const json& node) {
  const std::string path = "parameters." + key;
  Parameter p;
  p.key = key;
  if (p.key.empty() || p.key.front() == '.' || p.key.back() == '.' ||
      p.key.find("..") != std::string::npos) {
    r.Fail(path, "is not a dotted config key");
  }
  const json& def = r.Map(node, path);
  r.OnlyKeys(def, path, {"range", "values", "levels"});
  const bool has_range = def.contains("range"), has_values = def.contains("values");
  if (has_range == has_values) r.Fail(path, "needs exactly one of 'range' or 'values'");
  if (has_range) {
    ReadRange(r, def["range"], path, &p);
  } else {
    const json& values = def["values"];
    const std::string vp = path + ".values";
    if (!values.is_array()) r.Fail(vp, "must be a list, got " + SpecReader::TypeOf(values));
    if (values.empty()) r.Fail(vp, "is an empty list");
    for (const auto& v : values) p.values.push_back(v);
  }
  if (def.contains("levels")) {
    p.levels = static_cast<int>(r.Integer(def["levels"], path + ".levels", 1));
    if (!has_range) r.Fail(path + ".levels", "applies to a range only (a list is its levels)");
  }
  return p;
}

std::vector<Parameter> ReadParameters(const SpecReader& r, const json& root) {
  const json& params = r.Map(root["parameters"], "parameters");
  if (params.empty()) r.Fail("parameters", "must name at least one scenario config key");
  std::vector<Parameter> parameters;
  for (auto it = params.begin(); it != params.end(); ++it) {
    parameters.push_back(ReadParameter(r, it.key(), it.value()));
  }
  return parameters;
}

// design: its type and size, checked against the parameters' levels.
DesignSpec ReadDesign(const SpecReader& r, const json& root,
                      const std::vector<Parameter>& parameters) {
  DesignSpec spec;
  const json& design = r.Map(root["design"], "design");
  r.OnlyKeys(design, "design", {"type", "points", "levels"});
  if (!design.contains("type")) r.Fail("design.type", "is required");
  const std::string type = r.String(design["type"], "design.type");
  if (type == "grid") {
    spec.type = DesignType::kGrid;
    if (design.contains("points")) {
      r.Fail("design.points", "does not apply to a grid (its size is the product of the levels)");
    }
    if (design.contains("levels")) {
      spec.levels = static_cast<int>(r.Integer(design["levels"], "design.levels", 1));
    }
    for (const auto& p : parameters) {
      if (p.is_range && p.levels == 0 && spec.levels == 0) {
        r.Fail("parameters." + p.key,
               "a grid needs levels for this range: 'design.levels' or its own 'levels'");
      }
    }
  } else if (type == "random" || type == "latin_hypercube") {
    spec.type = type == "random" ? DesignType::kRandom : DesignType::kLatinHypercube;
    if (design.contains("levels")) r.Fail("design.levels", "applies to a grid only");
    if (!design.contains("points")) r.Fail("design.points", "is required for " + type);
    spec.points = static_cast<int>(r.Integer(design["points"], "design.points", 1));
    for (const auto& p : parameters) {
      if (p.levels != 0) r.Fail("parameters." + p.key + ".levels", "applies to a grid only");
    }
  } else {
    r.Fail("design.type", "must be one of 'grid', 'random', 'latin_hypercube', got '" + type + "'");
  }
  return spec;
}

// map: two different parameters.
std::vector<std::string> ReadMap(const SpecReader& r, const json& map,
                                 const std::vector<Parameter>& parameters) {
  if (!map.is_array() || map.size() != 2) {
    r.Fail("map", "must be a list of two parameter keys [x, y], got " + map.dump());
  }
  std::vector<std::string> keys;
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string key = r.String(map[i], "map[" + std::to_string(i) + "]");
    const bool known = std::any_of(parameters.begin(), parameters.end(),
                                   [&](const Parameter& p) { return p.key == key; });
    if (!known) r.Fail("map[" + std::to_string(i) + "]", "'" + key + "' is not a parameter");
    keys.push_back(key);
  }
  if (keys[0] == keys[1]) r.Fail("map", "needs two different parameters");
  return keys;
}

// metrics: known names, each once.
std::vector<std::string> ReadMetrics(const SpecReader& r, const json& metrics) {
  if (!metrics.is_array() || metrics.empty()) {
    r.Fail("metrics", "must be a non-empty list of metric names");
  }
  std::vector<std::string> names;
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    const std::string path = "metrics[" + std::to_string(i) + "]";
    const std::string m = r.String(metrics[i], path);
    const auto& known = KnownMetrics();
    if (std::find(known.begin(), known.end(), m) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      r.Fail(path, "unknown metric '" + m + "' (known: " + list + ")");
    }
    if (std::find(names.begin(), names.end(), m) != names.end()) {
      r.Fail(path, "metric '" + m + "' is listed twice");
    }
    names.push_back(m);
  }
  return names;
}

// failure: {metric, below | above}; the metric one of the campaign's. Without it, the default
// rule's metric (min_clearance_m) must be among them.
FailureRule ReadFailure(const SpecReader& r, const json& root,
                        const std::vector<std::string>& metrics) {
  FailureRule rule;
  auto listed = [&](const std::string& m) {
    return std::find(metrics.begin(), metrics.end(), m) != metrics.end();
  };
  if (!root.contains("failure")) {
    if (!listed(rule.metric)) {
      r.Fail("failure", "is required when the metrics do not include min_clearance_m");
    }
    return rule;
  }
  const json& f = r.Map(root["failure"], "failure");
  r.OnlyKeys(f, "failure", {"metric", "below", "above"});
  if (!f.contains("metric")) r.Fail("failure.metric", "is required");
  rule.metric = r.String(f["metric"], "failure.metric");
  if (!listed(rule.metric)) {
    r.Fail("failure.metric", "'" + rule.metric + "' is not one of the campaign's metrics");
  }
  if (f.contains("below") == f.contains("above")) {
    r.Fail("failure", "needs exactly one of 'below' or 'above'");
  }
  rule.below = f.contains("below");
  rule.bound =
      r.Number(f[rule.below ? "below" : "above"], rule.below ? "failure.below" : "failure.above");
  return rule;
}

}  // namespace

CampaignSpec ParseSpec(const experiments::ConfigTree& tree) {
  const SpecReader r(tree);
  const json& root = tree.root;
  CampaignSpec spec;
  spec.source = tree.source;
  spec.key_lines = tree.key_lines;
  r.OnlyKeys(root, "",
             {"name", "scenario", "base", "parameters", "design", "seeds", "seed", "metrics",
              "failure", "worst", "map"});
  for (const char* required : {"name", "scenario", "parameters", "design"}) {
    if (!root.contains(required)) r.Fail(required, "is required");
  }
  spec.name = ReadName(r, root);
  spec.scenario = r.String(root["scenario"], "scenario");
  if (root.contains("base")) spec.base = r.Map(root["base"], "base");
  spec.parameters = ReadParameters(r, root);
  spec.design = ReadDesign(r, root, spec.parameters);
  if (root.contains("seeds")) spec.seeds = static_cast<int>(r.Integer(root["seeds"], "seeds", 1));
  if (root.contains("seed")) {
    spec.seed = static_cast<std::uint64_t>(r.Integer(root["seed"], "seed", 0));
  }
  if (root.contains("worst")) spec.worst = static_cast<int>(r.Integer(root["worst"], "worst", 0));
  if (root.contains("map")) spec.map = ReadMap(r, root["map"], spec.parameters);
  spec.metrics = root.contains("metrics") ? ReadMetrics(r, root["metrics"]) : DefaultMetrics();
  spec.failure = ReadFailure(r, root, spec.metrics);
  return spec;
}

CampaignSpec LoadSpec(const std::filesystem::path& file) {
  return ParseSpec(experiments::LoadConfigTree(file));
}

}  // namespace dac::campaign
