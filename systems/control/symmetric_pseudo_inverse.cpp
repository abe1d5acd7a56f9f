#include "dac/systems/control/symmetric_pseudo_inverse.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dac::control {

SymmetricPseudoInverse::SymmetricPseudoInverse(int size) : size_(size) {
  if (size < 0) {
    throw std::invalid_argument("SymmetricPseudoInverse: size must be >= 0, got " +
                                std::to_string(size));
  }
  // The solvers are sized by one decomposition of a zero matrix, not by Eigen's sized
  // constructor, which leaves the solver's info() uninitialised (moving or copying this object
  // then reads it: UBSan rejects the load).
  if (size <= kMaxStackSize) {
    small_scaled_.setZero(size, size);
    if (size > 0) small_solver_.compute(small_scaled_, Eigen::ComputeEigenvectors);
  } else {
    large_scaled_.setZero(size, size);
    large_solver_.compute(large_scaled_, Eigen::ComputeEigenvectors);
  }
}

template <typename Solver, typename Matrix>
int SymmetricPseudoInverse::ComputeWith(Solver& solver, Matrix& scaled,
                                        const Eigen::Ref<const Eigen::MatrixXd>& matrix,
                                        double threshold, Eigen::Ref<Eigen::MatrixXd> inverse) {
  solver.compute(matrix, Eigen::ComputeEigenvectors);
  if (solver.info() != Eigen::Success) {
    inverse.setZero();
    return 0;
  }
  const auto& sigma = solver.eigenvalues();
  const auto& v = solver.eigenvectors();
  int rank = 0;
  for (int i = 0; i < size_; ++i) {
    if (sigma(i) > threshold) {
      scaled.col(i) = v.col(i) / sigma(i);
      ++rank;
    } else {
      scaled.col(i).setZero();
    }
  }
  inverse.noalias() = scaled.lazyProduct(v.transpose());  // small: no blocked GEMM
  return rank;
}

int SymmetricPseudoInverse::Compute(const Eigen::Ref<const Eigen::MatrixXd>& matrix,
                                    double threshold, Eigen::Ref<Eigen::MatrixXd> inverse) {
  if (matrix.rows() != size_ || matrix.cols() != size_ || inverse.rows() != size_ ||
      inverse.cols() != size_) {
    throw std::invalid_argument(
        "SymmetricPseudoInverse::Compute: sized for " + std::to_string(size_) + "x" +
        std::to_string(size_) + ", got matrix " + std::to_string(matrix.rows()) + "x" +
        std::to_string(matrix.cols()) + " and output " + std::to_string(inverse.rows()) + "x" +
        std::to_string(inverse.cols()));
  }
  if (!(threshold >= 0.0) || !std::isfinite(threshold)) {
    throw std::invalid_argument(
        "SymmetricPseudoInverse::Compute: threshold must be finite and >= 0, got " +
        std::to_string(threshold));
  }
  if (size_ == 0) return 0;
  if (size_ == 1) {
    // Scalar fast path (the implicit-function task is 1-DOF).
    const double s = matrix(0, 0);
    const bool kept = s > threshold;
    inverse(0, 0) = kept ? 1.0 / s : 0.0;
    return kept ? 1 : 0;
  }
  if (size_ <= kMaxStackSize) {
    return ComputeWith(small_solver_, small_scaled_, matrix, threshold, inverse);
  }
  return ComputeWith(large_solver_, large_scaled_, matrix, threshold, inverse);
}

}  // namespace dac::control
