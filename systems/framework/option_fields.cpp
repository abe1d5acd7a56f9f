#include "dac/systems/framework/option_fields.h"

#include <cmath>
#include <sstream>

namespace dac::systems {

bool Limits::Contains(double x) const {
  if (std::isnan(x) || (std::isinf(x) && !allow_infinite)) return false;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

std::string FormatOptionNumber(double value) {
  std::ostringstream s;
  s.precision(6);
  s << value;
  return s.str();
}

std::string Limits::Describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (allow_infinite) {
    const std::string lower =
        has_lo ? std::string(lo_open ? "> " : ">= ") + FormatOptionNumber(lo) : "";
    return lower.empty() ? "not NaN" : lower + " (inf allowed)";
  }
  if (has_lo && has_hi) {
    return std::string("in ") + (lo_open ? "(" : "[") + FormatOptionNumber(lo) + ", " +
           FormatOptionNumber(hi) + (hi_open ? ")" : "]");
  }
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + FormatOptionNumber(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + FormatOptionNumber(hi);
  return "finite";
}

void OptionChecker::Fail(const std::string& key, const std::string& message) const {
  const std::string path = prefix_ + key;
  throw std::invalid_argument(owner_ + ": " + (quoted_ ? "'" + path + "'" : path) + " " + message);
}

void OptionChecker::Number(const std::string& key, const double& value, Limits limits) const {
  if (!limits.Contains(value)) {
    Fail(key, "= " + FormatOptionNumber(value) + " must be " +
                  (limits.allow_infinite || limits.Describe() == "finite"
                       ? limits.Describe()
                       : "finite and " + limits.Describe()));
  }
}

void OptionChecker::Integer(const std::string& key, const int& value, Limits limits) const {
  if (!limits.Contains(value))
    Fail(key, "= " + std::to_string(value) + " must be " + limits.Describe());
}

void OptionChecker::Entries(const std::string& key, const double* data, Eigen::Index n,
                            Limits limits) const {
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!limits.Contains(data[i])) {
      Fail(key + "[" + std::to_string(i) + "]",
           "= " + FormatOptionNumber(data[i]) + " must be " +
               (limits.Describe() == "finite" ? "finite" : "finite and " + limits.Describe()));
    }
  }
}

void OptionChecker::Vector(const std::string& key, const Eigen::VectorXd& value, int size,
                           Limits limits) const {
  if (size >= 0 && value.size() != size) {
    Fail(key, "has " + std::to_string(value.size()) + " entries, needs " + std::to_string(size));
  }
  if (size == kAnyLength && value.size() == 0) Fail(key, "is empty");
  Entries(key, value.data(), value.size(), limits);
}

void OptionChecker::Vector3(const std::string& key, const Eigen::Vector3d& value,
                            Limits limits) const {
  Entries(key, value.data(), 3, limits);
}

void OptionChecker::Matrix(const std::string& key, const Eigen::MatrixXd& value, int rows,
                           Limits limits) const {
  if (value.size() > 0 && value.rows() != rows) {
    Fail(key, "has entries of " + std::to_string(value.rows()) + " numbers, needs " +
                  std::to_string(rows));
  }
  Entries(key, value.data(), value.size(), limits);
}

void OptionChecker::Section(const std::string& key,
                            const std::function<void(OptionChecker&)>& fields) const {
  OptionChecker inner(owner_, prefix_ + key + ".", quoted_);
  fields(inner);
}

void OptionChecker::Check(bool ok, const std::string& key, const std::string& message) const {
  if (!ok) Fail(key, message);
}

}  // namespace dac::systems
