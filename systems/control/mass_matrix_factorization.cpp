#include "dac/systems/control/mass_matrix_factorization.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dac/systems/control/internal/checks.h"

namespace dac::control {

namespace {

using internal::kLwrJoints;

/// Checks that A is symmetric (relative asymmetry <= 1e-9, else throws naming `who`) and
/// factors A = L Lᵀ into `lower` from A's lower triangle, row by row (Cholesky–Banachiewicz);
/// false at a pivot <= 0 or NaN (not SPD); `inverse_diagonal` gets 1 / L_kk. N: n when fixed,
/// else Eigen::Dynamic.
template <int N>
bool CheckAndFactor(const Eigen::Ref<const Eigen::MatrixXd>& a, const char* who,
                    Eigen::MatrixXd& lower, Eigen::VectorXd& inverse_diagonal) {
  const Eigen::Index n = N > 0 ? N : a.rows(), lda = a.outerStride();
  const double* __restrict in = a.data();
  double* __restrict l = lower.data();  // n×n, leading dimension n
  double* __restrict inv = inverse_diagonal.data();
  // max |A| and max |A − Aᵀ| (each pair once: the strict lower triangle against the upper).
  double scale = 0.0, asymmetry = 0.0;
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j) {
#pragma GCC unroll 8
    for (Eigen::Index i = 0; i < n; ++i) scale = std::max(scale, std::abs(in[i + j * lda]));
  }
#pragma GCC unroll 8
  for (Eigen::Index j = 0; j < n; ++j) {
#pragma GCC unroll 8
    for (Eigen::Index i = j + 1; i < n; ++i) {
      asymmetry = std::max(asymmetry, std::abs(in[i + j * lda] - in[j + i * lda]));
    }
  }
  if (asymmetry > 1e-9 * scale) {
    throw std::invalid_argument(
        std::string(who) + ": mass_matrix is not symmetric (max |A - Aᵀ| = " +
        std::to_string(asymmetry) + ", max |A| = " + std::to_string(scale) + ")");
  }
#pragma GCC unroll 8
  for (Eigen::Index i = 0; i < n; ++i) {
#pragma GCC unroll 8
    for (Eigen::Index j = 0; j <= i; ++j) {
      double s = in[i + j * lda];
#pragma GCC unroll 8
      for (Eigen::Index k = 0; k < j; ++k) s -= l[i + k * n] * l[j + k * n];
      if (j < i) {
        l[i + j * n] = s * inv[j];
      } else if (s > 0.0) {
        l[i + i * n] = std::sqrt(s);
        inv[i] = 1.0 / l[i + i * n];
      } else {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

MassMatrixFactorization::MassMatrixFactorization(int num_joints) : n_(num_joints) {
  internal::CheckJoints("MassMatrixFactorization", num_joints);
  lower_.setIdentity(num_joints, num_joints);
  inverse_diagonal_.setOnes(num_joints);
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
  const bool spd = n_ == kLwrJoints
                       ? CheckAndFactor<kLwrJoints>(a, who, lower_, inverse_diagonal_)
                       : CheckAndFactor<Eigen::Dynamic>(a, who, lower_, inverse_diagonal_);
  if (!spd) {
    throw std::invalid_argument(std::string(who) + ": mass_matrix (" + internal::Dims(n_, n_) +
                                ") is not positive definite (Cholesky failed)");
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
