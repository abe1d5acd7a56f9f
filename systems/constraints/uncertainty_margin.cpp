#include "dac/systems/constraints/uncertainty_margin.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dac::constraints {

using systems::Context;
using systems::DependencyTicket;

namespace {

const UncertaintyMarginOptions& Validated(const UncertaintyMarginOptions& o) {
  return systems::CheckOptionFields("UncertaintyMargin", o);  // every range and rule of VisitFields
}

}  // namespace

UncertaintyMargin::UncertaintyMargin(const UncertaintyMarginOptions& options)
    : options_(Validated(options)),
      uncertainty_(DeclareVectorInputPort("uncertainty", 3)),
      threshold_(DeclareVectorOutputPort(
          "threshold", 3,
          [this](const Context& context, Eigen::VectorXd* out) {
            const Eigen::Vector3d m = Margin(uncertainty_.Eval(context));
            *out = -options_.gradient_scale * m;  // T = T₀ − s₀ m and its rates
            (*out)[0] += options_.nominal_threshold;
          },
          {DependencyTicket::input(uncertainty_)})),
      margin_(DeclareVectorOutputPort("margin", 3,
                                      [this](const Context& context, Eigen::VectorXd* out) {
                                        *out = Margin(uncertainty_.Eval(context));
                                      },
                                      {DependencyTicket::input(uncertainty_)})) {}

Eigen::Vector3d UncertaintyMargin::Margin(const Eigen::Vector3d& sigma) const {
  const double k = options_.gain;
  const double big_m = options_.max_margin;
  if (!(sigma[0] < std::numeric_limits<double>::infinity())) return {big_m, 0.0, 0.0};
  if (std::isnan(sigma[0]) || !std::isfinite(sigma[1]) || !std::isfinite(sigma[2])) {
    return {big_m, 0.0, 0.0};  // an undefined uncertainty: the whole margin, at rest
  }
  const double tau = std::tanh(k * std::max(sigma[0], 0.0) / big_m);
  const double sech2 = 1.0 - tau * tau;
  const double ks_dot = k * sigma[1];
  return {big_m * tau,  // m = M tanh(k σ / M)
          ks_dot * sech2, k * sigma[2] * sech2 - 2.0 * ks_dot * ks_dot * tau * sech2 / big_m};
}

double UncertaintyMargin::GradientScaleAlong(const ImplicitField& field,
                                             const Eigen::Vector3d& start,
                                             const Eigen::Vector3d& direction) {
  const double norm = direction.norm();
  if (!(norm > 0.0) || !start.allFinite() || !direction.allFinite()) {
    throw std::invalid_argument(
        "UncertaintyMargin::GradientScaleAlong: start and direction "
        "must be finite, direction non-zero");
  }
  const Eigen::Vector3d u = direction / norm;
  double lo = 0.0, hi = 2.0 * field.radius();
  if (!(field.Value(start) < 0.0) || !(field.Value(start + hi * u) > 0.0)) {
    std::ostringstream msg;
    msg << "UncertaintyMargin::GradientScaleAlong: f does not cross its zero set along the ray "
           "from ("
        << start.transpose() << ") towards (" << u.transpose() << "): f = " << field.Value(start)
        << " at the start, " << field.Value(start + hi * u) << " at 2 R";
    throw std::invalid_argument(msg.str());
  }
  while (hi - lo > 1e-9) {
    const double mid = 0.5 * (lo + hi);
    (field.Value(start + mid * u) < 0.0 ? lo : hi) = mid;
  }
  Eigen::Vector3d gradient;
  double f = 0.0;
  field.ValueAndGradient(start + 0.5 * (lo + hi) * u, &f, &gradient);
  return gradient.norm();
}

}  // namespace dac::constraints
