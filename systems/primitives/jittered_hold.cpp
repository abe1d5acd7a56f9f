#include "dac/systems/primitives/jittered_hold.h"

#include <cmath>

#include "dac/systems/framework/state.h"
#include "dac/systems/primitives/argument_checks.h"
#include "dac/systems/primitives/internal/counter_random.h"

namespace dac::systems {

namespace {
const char* const kBlock = "JitteredHold";
constexpr std::uint64_t kDelayStream = 0x4A49545445520001ull;  // the delays' stream

Eigen::VectorXd Zeros(int size) {
  internal::CheckPositiveSize(kBlock, "size", size);
  return Eigen::VectorXd::Zero(size);
}

int CheckedSize(double period, double offset, double max_delay,
                const Eigen::VectorXd& initial_value) {
  internal::CheckPeriod(kBlock, "period", period);
  internal::CheckOffset(kBlock, "offset", offset);
  if (!(std::isfinite(max_delay) && max_delay >= 0.0 && max_delay < period)) {
    internal::ThrowArgument(kBlock, "max_delay",
                            "= " + internal::FormatNumber(max_delay) +
                                " must be in [0, period = " + internal::FormatNumber(period) + ")");
  }
  internal::CheckPositiveSize(kBlock, "initial_value.size()",
                              static_cast<int>(initial_value.size()));
  internal::CheckFinite(kBlock, "initial_value", initial_value);
  return static_cast<int>(initial_value.size());
}

Eigen::VectorXd InitialState(const Eigen::VectorXd& initial_value) {
  const Eigen::Index n = initial_value.size();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * n + 2);
  x.head(n) = initial_value;
  return x;
}
}  // namespace

JitteredHold::JitteredHold(double period, int size, double max_delay, std::uint64_t seed,
                           double offset)
    : JitteredHold(period, Zeros(size), max_delay, seed, offset) {}

JitteredHold::JitteredHold(double period, const Eigen::VectorXd& initial_value, double max_delay,
                           std::uint64_t seed, double offset)
    : period_(period),
      offset_(offset),
      max_delay_(max_delay),
      seed_(seed),
      size_(CheckedSize(period, offset, max_delay, initial_value)),
      u_(DeclareVectorInputPort("u", size_)),
      y_(DeclareVectorOutputPort("y", size_, &JitteredHold::CalcOutput, {DependencyTicket::xd()})) {
  DeclareDiscreteState(InitialState(initial_value));
  DeclarePeriodicDiscreteUpdateEvent(
      period, offset,
      [this](const Context& context, DiscreteValues* next) { Sample(context, next); });
  const Eigen::Index n = size_;
  DeclareWitnessFunction(
      "release", WitnessDirection::kNegativeThenNonNegative,
      [n](const Context& context) {
        const Eigen::VectorXd& x = context.get_discrete_state(0);
        return x[2 * n + 1] != 0.0 ? context.get_time() - x[2 * n] : -1.0;
      },
      UnrestrictedUpdate([this](const Context& context, State* next) { Release(context, next); }));
}

double JitteredHold::Delay(std::int64_t k) const {
  return max_delay_ * internal::CounterUniform(seed_, kDelayStream, static_cast<std::uint64_t>(k));
}

void JitteredHold::Sample(const Context& context, DiscreteValues* next) const {
  const Eigen::Index n = size_;
  Eigen::VectorXd& x = next->get_mutable_vector(0);
  x = context.get_discrete_state(0);
  // A sample still pending (no continuous state, so no witness): it is released now.
  if (x[2 * n + 1] != 0.0) x.head(n) = x.segment(n, n);
  const double t = context.get_time();
  const auto k = static_cast<std::int64_t>(std::llround((t - offset_) / period_));
  const double delay = Delay(k);
  const Eigen::VectorXd& u = EvalVectorInput(context, u_);
  if (delay < 1e-9 * period_) {
    x.head(n) = u;
    x[2 * n + 1] = 0.0;
  } else {
    x.segment(n, n) = u;
    x[2 * n] = t + delay;
    x[2 * n + 1] = 1.0;
  }
}

void JitteredHold::Release(const Context& context, State* next) const {
  const Eigen::Index n = size_;
  Eigen::VectorXd& x = next->get_mutable_discrete_state(0);
  x = context.get_discrete_state(0);
  x.head(n) = x.segment(n, n);
  x[2 * n + 1] = 0.0;
}

void JitteredHold::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  *y = context.get_discrete_state(0).head(size_);
}

}  // namespace dac::systems
