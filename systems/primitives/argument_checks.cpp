#include "dac/systems/primitives/argument_checks.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace dac::systems::internal {

std::string FormatNumber(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

void ThrowArgument(const char* block, const char* argument, const std::string& what) {
  throw std::invalid_argument(std::string(block) + ": argument '" + argument + "' " + what);
}

void CheckPositiveSize(const char* block, const char* argument, int size) {
  if (size < 1) ThrowArgument(block, argument, "must be >= 1, got " + std::to_string(size));
}

namespace {
std::string Entry(const char* argument, const Eigen::Ref<const Eigen::MatrixXd>& value,
                  Eigen::Index i, Eigen::Index j) {
  std::string where = std::string(argument) + "(" + std::to_string(i);
  if (value.cols() != 1) where += ", " + std::to_string(j);
  return where + ") = " + FormatNumber(value(i, j));
}
}  // namespace

void CheckFinite(const char* block, const char* argument,
                 const Eigen::Ref<const Eigen::MatrixXd>& value) {
  for (Eigen::Index j = 0; j < value.cols(); ++j) {
    for (Eigen::Index i = 0; i < value.rows(); ++i) {
      if (!std::isfinite(value(i, j))) {
        ThrowArgument(block, argument, "has a non-finite entry " + Entry(argument, value, i, j));
      }
    }
  }
}

void CheckNotNan(const char* block, const char* argument,
                 const Eigen::Ref<const Eigen::MatrixXd>& value) {
  for (Eigen::Index j = 0; j < value.cols(); ++j) {
    for (Eigen::Index i = 0; i < value.rows(); ++i) {
      if (std::isnan(value(i, j))) {
        ThrowArgument(block, argument, "has a NaN entry " + Entry(argument, value, i, j));
      }
    }
  }
}

void CheckPeriod(const char* block, const char* argument, double period) {
  if (!(period > 0.0) || !std::isfinite(period)) {
    ThrowArgument(block, argument, "must be a finite period > 0, got " + FormatNumber(period));
  }
}

void CheckOffset(const char* block, const char* argument, double offset) {
  if (!(offset >= 0.0) || !std::isfinite(offset)) {
    ThrowArgument(block, argument, "must be a finite offset >= 0, got " + FormatNumber(offset));
  }
}

void CheckSize(const char* block, const char* argument, Eigen::Index size, Eigen::Index expected,
               const char* expected_from) {
  if (size != expected) {
    ThrowArgument(block, argument,
                  "has size " + std::to_string(size) + ", but " + expected_from + " has size " +
                      std::to_string(expected));
  }
}

}  // namespace dac::systems::internal
