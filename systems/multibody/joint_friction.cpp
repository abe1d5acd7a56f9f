#include "dac/systems/multibody/joint_friction.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dac::multibody {

namespace {

const Eigen::VectorXd& Checked(const char* argument, const Eigen::VectorXd& x) {
  if (x.size() < 1) {
    throw std::invalid_argument(std::string("JointFriction: argument '") + argument +
                                "' is empty (one entry per joint)");
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (!(std::isfinite(x[i]) && x[i] >= 0.0)) {
      throw std::invalid_argument(std::string("JointFriction: argument '") + argument + "[" +
                                  std::to_string(i) + "]' = " + std::to_string(x[i]) +
                                  " must be finite and >= 0");
    }
  }
  return x;
}

double CheckedScale(double v_s) {
  if (!(std::isfinite(v_s) && v_s > 0.0)) {
    throw std::invalid_argument("JointFriction: argument 'velocity_scale' = " +
                                std::to_string(v_s) + " must be finite and > 0");
  }
  return v_s;
}

int CheckedSize(const Eigen::VectorXd& coulomb, const Eigen::VectorXd& viscous) {
  if (coulomb.size() != viscous.size()) {
    throw std::invalid_argument("JointFriction: argument 'viscous' has " +
                                std::to_string(viscous.size()) + " entries, 'coulomb' has " +
                                std::to_string(coulomb.size()));
  }
  return static_cast<int>(coulomb.size());
}

}  // namespace

JointFriction::JointFriction(const Eigen::VectorXd& coulomb, const Eigen::VectorXd& viscous,
                             double velocity_scale)
    : coulomb_(Checked("coulomb", coulomb)),
      viscous_(Checked("viscous", viscous)),
      velocity_scale_(CheckedScale(velocity_scale)),
      v_(DeclareVectorInputPort("v", CheckedSize(coulomb, viscous))),
      tau_(DeclareVectorOutputPort("torque", CheckedSize(coulomb, viscous),
                                   &JointFriction::CalcTorque,
                                   {systems::DependencyTicket::input(0)})) {}

Eigen::VectorXd JointFriction::CalcFriction(const Eigen::Ref<const Eigen::VectorXd>& v) const {
  if (v.size() != coulomb_.size()) {
    throw std::invalid_argument("JointFriction: velocity has " + std::to_string(v.size()) +
                                " entries, the block has " + std::to_string(coulomb_.size()));
  }
  Eigen::VectorXd tau(v.size());
  Apply(v, tau);
  return tau;
}

void JointFriction::Apply(const Eigen::Ref<const Eigen::VectorXd>& v,
                          Eigen::Ref<Eigen::VectorXd> tau) const {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    tau[i] = -coulomb_[i] * std::tanh(v[i] / velocity_scale_) - viscous_[i] * v[i];
  }
}

void JointFriction::CalcTorque(const systems::Context& context, Eigen::VectorXd* out) const {
  const Eigen::VectorXd& v = EvalVectorInput(context, v_);
  if (v.size() != out->size()) CalcFriction(v);  // throws naming the sizes
  Apply(v, *out);
}

}  // namespace dac::multibody
