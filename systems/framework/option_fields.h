#pragma once
/// Option fields — one declaration of an options struct's fields, next to the struct (as
/// Drake's Serialize). It gives each field its key, its physical range and the rules between
/// fields:
///
///   template <class V> void VisitFields(V& v, PhantomOptions& o) {
///     v.Number("natural_frequency", o.natural_frequency, Limits::Positive());
///     v.Choice("shape", o.shape, kPhantomShapeNames);
///     v.Check(o.r_min < o.radius, "r_min", "must be smaller than radius");
///   }
///
/// and that one declaration is used everywhere the fields are named:
///   - the block's constructor: CheckOptionFields("PhantomDynamics", options) checks every range
///     and rule once, throwing std::invalid_argument("PhantomDynamics: options.natural_frequency
///     = -1 must be > 0");
///   - the configuration files (experiments::ConfigReader, ConfigWriter): the same keys in a
///     file's section, the same ranges, errors naming the file and the key path;
///   - the campaign's dotted keys ("phantom.natural_frequency"), which are those paths.
///
/// A visitor has: Number(key, double&, Limits), Integer(key, int&, Limits),
/// Integer(key, std::uint64_t&), Boolean(key, bool&), String(key, std::string&),
/// Choice(key, Enum&, names: std::array<std::pair<Enum, std::string_view>, N>),
/// Vector(key, Eigen::VectorXd&, size, Limits), Vector3(key, Eigen::Vector3d&, Limits),
/// Matrix(key, Eigen::MatrixXd&, rows, Limits), Section(key, fields(V&)), Check(ok, key, message).

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Core>

namespace dac::systems {

/// The allowed range of a number: [lo, hi] with either end open or closed; finite unless
/// allow_infinite (then ±inf pass where the range includes them; NaN never does).
struct Limits {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool allow_infinite = false;

  static Limits Any() { return {}; }
  static Limits Positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Limits NonNegative() { return {0.0, std::numeric_limits<double>::infinity()}; }
  static Limits Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Limits OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }
  /// > 0, +inf included (e.g. "never").
  static Limits PositiveOrInfinite() {
    return {0.0, std::numeric_limits<double>::infinity(), true, false, true};
  }
  bool Contains(double x) const;
  std::string Describe() const;  ///< e.g. "> 0", "in [0, 1]", "finite"
};

/// Vector sizes for a visitor's Vector besides an exact count.
inline constexpr int kAnyLength = -1;
inline constexpr int kAnyLengthOrEmpty = -2;
/// kAnyLengthOrEmpty, or a single number (read as a one-entry vector).
inline constexpr int kScalarOrAnyLengthOrEmpty = -3;

/// A number as the messages print it ("0.1", "1e-09", "nan").
std::string FormatOptionNumber(double value);

/// The visitor of CheckOptionFields: it reads the fields and throws std::invalid_argument at the
/// first value outside its range, naming `owner` and the field's path: "owner: options.a.b = …"
/// (a block's options), or quoted as a config key, "scenario: 'plant.a' = …".
class OptionChecker {
 public:
  explicit OptionChecker(std::string owner, std::string prefix = "options.", bool quoted = false)
      : owner_(std::move(owner)), prefix_(std::move(prefix)), quoted_(quoted) {}

  void Number(const std::string& key, const double& value, Limits limits = Limits::Any()) const;
  void Integer(const std::string& key, const int& value, Limits limits = Limits::Any()) const;
  void Integer(const std::string&, const std::uint64_t&) const {}
  void Boolean(const std::string&, const bool&) const {}
  void String(const std::string&, const std::string&) const {}
  template <class Enum, std::size_t N>
  void Choice(const std::string& key, const Enum& value,
              const std::array<std::pair<Enum, std::string_view>, N>& names) const {
    for (const auto& [v, n] : names) {
      if (v == value) return;
    }
    Fail(key, "= " + std::to_string(static_cast<long long>(value)) + " is not one of its " +
                  std::to_string(N) + " named values");
  }
  void Vector(const std::string& key, const Eigen::VectorXd& value, int size = kAnyLength,
              Limits limits = Limits::Any()) const;
  void Vector3(const std::string& key, const Eigen::Vector3d& value,
               Limits limits = Limits::Any()) const;
  void Matrix(const std::string& key, const Eigen::MatrixXd& value, int rows,
              Limits limits = Limits::Any()) const;
  void Section(const std::string& key, const std::function<void(OptionChecker&)>& fields) const;
  void Check(bool ok, const std::string& key, const std::string& message) const;

 private:
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;
  void Entries(const std::string& key, const double* data, Eigen::Index n, Limits limits) const;

  std::string owner_;
  std::string prefix_;
  bool quoted_ = false;
};

/// Checks `options` against its VisitFields declaration (found by argument-dependent lookup);
/// throws std::invalid_argument naming `owner` and the field. Returns the options.
template <class Options>
const Options& CheckOptionFields(const std::string& owner, const Options& options) {
  OptionChecker checker(owner);
  Options copy = options;  // VisitFields takes the struct to fill; the checker only reads it
  VisitFields(checker, copy);
  return options;
}

}  // namespace dac::systems
