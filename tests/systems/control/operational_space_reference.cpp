#include "operational_space_reference.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dac::control::test {

namespace {

constexpr const char* kWho = "OperationalSpaceReference";

std::string Dims(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

int Checked(const char* name, int value) {
  if (value < 1) {
    throw std::invalid_argument(std::string(kWho) + ": " + name + " must be >= 1, got " +
                                std::to_string(value));
  }
  return value;
}

double CheckedTolerance(double tolerance) {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    throw std::invalid_argument(std::string(kWho) +
                                ": singular_value_tolerance must be finite and >= 0, got " +
                                std::to_string(tolerance));
  }
  return tolerance;
}

}  // namespace

OperationalSpaceReference::OperationalSpaceReference(int num_joints, int task_dimension,
                                                     double singular_value_tolerance)
    : n_(Checked("num_joints", num_joints)),
      m_(Checked("task_dimension", task_dimension)),
      tolerance_(CheckedTolerance(singular_value_tolerance)),
      factor_(num_joints),
      pinv_(task_dimension) {
  jacobian_.setZero(m_, n_);
  b_.setZero(n_, m_);
  m_matrix_.setZero(m_, m_);
  lambda_.setZero(m_, m_);
  jbar_.setZero(n_, m_);
  mu_.setZero(m_);
  p_.setZero(m_);
}

void OperationalSpaceReference::FactorMassMatrix(
    const Eigen::Ref<const Eigen::MatrixXd>& mass_matrix) {
  updated_ = false;
  factor_.Factor(mass_matrix, "OperationalSpaceReference::FactorMassMatrix");
}

void OperationalSpaceReference::Update(const Eigen::Ref<const Eigen::MatrixXd>& jacobian,
                                       const Eigen::Ref<const Eigen::VectorXd>& bias_acceleration,
                                       const Eigen::Ref<const Eigen::VectorXd>& coriolis,
                                       const Eigen::Ref<const Eigen::VectorXd>& gravity) {
  constexpr const char* who = "OperationalSpaceReference::Update";
  updated_ = false;
  if (!factor_.factored()) {
    throw std::invalid_argument(std::string(who) + ": call FactorMassMatrix first");
  }
  if (jacobian.rows() != m_ || jacobian.cols() != n_ || bias_acceleration.size() != m_ ||
      coriolis.size() != n_ || gravity.size() != n_) {
    throw std::invalid_argument(
        std::string(who) + ": sized for m=" + std::to_string(m_) + ", n=" + std::to_string(n_) +
        "; got jacobian " + Dims(jacobian.rows(), jacobian.cols()) + ", bias_acceleration " +
        std::to_string(bias_acceleration.size()) + ", coriolis " + std::to_string(coriolis.size()) +
        ", gravity " + std::to_string(gravity.size()));
  }
  jacobian_ = jacobian;
  b_ = jacobian.transpose();
  factor_.SolveLowerInPlace(b_);              // L⁻¹ Jᵀ
  m_matrix_.noalias() = b_.transpose() * b_;  // J A⁻¹ Jᵀ, PSD by construction
  const double threshold = tolerance_ * m_matrix_.trace();
  rank_ = pinv_.Compute(m_matrix_, threshold, lambda_);  // Λ, eq. (13)
  factor_.SolveUpperInPlace(b_);                         // A⁻¹ Jᵀ
  jbar_.noalias() = b_ * lambda_;                        // J̄ = A⁻¹ Jᵀ Λ, eq. (13)
  mu_.noalias() = jbar_.transpose() * coriolis;          // μ = J̄ᵀ b − Λ J̇q̇, eq. (13)
  mu_.noalias() -= lambda_ * bias_acceleration;
  p_.noalias() = jbar_.transpose() * gravity;  // p = J̄ᵀ g, eq. (13)
  updated_ = true;
}

void OperationalSpaceReference::CheckUpdated(const char* who) const {
  if (!updated_) throw std::invalid_argument(std::string(who) + ": call Update first");
}

void OperationalSpaceReference::ComputeForce(
    const Eigen::Ref<const Eigen::VectorXd>& reference_acceleration,
    Eigen::Ref<Eigen::VectorXd> force) const {
  constexpr const char* who = "OperationalSpaceReference::ComputeForce";
  CheckUpdated(who);
  if (reference_acceleration.size() != m_ || force.size() != m_) {
    throw std::invalid_argument(
        std::string(who) + ": reference_acceleration and force must have size " +
        std::to_string(m_) + ", got " + std::to_string(reference_acceleration.size()) + " and " +
        std::to_string(force.size()));
  }
  force.noalias() = lambda_ * reference_acceleration;  // eq. (18)
  force += mu_ + p_;
}

void OperationalSpaceReference::ComputeTorque(const Eigen::Ref<const Eigen::VectorXd>& force,
                                              Eigen::Ref<Eigen::VectorXd> torque) const {
  constexpr const char* who = "OperationalSpaceReference::ComputeTorque";
  CheckUpdated(who);
  if (force.size() != m_ || torque.size() != n_) {
    throw std::invalid_argument(std::string(who) + ": force must have size " + std::to_string(m_) +
                                " and torque size " + std::to_string(n_) + ", got " +
                                std::to_string(force.size()) + " and " +
                                std::to_string(torque.size()));
  }
  torque.noalias() = jacobian_.transpose() * force;  // eq. (14)
}

}  // namespace dac::control::test
