#include "dac/systems/primitives/saturation.h"

#include <string>

#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
const char* const kBlock = "Saturation";

Eigen::VectorXd Constant(double value, int size) {
  internal::CheckPositiveSize(kBlock, "size", size);
  return Eigen::VectorXd::Constant(size, value);
}

// The limits' checks; returns max.
const Eigen::VectorXd& CheckedMax(const Eigen::VectorXd& min, const Eigen::VectorXd& max) {
  internal::CheckPositiveSize(kBlock, "min.size()", static_cast<int>(min.size()));
  internal::CheckSize(kBlock, "max", max.size(), min.size(), "'min'");
  internal::CheckNotNan(kBlock, "min", min);
  internal::CheckNotNan(kBlock, "max", max);
  for (Eigen::Index i = 0; i < min.size(); ++i) {
    if (min[i] > max[i]) {
      const std::string index = std::to_string(i);
      internal::ThrowArgument(kBlock, "min",
                              "exceeds 'max' at index " + index + ": min(" + index +
                                  ") = " + internal::FormatNumber(min[i]) + " > max(" + index +
                                  ") = " + internal::FormatNumber(max[i]));
    }
  }
  return max;
}
}  // namespace

Saturation::Saturation(double min, double max, int size)
    : Saturation(Constant(min, size), Constant(max, size)) {}

Saturation::Saturation(const Eigen::VectorXd& min, const Eigen::VectorXd& max)
    : min_(min),
      max_(CheckedMax(min, max)),
      u_(DeclareVectorInputPort("u", static_cast<int>(min_.size()))),
      y_(DeclareVectorOutputPort("y", static_cast<int>(min_.size()), &Saturation::CalcOutput,
                                 {DependencyTicket::input(u_)})) {}

void Saturation::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  const Eigen::VectorXd& u = EvalVectorInput(context, u_);
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    // Written with comparisons so that a NaN input stays NaN (both tests are false).
    const double v = u[i];
    (*y)[i] = v < min_[i] ? min_[i] : (v > max_[i] ? max_[i] : v);
  }
}

}  // namespace dac::systems
