// RunResult::Encode / Decode (engine.h): one line of JSON.
#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "dac/systems/analysis/campaign/engine.h"

namespace dac::campaign {

namespace {

nlohmann::json EncodeDouble(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return x;
}

double DecodeDouble(const nlohmann::json& j, const std::string& what) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  throw std::invalid_argument("RunResult: '" + what +
                              "' must be a number, \"nan\", \"inf\" or "
                              "\"-inf\", got " +
                              j.dump());
}

bool Same(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || (a == b && std::signbit(a) == std::signbit(b));
}

}  // namespace

RunResult RunResult::Ok(std::size_t index, std::vector<double> values) {
  RunResult r;
  r.index = index;
  r.values = std::move(values);
  return r;
}

RunResult RunResult::Failed(std::size_t index, std::string error, std::size_t num_values) {
  RunResult r;
  r.index = index;
  r.ok = false;
  r.error = std::move(error);
  r.values.assign(num_values, std::numeric_limits<double>::quiet_NaN());
  return r;
}

std::string RunResult::Encode() const {
  nlohmann::json j = nlohmann::json::object();
  j["index"] = index;
  j["ok"] = ok;
  j["error"] = error;
  nlohmann::json v = nlohmann::json::array();
  for (double x : values) v.push_back(EncodeDouble(x));
  j["values"] = v;
  j["wall_time_s"] = EncodeDouble(wall_time_s);
  // Invalid UTF-8 in an error text (e.g. from a file name) is replaced, never thrown.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

RunResult RunResult::Decode(std::string_view text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(std::string("RunResult: not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument("RunResult: must be a JSON object");
  for (const char* key : {"index", "ok", "error", "values", "wall_time_s"}) {
    if (!j.contains(key)) throw std::invalid_argument(std::string("RunResult: no '") + key + "'");
  }
  RunResult r;
  if (!j["index"].is_number_unsigned()) {
    throw std::invalid_argument("RunResult: 'index' must be a non-negative integer");
  }
  r.index = j["index"].get<std::size_t>();
  if (!j["ok"].is_boolean()) throw std::invalid_argument("RunResult: 'ok' must be a boolean");
  r.ok = j["ok"].get<bool>();
  if (!j["error"].is_string()) throw std::invalid_argument("RunResult: 'error' must be a string");
  r.error = j["error"].get<std::string>();
  if (!j["values"].is_array()) throw std::invalid_argument("RunResult: 'values' must be a list");
  for (std::size_t i = 0; i < j["values"].size(); ++i) {
    r.values.push_back(DecodeDouble(j["values"][i], "values[" + std::to_string(i) + "]"));
  }
  r.wall_time_s = DecodeDouble(j["wall_time_s"], "wall_time_s");
  return r;
}

bool RunResult::SameAs(const RunResult& o) const {
  if (index != o.index || ok != o.ok || error != o.error || values.size() != o.values.size() ||
      !Same(wall_time_s, o.wall_time_s)) {
    return false;
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!Same(values[i], o.values[i])) return false;
  }
  return true;
}

}  // namespace dac::campaign
