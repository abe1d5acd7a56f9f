#include "dac/diagrams/experiments/config_io.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace dac::experiments {

namespace {

std::string Num(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

std::string TypeOf(const nlohmann::json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number (" + j.dump() + ")";
  if (j.is_string()) return "a string (" + j.dump() + ")";
  if (j.is_array()) return "a list";
  if (j.is_object()) return "a map";
  return j.type_name();
}

// A YAML plain scalar as the JSON value it reads as: null, bool, integer, float or string.
nlohmann::json PlainScalar(const std::string& s) {
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") return nullptr;
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  const char* begin = s.c_str();
  char* end = nullptr;
  errno = 0;
  const long long i = std::strtoll(begin, &end, 10);
  if (errno == 0 && end != begin && *end == '\0') return i;
  errno = 0;
  const double d = std::strtod(begin, &end);
  if (errno == 0 && end != begin && *end == '\0' && std::isfinite(d)) return d;
  if (s == ".inf" || s == "+.inf") return std::numeric_limits<double>::infinity();
  if (s == "-.inf") return -std::numeric_limits<double>::infinity();
  if (s == ".nan" || s == ".NaN") return std::numeric_limits<double>::quiet_NaN();
  return s;
}

nlohmann::json FromYaml(const YAML::Node& node, const std::string& path, ConfigTree* tree) {
  if (!path.empty() && node.Mark().line >= 0) tree->key_lines[path] = node.Mark().line + 1;
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return nullptr;
    case YAML::NodeType::Scalar:
      // yaml-cpp tags quoted scalars "!" and plain ones "?".
      if (node.Tag() == "!") return node.Scalar();
      return PlainScalar(node.Scalar());
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      int i = 0;
      for (const auto& item : node) {
        a.push_back(FromYaml(item, path + "[" + std::to_string(i) + "]", tree));
        ++i;
      }
      return a;
    }
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& kv : node) {
        const std::string key = kv.first.as<std::string>();
        const std::string child = path.empty() ? key : path + "." + key;
        if (o.contains(key)) {
          throw ConfigError(tree->source + ": '" + child + "' (line " +
                            std::to_string(kv.first.Mark().line + 1) + "): duplicate key");
        }
        tree->key_lines[child] = kv.first.Mark().line + 1;
        o[key] = FromYaml(kv.second, child, tree);
        tree->key_lines[child] = kv.first.Mark().line + 1;
      }
      return o;
    }
  }
  return nullptr;
}

std::string Join(const std::set<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out.empty() ? "(none)" : out;
}

}  // namespace

ConfigTree ParseConfigText(const std::string& text, const std::string& format,
                           const std::string& source) {
  ConfigTree tree;
  tree.source = source;
  if (format == "json") {
    try {
      tree.root = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw ConfigError(source + ": not valid JSON: " + e.what());
    }
  } else if (format == "yaml") {
    try {
      const YAML::Node node = YAML::Load(text);
      tree.root = FromYaml(node, "", &tree);
    } catch (const YAML::Exception& e) {
      throw ConfigError(source + ": not valid YAML (line " + std::to_string(e.mark.line + 1) +
                        ", column " + std::to_string(e.mark.column + 1) + "): " + e.msg);
    }
  } else {
    throw ConfigError(source + ": unknown config format '" + format + "' (json or yaml)");
  }
  if (tree.root.is_null()) tree.root = nlohmann::json::object();
  if (!tree.root.is_object()) {
    throw ConfigError(source + ": the top level must be a map of keys, got " + TypeOf(tree.root));
  }
  return tree;
}

ConfigTree LoadConfigTree(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string() + ": cannot open the config file");
  std::ostringstream text;
  text << in.rdbuf();
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::string format;
  if (ext == ".json") {
    format = "json";
  } else if (ext == ".yaml" || ext == ".yml") {
    format = "yaml";
  } else {
    throw ConfigError(file.string() + ": unknown config extension '" + ext +
                      "' (use .json, .yaml or .yml)");
  }
  return ParseConfigText(text.str(), format, file.string());
}

// ---------------------------------------------------------------- ConfigReader

ConfigReader::ConfigReader(const ConfigTree& tree) : ConfigReader(tree, &tree.root, "") {}

ConfigReader::ConfigReader(const ConfigTree& tree, const nlohmann::json* node, std::string prefix)
    : tree_(&tree), node_(node), prefix_(std::move(prefix)) {}

std::string ConfigReader::Path(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

void ConfigReader::Fail(const std::string& key, const std::string& message) const {
  const std::string path = Path(key);
  std::string where = tree_->source + ": '" + path + "'";
  if (auto it = tree_->key_lines.find(path); it != tree_->key_lines.end()) {
    where += " (line " + std::to_string(it->second) + ")";
  }
  throw ConfigError(where + ": " + message);
}

void ConfigReader::Check(bool ok, const std::string& key, const std::string& message) const {
  if (!ok) Fail(key, message);
}

const nlohmann::json* ConfigReader::Find(const std::string& key) {
  known_.insert(key);
  auto it = node_->find(key);
  if (it == node_->end()) return nullptr;
  return &*it;
}

double ConfigReader::ReadNumber(const std::string& key, const nlohmann::json& j,
                                Limits limits) const {
  if (!j.is_number()) Fail(key, "must be a number, got " + TypeOf(j));
  const double x = j.get<double>();
  if (!limits.Contains(x)) Fail(key, "must be " + limits.Describe() + ", got " + Num(x));
  return x;
}

void ConfigReader::Number(const std::string& key, double& value, Limits limits) {
  if (const auto* j = Find(key)) value = ReadNumber(key, *j, limits);
}

void ConfigReader::Integer(const std::string& key, int& value, Limits limits) {
  const auto* j = Find(key);
  if (j == nullptr) return;
  if (!j->is_number_integer()) Fail(key, "must be an integer, got " + TypeOf(*j));
  const long long i = j->get<long long>();
  if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max() ||
      !limits.Contains(static_cast<double>(i))) {
    Fail(key, "must be an integer " + limits.Describe() + ", got " + std::to_string(i));
  }
  value = static_cast<int>(i);
}

void ConfigReader::Integer(const std::string& key, std::uint64_t& value) {
  const auto* j = Find(key);
  if (j == nullptr) return;
  if (!j->is_number_integer() ||
      (j->is_number_integer() && !j->is_number_unsigned() && j->get<long long>() < 0)) {
    Fail(key, "must be a non-negative integer, got " + TypeOf(*j));
  }
  value = j->get<std::uint64_t>();
}

void ConfigReader::Boolean(const std::string& key, bool& value) {
  const auto* j = Find(key);
  if (j == nullptr) return;
  if (!j->is_boolean()) Fail(key, "must be true or false, got " + TypeOf(*j));
  value = j->get<bool>();
}

void ConfigReader::String(const std::string& key, std::string& value) {
  const auto* j = Find(key);
  if (j == nullptr) return;
  if (!j->is_string()) Fail(key, "must be a string, got " + TypeOf(*j));
  value = j->get<std::string>();
}

void ConfigReader::Choice(const std::string& key, std::string& value,
                          const std::vector<std::string>& choices) {
  std::string s = value;
  String(key, s);
  for (const auto& c : choices) {
    if (c == s) {
      value = s;
      return;
    }
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "'" : ", '") + c + "'";
  Fail(key, "must be one of " + list + ", got '" + s + "'");
}

void ConfigReader::Vector(const std::string& key, Eigen::VectorXd& value, int size, Limits limits) {
  const auto* j = Find(key);
  if (j == nullptr) return;
  if (size == kScalarOrAnyLengthOrEmpty && j->is_number()) {
    value = Eigen::VectorXd::Constant(1, ReadNumber(key, *j, limits));
    return;
  }
  if (!j->is_array()) {
    Fail(key, std::string(size == kScalarOrAnyLengthOrEmpty ? "must be a number or " : "must be ") +
                  "a list of numbers, got " + TypeOf(*j));
  }
  if (size >= 0 && static_cast<int>(j->size()) != size) {
    Fail(key, "must have " + std::to_string(size) + " entries, got " + std::to_string(j->size()));
  }
  if (size == kAnyLength && j->empty()) Fail(key, "must not be empty");
  Eigen::VectorXd v(static_cast<Eigen::Index>(j->size()));
  for (std::size_t i = 0; i < j->size(); ++i) {
    v[static_cast<Eigen::Index>(i)] =
        ReadNumber(key + "[" + std::to_string(i) + "]", (*j)[i], limits);
  }
  value = v;
}

void ConfigReader::Vector3(const std::string& key, Eigen::Vector3d& value, Limits limits) {
  Eigen::VectorXd v = value;
  Vector(key, v, 3, limits);
  value = v;
}

void ConfigReader::Matrix(const std::string& key, Eigen::MatrixXd& value, int rows, Limits limits) {
  const auto* j = Find(key);
  if (j == nullptr) return;
  const std::string shape = "a list of [" + std::to_string(rows) + " numbers] lists";
  if (!j->is_array() || j->empty()) Fail(key, "must be " + shape + ", got " + TypeOf(*j));
  Eigen::MatrixXd m(rows, static_cast<Eigen::Index>(j->size()));
  for (std::size_t k = 0; k < j->size(); ++k) {
    const auto& item = (*j)[k];
    const std::string item_key = key + "[" + std::to_string(k) + "]";
    if (!item.is_array() || static_cast<int>(item.size()) != rows) {
      Fail(item_key,
           "must be a list of " + std::to_string(rows) + " numbers, got " +
               (item.is_array() ? "a list of " + std::to_string(item.size()) : TypeOf(item)));
    }
    for (int r = 0; r < rows; ++r) {
      m(r, static_cast<Eigen::Index>(k)) = ReadNumber(item_key + "[" + std::to_string(r) + "]",
                                                      item[static_cast<std::size_t>(r)], limits);
    }
  }
  value = m;
}

void ConfigReader::Section(const std::string& key,
                           const std::function<void(ConfigReader&)>& fields) {
  const auto* j = Find(key);
  static const nlohmann::json kEmpty = nlohmann::json::object();
  if (j != nullptr && !j->is_object()) Fail(key, "must be a map of keys, got " + TypeOf(*j));
  ConfigReader section(*tree_, j != nullptr ? j : &kEmpty, Path(key));
  fields(section);
  section.RejectUnknownKeys();
}

void ConfigReader::RejectUnknownKeys() const {
  for (auto it = node_->begin(); it != node_->end(); ++it) {
    if (known_.count(it.key()) == 0) {
      Fail(it.key(), "unknown key (known keys here: " + Join(known_) + ")");
    }
  }
}

// ---------------------------------------------------------------- ConfigWriter

void ConfigWriter::Vector(const std::string& key, Eigen::VectorXd& value, int, Limits) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < value.size(); ++i) a.push_back(value[i]);
  node_[key] = a;
}

void ConfigWriter::Vector3(const std::string& key, Eigen::Vector3d& value, Limits) {
  node_[key] = {value.x(), value.y(), value.z()};
}

void ConfigWriter::Matrix(const std::string& key, Eigen::MatrixXd& value, int, Limits) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index k = 0; k < value.cols(); ++k) {
    nlohmann::json col = nlohmann::json::array();
    for (Eigen::Index r = 0; r < value.rows(); ++r) col.push_back(value(r, k));
    a.push_back(col);
  }
  node_[key] = a;
}

void ConfigWriter::Section(const std::string& key,
                           const std::function<void(ConfigWriter&)>& fields) {
  ConfigWriter section;
  fields(section);
  node_[key] = section.node_;
}

}  // namespace dac::experiments
