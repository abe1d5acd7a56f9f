#pragma once
/// OperationalSpaceReference — Khatib's operational-space terms of ONE task (§III.C, eq. 12–14,
/// 18), written out directly. Not library code: the reference the tests (TaskHierarchySolver's
/// single-level case) and the control benchmark compare against.
///
///   A q̈ + b + g = Γ                                   eq. (12)
///   Λ  = (J A⁻¹ Jᵀ)⁻¹      (thresholded pseudo-inverse)  eq. (13)
///   J̄  = A⁻¹ Jᵀ Λ,   μ = J̄ᵀ b − Λ J̇q̇,   p = J̄ᵀ g     eq. (13)
///   F  = Λ ẍ_ref + μ + p                               eq. (18)
///   Γ  = Jᵀ F                                          eq. (14)
///
/// Λ is the pseudo-inverse of J A⁻¹ Jᵀ: eigenvalues at or below
/// singular_value_tolerance · trace(J A⁻¹ Jᵀ) count as lost directions (Λ is 0 there), so a
/// singular J gives a finite F that does nothing in the singular directions. rank() says how
/// many directions were kept. Sized once for (n joints, m task DOF); FactorMassMatrix, Update,
/// ComputeForce and ComputeTorque allocate nothing. Bad sizes or call order throw
/// std::invalid_argument.

#include <Eigen/Core>

#include "dac/systems/control/mass_matrix_factorization.h"
#include "dac/systems/control/symmetric_pseudo_inverse.h"

namespace dac::control::test {

class OperationalSpaceReference {
 public:
  static constexpr double kDefaultSingularValueTolerance = 1e-6;

  /// Throws std::invalid_argument if num_joints < 1, task_dimension < 1 or the tolerance is not
  /// finite and >= 0.
  OperationalSpaceReference(int num_joints, int task_dimension,
                            double singular_value_tolerance = kDefaultSingularValueTolerance);

  /// Factors A once per tick (eq. 12). Throws std::invalid_argument if A is not n×n SPD.
  void FactorMassMatrix(const Eigen::Ref<const Eigen::MatrixXd>& mass_matrix);

  /// Computes Λ, J̄, μ, p (eq. 13) for the task Jacobian J (m×n) and bias J̇q̇ (m), with the
  /// Coriolis b (n) and gravity g (n) to compensate (zeros for a term not compensated). Needs
  /// FactorMassMatrix first.
  void Update(const Eigen::Ref<const Eigen::MatrixXd>& jacobian,
              const Eigen::Ref<const Eigen::VectorXd>& bias_acceleration,
              const Eigen::Ref<const Eigen::VectorXd>& coriolis,
              const Eigen::Ref<const Eigen::VectorXd>& gravity);

  /// F = Λ ẍ_ref + μ + p (eq. 18), into force (m). Needs Update first.
  void ComputeForce(const Eigen::Ref<const Eigen::VectorXd>& reference_acceleration,
                    Eigen::Ref<Eigen::VectorXd> force) const;
  /// Γ = Jᵀ F (eq. 14), into torque (n). Needs Update first.
  void ComputeTorque(const Eigen::Ref<const Eigen::VectorXd>& force,
                     Eigen::Ref<Eigen::VectorXd> torque) const;

  int num_joints() const { return n_; }
  int task_dimension() const { return m_; }
  double singular_value_tolerance() const { return tolerance_; }
  /// Directions of the task kept by the pseudo-inverse at the last Update (m when J is regular).
  int rank() const { return rank_; }
  const Eigen::MatrixXd& inertia() const { return lambda_; }                       ///< Λ, m×m
  const Eigen::MatrixXd& dynamically_consistent_inverse() const { return jbar_; }  ///< J̄, n×m
  const Eigen::VectorXd& coriolis_force() const { return mu_; }                    ///< μ, m
  const Eigen::VectorXd& gravity_force() const { return p_; }                      ///< p, m
  const Eigen::MatrixXd& jacobian() const { return jacobian_; }                    ///< J, m×n

 private:
  void CheckUpdated(const char* who) const;

  int n_;
  int m_;
  double tolerance_;
  bool updated_ = false;
  int rank_ = 0;
  MassMatrixFactorization factor_;
  SymmetricPseudoInverse pinv_;
  Eigen::MatrixXd jacobian_;  // J, m×n
  Eigen::MatrixXd b_;         // L⁻¹ Jᵀ, then A⁻¹ Jᵀ, n×m
  Eigen::MatrixXd m_matrix_;  // J A⁻¹ Jᵀ = bᵀ b, m×m
  Eigen::MatrixXd lambda_;    // Λ, m×m
  Eigen::MatrixXd jbar_;      // J̄, n×m
  Eigen::VectorXd mu_;        // μ, m
  Eigen::VectorXd p_;         // p, m
};

}  // namespace dac::control::test
