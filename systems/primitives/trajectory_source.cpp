#include "dac/systems/primitives/trajectory_source.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
const char* const kBlock = "TrajectorySource";
}  // namespace

TrajectorySource::TrajectorySource(std::vector<double> times, Eigen::MatrixXd values,
                                   TrajectoryInterpolation interpolation)
    : times_(std::move(times)), values_(std::move(values)), interpolation_(interpolation) {
  Validate(nullptr, nullptr);
  if (interpolation_ != TrajectoryInterpolation::kPiecewiseLinear) {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(values_.rows());
    ComputeMoments(zero, zero);
  }
  DeclarePorts();
}

TrajectorySource::TrajectorySource(std::vector<double> times, Eigen::MatrixXd values,
                                   const Eigen::VectorXd& initial_velocity,
                                   const Eigen::VectorXd& final_velocity)
    : times_(std::move(times)),
      values_(std::move(values)),
      interpolation_(TrajectoryInterpolation::kCubicClamped) {
  Validate(&initial_velocity, &final_velocity);
  ComputeMoments(initial_velocity, final_velocity);
  DeclarePorts();
}

void TrajectorySource::Validate(const Eigen::VectorXd* initial_velocity,
                                const Eigen::VectorXd* final_velocity) {
  const int n = static_cast<int>(times_.size());
  if (n < 2) {
    internal::ThrowArgument(kBlock, "times", "needs at least 2 knots, got " + std::to_string(n));
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(times_[static_cast<size_t>(i)])) {
      internal::ThrowArgument(kBlock, "times",
                              "has a non-finite entry times[" + std::to_string(i) +
                                  "] = " + internal::FormatNumber(times_[static_cast<size_t>(i)]));
    }
    if (i > 0 && !(times_[static_cast<size_t>(i)] > times_[static_cast<size_t>(i - 1)])) {
      internal::ThrowArgument(kBlock, "times",
                              "must be strictly increasing, but times[" + std::to_string(i) +
                                  "] = " + internal::FormatNumber(times_[static_cast<size_t>(i)]) +
                                  " <= times[" + std::to_string(i - 1) + "] = " +
                                  internal::FormatNumber(times_[static_cast<size_t>(i - 1)]));
    }
  }
  internal::CheckPositiveSize(kBlock, "values.rows()", static_cast<int>(values_.rows()));
  if (values_.cols() != n) {
    internal::ThrowArgument(kBlock, "values",
                            "has " + std::to_string(values_.cols()) +
                                " columns (knots), but 'times' has " + std::to_string(n) +
                                " entries");
  }
  internal::CheckFinite(kBlock, "values", values_);
  if (initial_velocity != nullptr) {
    internal::CheckSize(kBlock, "initial_velocity", initial_velocity->size(), values_.rows(),
                        "a knot of 'values'");
    internal::CheckFinite(kBlock, "initial_velocity", *initial_velocity);
  }
  if (final_velocity != nullptr) {
    internal::CheckSize(kBlock, "final_velocity", final_velocity->size(), values_.rows(),
                        "a knot of 'values'");
    internal::CheckFinite(kBlock, "final_velocity", *final_velocity);
  }
}

// Solves the tridiagonal system of the header for the moments, all elements at once
// (Thomas algorithm; the matrix is strictly diagonally dominant, so no pivoting is needed).
void TrajectorySource::ComputeMoments(const Eigen::VectorXd& initial_velocity,
                                      const Eigen::VectorXd& final_velocity) {
  const int knots = num_knots();
  const int last = knots - 1;
  const bool natural = interpolation_ == TrajectoryInterpolation::kCubicNatural;
  auto h = [this](int i) {
    return times_[static_cast<size_t>(i + 1)] - times_[static_cast<size_t>(i)];
  };
  auto slope = [this, &h](int i) -> Eigen::VectorXd {
    return (values_.col(i + 1) - values_.col(i)) / h(i);
  };
  // Row i: sub[i] M_{i-1} + diag[i] M_i + super[i] M_{i+1} = rhs.col(i).
  std::vector<double> sub(static_cast<size_t>(knots), 0.0), diag(static_cast<size_t>(knots), 0.0),
      super(static_cast<size_t>(knots), 0.0);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(values_.rows(), knots);
  if (natural) {
    diag[0] = 1.0;
  } else {
    diag[0] = 2.0 * h(0);
    super[0] = h(0);
    rhs.col(0) = 6.0 * (slope(0) - initial_velocity);
  }
  for (int i = 1; i < last; ++i) {
    sub[static_cast<size_t>(i)] = h(i - 1);
    diag[static_cast<size_t>(i)] = 2.0 * (h(i - 1) + h(i));
    super[static_cast<size_t>(i)] = h(i);
    rhs.col(i) = 6.0 * (slope(i) - slope(i - 1));
  }
  if (natural) {
    diag[static_cast<size_t>(last)] = 1.0;
  } else {
    sub[static_cast<size_t>(last)] = h(last - 1);
    diag[static_cast<size_t>(last)] = 2.0 * h(last - 1);
    rhs.col(last) = 6.0 * (final_velocity - slope(last - 1));
  }
  // Forward elimination, then back substitution.
  for (int i = 1; i < knots; ++i) {
    const size_t k = static_cast<size_t>(i);
    const double factor = sub[k] / diag[k - 1];
    diag[k] -= factor * super[k - 1];
    rhs.col(i) -= factor * rhs.col(i - 1);
  }
  moments_.resize(values_.rows(), knots);
  moments_.col(last) = rhs.col(last) / diag[static_cast<size_t>(last)];
  for (int i = last - 1; i >= 0; --i) {
    const size_t k = static_cast<size_t>(i);
    moments_.col(i) = (rhs.col(i) - super[k] * moments_.col(i + 1)) / diag[k];
  }
}

void TrajectorySource::DeclarePorts() {
  const int n = size();
  const char* const names[3] = {"y", "ydot", "yddot"};
  for (int order = 0; order < 3; ++order) {
    outputs_.push_back(
        DeclareVectorOutputPort(names[order], n,
                                [this, order](const Context& context, Eigen::VectorXd* out) {
                                  EvalDerivative(context.get_time(), order, out);
                                },
                                {DependencyTicket::time()}));
  }
}

void TrajectorySource::EvalDerivative(double t, int order, Eigen::VectorXd* out) const {
  if (order < 0 || order > 2) {
    internal::ThrowArgument(kBlock, "order", "must be 0, 1 or 2, got " + std::to_string(order));
  }
  if (out->size() != values_.rows()) out->resize(values_.rows());
  // Constant hold outside the knots.
  if (t < times_.front() || t > times_.back()) {
    if (order == 0) {
      *out = t < times_.front() ? values_.col(0) : values_.col(num_knots() - 1);
    } else {
      out->setZero();
    }
    return;
  }
  // Segment i with t_i <= t < t_{i+1} (the last segment for t = t_N).
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  int i = static_cast<int>(it - times_.begin()) - 1;
  i = std::clamp(i, 0, num_knots() - 2);
  const double t0 = times_[static_cast<size_t>(i)];
  const double t1 = times_[static_cast<size_t>(i + 1)];
  const double h = t1 - t0;
  const auto x0 = values_.col(i);
  const auto x1 = values_.col(i + 1);

  if (interpolation_ == TrajectoryInterpolation::kPiecewiseLinear) {
    switch (order) {
      case 0: {
        const double s = (t - t0) / h;
        out->noalias() = (1.0 - s) * x0 + s * x1;
        break;
      }
      case 1:
        out->noalias() = (x1 - x0) / h;
        break;
      default:
        out->setZero();
        break;
    }
    return;
  }

  const auto m0 = moments_.col(i);
  const auto m1 = moments_.col(i + 1);
  const double a = t1 - t;  // distance to the right knot
  const double b = t - t0;  // distance to the left knot
  switch (order) {
    case 0:
      out->noalias() = (a * a * a / (6.0 * h)) * m0 + (b * b * b / (6.0 * h)) * m1 +
                       (a / h) * (x0 - (h * h / 6.0) * m0) + (b / h) * (x1 - (h * h / 6.0) * m1);
      break;
    case 1:
      out->noalias() = (-a * a / (2.0 * h)) * m0 + (b * b / (2.0 * h)) * m1 + (x1 - x0) / h -
                       (h / 6.0) * (m1 - m0);
      break;
    default:
      out->noalias() = (a / h) * m0 + (b / h) * m1;
      break;
  }
}

Eigen::VectorXd TrajectorySource::value(double t) const {
  Eigen::VectorXd out(values_.rows());
  EvalDerivative(t, 0, &out);
  return out;
}

}  // namespace dac::systems
