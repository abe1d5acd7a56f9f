#pragma once
/// Scenario configuration files for the examples: JSON (.json) or YAML (.yaml, .yml), read into
/// plain config structs through one field list per struct that serves both directions:
///
///   template <class V> void VisitFields(V& v, MyConfig& c) {
///     v.Number("duration", c.duration, Limits::Positive());
///     v.Section("field", [&](V& s) { s.Number("radius", c.radius, Limits::Positive()); });
///     v.Check(c.f_disengage > c.f_engage, "f_disengage", "must be greater than f_engage");
///   }
///
/// ConfigReader runs it over a file's tree: a key that is present overwrites the default, a key
/// that is absent keeps it. ConfigWriter runs it to dump the effective config (JSON).
///
/// Errors (ConfigError, a std::invalid_argument) name the file and the full key path, e.g.
///   lwr.yaml: 'controller.f_disengage' (line 12): must be greater than f_engage (0.05), got 0.01
/// for: a key the struct does not have (listing the keys it has), a value of the wrong type
/// (naming the type wanted and the one found), a value outside its physical range, a vector of
/// the wrong size, a file that cannot be read or parsed (with the parser's line and column).

#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "dac/systems/framework/option_fields.h"

namespace dac::experiments {

class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The fields' ranges and vector sizes: the options structs' own declarations
/// (dac/systems/framework/option_fields.h), which these readers and writers visit.
using systems::kAnyLength;
using systems::kAnyLengthOrEmpty;
using systems::kScalarOrAnyLengthOrEmpty;
using systems::Limits;

/// A parsed config file: its tree, and (for YAML) the line of each key path.
struct ConfigTree {
  nlohmann::json root = nlohmann::json::object();
  std::string source = "<config>";       ///< file name used in messages
  std::map<std::string, int> key_lines;  ///< "a.b.c" → 1-based line (YAML only)
};

/// Reads `file`: .json as JSON, .yaml/.yml as YAML (plain scalars typed as null, bool, integer
/// or float where they read as one; quoted scalars stay strings). The top level must be a map.
/// Throws ConfigError naming the file (and line/column for syntax errors).
ConfigTree LoadConfigTree(const std::filesystem::path& file);
/// The same from text; `format` is "json" or "yaml".
ConfigTree ParseConfigText(const std::string& text, const std::string& format,
                           const std::string& source);

/// Fills a config struct from a ConfigTree (see the header comment).
class ConfigReader {
 public:
  explicit ConfigReader(const ConfigTree& tree);

  void Number(const std::string& key, double& value, Limits limits = Limits::Any());
  void Integer(const std::string& key, int& value, Limits limits = Limits::Any());
  void Integer(const std::string& key, std::uint64_t& value);
  void Boolean(const std::string& key, bool& value);
  void String(const std::string& key, std::string& value);
  /// One of `choices` (listed in the message otherwise).
  void Choice(const std::string& key, std::string& value, const std::vector<std::string>& choices);
  /// An enum by name: `names` is the enum's one table of {value, name} (e.g.
  /// diagrams::kPlantDynamicsNames); an unknown name is refused listing them.
  template <class Enum, std::size_t N>
  void Choice(const std::string& key, Enum& value,
              const std::array<std::pair<Enum, std::string_view>, N>& names) {
    std::string name;
    std::vector<std::string> choices;
    for (const auto& [v, n] : names) {
      choices.emplace_back(n);
      if (v == value) name = n;
    }
    Choice(key, name, choices);
    for (const auto& [v, n] : names) {
      if (n == name) value = v;
    }
  }
  /// A list of numbers; `size` ≥ 0 requires that many, kAnyLength any non-empty length,
  /// kAnyLengthOrEmpty also [] (an optional vector whose empty value means "the default", which
  /// is how ConfigWriter writes it).
  void Vector(const std::string& key, Eigen::VectorXd& value, int size = -1,
              Limits limits = Limits::Any());
  void Vector3(const std::string& key, Eigen::Vector3d& value, Limits limits = Limits::Any());
  /// A list of lists, each of `rows` numbers: column k of `value` is the k-th inner list.
  void Matrix(const std::string& key, Eigen::MatrixXd& value, int rows,
              Limits limits = Limits::Any());
  /// A nested map. Keys inside are checked like the top level's.
  void Section(const std::string& key, const std::function<void(ConfigReader&)>& fields);
  /// A cross-field rule: throws naming `key` (relative to this section) unless `ok`.
  void Check(bool ok, const std::string& key, const std::string& message) const;

  /// Throws for the first key of this section that no field read (listing the known keys).
  /// Run by Read() for the top level and by Section() for nested maps.
  void RejectUnknownKeys() const;

  /// Runs `visit(reader)` over the tree and rejects unknown keys.
  template <class Config, class Visit>
  static void Read(const ConfigTree& tree, Config& config, Visit&& visit) {
    ConfigReader reader(tree);
    visit(reader, config);
    reader.RejectUnknownKeys();
  }

  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;

 private:
  ConfigReader(const ConfigTree& tree, const nlohmann::json* node, std::string prefix);
  const nlohmann::json* Find(const std::string& key);
  std::string Path(const std::string& key) const;
  double ReadNumber(const std::string& key, const nlohmann::json& j, Limits limits) const;

  const ConfigTree* tree_;
  const nlohmann::json* node_;
  std::string prefix_;
  std::set<std::string> known_;
};

/// Dumps a config struct through the same field list (for DIR/<name>.config.json).
class ConfigWriter {
 public:
  void Number(const std::string& key, double& value, Limits = {}) { node_[key] = value; }
  void Integer(const std::string& key, int& value, Limits = {}) { node_[key] = value; }
  void Integer(const std::string& key, std::uint64_t& value) { node_[key] = value; }
  void Boolean(const std::string& key, bool& value) { node_[key] = value; }
  void String(const std::string& key, std::string& value) { node_[key] = value; }
  void Choice(const std::string& key, std::string& value, const std::vector<std::string>&) {
    node_[key] = value;
  }
  template <class Enum, std::size_t N>
  void Choice(const std::string& key, Enum& value,
              const std::array<std::pair<Enum, std::string_view>, N>& names) {
    for (const auto& [v, n] : names) {
      if (v == value) node_[key] = std::string(n);
    }
  }
  void Vector(const std::string& key, Eigen::VectorXd& value, int = -1, Limits = {});
  void Vector3(const std::string& key, Eigen::Vector3d& value, Limits = {});
  void Matrix(const std::string& key, Eigen::MatrixXd& value, int rows, Limits = {});
  void Section(const std::string& key, const std::function<void(ConfigWriter&)>& fields);
  void Check(bool, const std::string&, const std::string&) const {}

  template <class Config, class Visit>
  static nlohmann::json Write(const Config& config, Visit&& visit) {
    ConfigWriter writer;
    Config copy = config;
    visit(writer, copy);
    return writer.node_;
  }

 private:
  nlohmann::json node_ = nlohmann::json::object();
};

}  // namespace dac::experiments
