#include "dac/systems/primitives/gain.h"

#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
const char* const kBlock = "Gain";

Eigen::MatrixXd ScalarGain(double k, int size) {
  internal::CheckPositiveSize(kBlock, "size", size);
  internal::CheckFinite(kBlock, "k", Eigen::Matrix<double, 1, 1>::Constant(k));
  return k * Eigen::MatrixXd::Identity(size, size);
}

const Eigen::MatrixXd& Checked(const Eigen::MatrixXd& K) {
  internal::CheckPositiveSize(kBlock, "K.rows()", static_cast<int>(K.rows()));
  internal::CheckPositiveSize(kBlock, "K.cols()", static_cast<int>(K.cols()));
  internal::CheckFinite(kBlock, "K", K);
  return K;
}
}  // namespace

Gain::Gain(double k, int size) : Gain(ScalarGain(k, size)) {}

Gain::Gain(const Eigen::MatrixXd& K)
    : K_(Checked(K)),
      u_(DeclareVectorInputPort("u", static_cast<int>(K_.cols()))),
      y_(DeclareVectorOutputPort("y", static_cast<int>(K_.rows()), &Gain::CalcOutput,
                                 {DependencyTicket::input(u_)})) {}

void Gain::CalcOutput(const Context& context, Eigen::VectorXd* y) const {
  y->noalias() = K_ * EvalVectorInput(context, u_);
}

}  // namespace dac::systems
