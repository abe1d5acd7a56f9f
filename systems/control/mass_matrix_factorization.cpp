#include "dac/systems/control/mass_matrix_factorization.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dac/systems/control/internal/checks.h"

namespace dac::control {

MassMatrixFactorization::MassMatrixFactorization(int num_joints) : n_(num_joints) {
  internal::CheckJoints("MassMatrixFactorization", num_joints);
  lower_.setIdentity(num_joints, num_joints);
}

void MassMatrixFactorization::Factor(const Eigen::Ref<const Eigen::MatrixXd>& a, const char* who) {
  factored_ = false;
  if (a.rows() != n_ || a.cols() != n_) {
    throw std::invalid_argument(std::string(who) + ": mass_matrix must be " +
                                internal::Dims(n_, n_) + ", got " +
                                internal::Dims(a.rows(), a.cols()));
  }
  if (!internal::AllFinite(a)) {  // the per-entry loop only to name the entry
    for (int j = 0; j < n_; ++j) {
      for (int i = 0; i < n_; ++i) {
        if (!std::isfinite(a(i, j))) {
          throw std::invalid_argument(std::string(who) + ": mass_matrix(" + std::to_string(i) +
                                      "," + std::to_string(j) + ") is not finite");
        }
      }
    }
  }
  // max |A| and max |A − Aᵀ| (each pair once: the strict lower triangle against the upper).
  const double scale = a.cwiseAbs().maxCoeff();
  double asymmetry = 0.0;
  for (int j = 0; j < n_; ++j) {
    for (int i = j + 1; i < n_; ++i) asymmetry = std::max(asymmetry, std::abs(a(i, j) - a(j, i)));
  }
  if (asymmetry > 1e-9 * scale) {
    throw std::invalid_argument(
        std::string(who) + ": mass_matrix is not symmetric (max |A - Aᵀ| = " +
        std::to_string(asymmetry) + ", max |A| = " + std::to_string(scale) + ")");
  }
  // A = L Lᵀ from A's lower triangle, row by row; a pivot <= 0 (or NaN) is not SPD.
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = a(i, j);
      for (int k = 0; k < j; ++k) s -= lower_(i, k) * lower_(j, k);
      if (j < i) {
        lower_(i, j) = s / lower_(j, j);
      } else if (s > 0.0) {
        lower_(i, i) = std::sqrt(s);
      } else {
        throw std::invalid_argument(std::string(who) + ": mass_matrix (" + internal::Dims(n_, n_) +
                                    ") is not positive definite (Cholesky failed)");
      }
    }
  }
  factored_ = true;
}

void MassMatrixFactorization::SolveLowerInPlace(Eigen::Ref<Eigen::MatrixXd> x) const {
  lower_.triangularView<Eigen::Lower>().solveInPlace(x);
}

void MassMatrixFactorization::SolveUpperInPlace(Eigen::Ref<Eigen::MatrixXd> x) const {
  lower_.transpose().triangularView<Eigen::Upper>().solveInPlace(x);
}

void MassMatrixFactorization::SolveInPlace(Eigen::Ref<Eigen::VectorXd> x) const {
  lower_.triangularView<Eigen::Lower>().solveInPlace(x);
  lower_.transpose().triangularView<Eigen::Upper>().solveInPlace(x);
}

}  // namespace dac::control
