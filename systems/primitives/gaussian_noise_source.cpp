#include "dac/systems/primitives/gaussian_noise_source.h"

#include <cmath>

#include "dac/systems/framework/state.h"
#include "dac/systems/primitives/argument_checks.h"
#include "dac/systems/primitives/internal/counter_random.h"

namespace dac::systems {

namespace {
const char* const kBlock = "GaussianNoiseSource";

const Eigen::VectorXd& CheckedSigma(const Eigen::VectorXd& sigma, double period, double offset) {
  internal::CheckPositiveSize(kBlock, "sigma.size()", static_cast<int>(sigma.size()));
  internal::CheckFinite(kBlock, "sigma", sigma);
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    if (sigma[i] < 0.0) {
      internal::ThrowArgument(kBlock, "sigma",
                              "has a negative entry sigma(" + std::to_string(i) +
                                  ") = " + internal::FormatNumber(sigma[i]));
    }
  }
  internal::CheckPeriod(kBlock, "period", period);
  internal::CheckOffset(kBlock, "offset", offset);
  return sigma;
}
}  // namespace

GaussianNoiseSource::GaussianNoiseSource(const Eigen::VectorXd& sigma, double period,
                                         std::uint64_t seed, double offset)
    : sigma_(CheckedSigma(sigma, period, offset)),
      period_(period),
      offset_(offset),
      seed_(seed),
      y_(DeclareVectorOutputPort("y", static_cast<int>(sigma.size()),
                                 &GaussianNoiseSource::CalcOutput, {DependencyTicket::xd()})) {
  DeclareDiscreteState(Sample(0));
  DeclarePeriodicDiscreteUpdateEvent(
      period_, offset_, [this](const Context& context, DiscreteValues* next) {
        const auto k =
            static_cast<std::int64_t>(std::llround((context.get_time() - offset_) / period_));
        SampleInto(k, &next->get_mutable_vector(0));  // in place: no allocation per tick
      });
}

Eigen::VectorXd GaussianNoiseSource::Sample(std::int64_t k) const {
  Eigen::VectorXd x(sigma_.size());
  SampleInto(k, &x);
  return x;
}

void GaussianNoiseSource::SampleInto(std::int64_t k, Eigen::VectorXd* x) const {
  for (Eigen::Index i = 0; i < sigma_.size(); ++i) {
    (*x)[i] = sigma_[i] * internal::CounterNormal(seed_, static_cast<std::uint64_t>(i),
                                                  static_cast<std::uint64_t>(k));
  }
}

void GaussianNoiseSource::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  *y = context.get_discrete_state(0);
}

}  // namespace dac::systems
