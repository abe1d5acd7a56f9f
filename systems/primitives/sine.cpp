#include "dac/systems/primitives/sine.h"

#include <cmath>

#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
const char* const kBlock = "Sine";

Eigen::VectorXd Constant(double value, int size) {
  internal::CheckPositiveSize(kBlock, "size", size);
  return Eigen::VectorXd::Constant(size, value);
}
}  // namespace

Sine::Sine(double amplitude, double frequency, double phase, int size, double bias)
    : Sine(Constant(amplitude, size), Constant(frequency, size), Constant(phase, size),
           Constant(bias, size)) {}

Sine::Sine(const Eigen::VectorXd& amplitudes, const Eigen::VectorXd& frequencies,
           const Eigen::VectorXd& phases, const Eigen::VectorXd& biases)
    : amplitudes_(amplitudes),
      frequencies_(frequencies),
      phases_(phases),
      biases_(biases.size() == 0 ? Eigen::VectorXd::Zero(amplitudes.size()) : biases),
      y_(DeclareVectorOutputPort("y", ValidatedSize(), &Sine::CalcValue,
                                 {DependencyTicket::time()})),
      ydot_(DeclareVectorOutputPort("ydot", size(), &Sine::CalcFirstDerivative,
                                    {DependencyTicket::time()})),
      yddot_(DeclareVectorOutputPort("yddot", size(), &Sine::CalcSecondDerivative,
                                     {DependencyTicket::time()})) {}

// Checks the coefficients (run before the first port is declared); returns n.
int Sine::ValidatedSize() const {
  const Eigen::Index n = amplitudes_.size();
  internal::CheckPositiveSize(kBlock, "amplitudes.size()", static_cast<int>(n));
  internal::CheckSize(kBlock, "frequencies", frequencies_.size(), n, "'amplitudes'");
  internal::CheckSize(kBlock, "phases", phases_.size(), n, "'amplitudes'");
  internal::CheckSize(kBlock, "biases", biases_.size(), n, "'amplitudes'");
  internal::CheckFinite(kBlock, "amplitudes", amplitudes_);
  internal::CheckFinite(kBlock, "frequencies", frequencies_);
  internal::CheckFinite(kBlock, "phases", phases_);
  internal::CheckFinite(kBlock, "biases", biases_);
  return static_cast<int>(n);
}

void Sine::CalcValue(const Context& context, Eigen::VectorXd* y) const {
  const double t = context.get_time();
  for (Eigen::Index i = 0; i < y->size(); ++i) {
    (*y)[i] = amplitudes_[i] * std::sin(frequencies_[i] * t + phases_[i]) + biases_[i];
  }
}

void Sine::CalcFirstDerivative(const Context& context, Eigen::VectorXd* ydot) const {
  const double t = context.get_time();
  for (Eigen::Index i = 0; i < ydot->size(); ++i) {
    const double w = frequencies_[i];
    (*ydot)[i] = amplitudes_[i] * w * std::cos(w * t + phases_[i]);
  }
}

void Sine::CalcSecondDerivative(const Context& context, Eigen::VectorXd* yddot) const {
  const double t = context.get_time();
  for (Eigen::Index i = 0; i < yddot->size(); ++i) {
    const double w = frequencies_[i];
    (*yddot)[i] = -amplitudes_[i] * w * w * std::sin(w * t + phases_[i]);
  }
}

}  // namespace dac::systems
