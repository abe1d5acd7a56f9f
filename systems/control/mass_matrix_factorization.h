#pragma once
/// MassMatrixFactorization — A(q) of eq. (12) factored once per tick, A = L Lᵀ (Cholesky), and
/// the solves the operational-space terms need (A⁻¹ X, L⁻¹ X). Sized once for n joints; Factor
/// and the solves allocate nothing. The factor is a coefficient loop (Cholesky–Banachiewicz) into
/// an n×n matrix: at n ≈ 7 Eigen's LLT spends more on its set-up (the copy, the L1 norm it keeps
/// for rcond) than on the factorisation. Its loops are also compiled for n = 7 (the LWR 4+), and
/// it keeps 1 / L_kk, which substitutions multiply by instead of dividing.

#include <Eigen/Core>

namespace dac::control {

class MassMatrixFactorization {
 public:
  /// Prepares for n×n mass matrices. Throws std::invalid_argument if n < 1.
  explicit MassMatrixFactorization(int num_joints);

  /// Factors A. Throws std::invalid_argument naming `who` if A is not n×n, has a non-finite entry,
  /// is not symmetric (relative asymmetry > 1e-9) or is not positive definite.
  void Factor(const Eigen::Ref<const Eigen::MatrixXd>& mass_matrix, const char* who);

  /// X ← L⁻¹ X (X has n rows).
  void SolveLowerInPlace(Eigen::Ref<Eigen::MatrixXd> x) const;
  /// X ← L⁻ᵀ X.
  void SolveUpperInPlace(Eigen::Ref<Eigen::MatrixXd> x) const;
  /// x ← A⁻¹ x.
  void SolveInPlace(Eigen::Ref<Eigen::VectorXd> x) const;

  int num_joints() const { return n_; }
  bool factored() const { return factored_; }
  /// L (n×n): the factor in the lower triangle, zeros above.
  const Eigen::MatrixXd& lower() const { return lower_; }
  /// 1 / L_kk (n): what substitutions multiply by.
  const Eigen::VectorXd& inverse_diagonal() const { return inverse_diagonal_; }

 private:
  int n_;
  bool factored_ = false;
  Eigen::MatrixXd lower_;
  Eigen::VectorXd inverse_diagonal_;
};

}  // namespace dac::control
