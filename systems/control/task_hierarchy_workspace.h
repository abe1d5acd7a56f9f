#pragma once
/// TaskHierarchyWorkspace — every buffer TaskHierarchySolver::Solve writes (Pinocchio's "Data"):
/// made once by TaskHierarchySolver::MakeWorkspace for (n joints, task dimensions), then reused
/// each tick without allocating. Also carries the solve's outputs and per-level diagnostics.

#include <vector>

#include <Eigen/Core>

#include "dac/systems/control/mass_matrix_factorization.h"
#include "dac/systems/control/symmetric_pseudo_inverse.h"

namespace dac::control {

/// What one level of the hierarchy achieved at the last Solve.
struct TaskLevelDiagnostics {
  bool active = false;  ///< the task was active (inactive levels are skipped)
  int rank = 0;         ///< directions kept in the null space of the levels above (0..m)
  /// J_k q̈ + J̇_k q̇ with q̈ = A⁻¹(Γ − b̂ − ĝ), the acceleration the controller's model predicts
  /// (b̂, ĝ: the compensated terms, zero when not compensated). Zero for an inactive level.
  Eigen::VectorXd achieved_acceleration;
  /// ‖achieved − ẍ_ref‖ (0 for an inactive level); ~0 for a feasible (full-rank) level.
  double acceleration_error = 0.0;
};

struct TaskHierarchyWorkspace {
  /// Largest n and m the null-space-basis path takes (fixed-capacity storage: no allocation).
  static constexpr int kMaxBasisSize = SymmetricPseudoInverse::kMaxStackSize;
  using BasisMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBasisSize, kMaxBasisSize>;
  using BasisVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBasisSize, 1>;

  /// Scratch of one level (task dimension m). After Solve, acceleration_error and force hold the
  /// level's values on either path, projected_jacobian too if the eigen path solved the level or
  /// TaskHierarchyOptions::projected_jacobians is set; the other members are the reference
  /// (eigendecomposition) path's scratch and hold them only for levels that path solved.
  struct Level {
    Eigen::MatrixXd projected_jacobian;  ///< J_{k|prec} = J_k N_prec(k), m×n
    Eigen::MatrixXd lower_solve;         ///< L⁻¹ J_{k|prec}ᵀ then A⁻¹ J_{k|prec}ᵀ, n×m
    Eigen::MatrixXd scale_solve;         ///< L⁻¹ J_kᵀ (threshold scale), n×m
    Eigen::MatrixXd mobility;            ///< J_{k|prec} A⁻¹ J_{k|prec}ᵀ, m×m
    Eigen::MatrixXd inertia;             ///< Λ_{k|prec}, m×m
    Eigen::MatrixXd consistent_inverse;  ///< J̄_{k|prec} = A⁻¹ J_{k|prec}ᵀ Λ_{k|prec}, n×m
    Eigen::MatrixXd projected_inverse;   ///< N_prec(k) J̄_{k|prec}, n×m
    Eigen::VectorXd acceleration_error;  ///< ẍ_ref − J̇q̇ − J_k q̈_prec, m
    Eigen::VectorXd force;               ///< F_{k|prec}, m
    SymmetricPseudoInverse pseudo_inverse;
  };

  /// Scratch of the null-space-basis path (HierarchyFactorization::kNullSpaceBasis), in the
  /// mass-weighted coordinates of A = L Lᵀ; d is the number of DOF the levels above left.
  struct Basis {
    BasisMatrix basis;          ///< Z, n×d, orthonormal: N_prec = L⁻ᵀ Z Zᵀ Lᵀ
    BasisMatrix lower_basis;    ///< L Z, n×d
    BasisMatrix upper_basis;    ///< L⁻ᵀ Z, n×d (for N_prec)
    BasisMatrix weighted_t;     ///< J̃_kᵀ = L⁻¹ J_kᵀ, n×m
    BasisMatrix reduced_t;      ///< Bᵀ = Zᵀ J̃_kᵀ, d×m
    BasisMatrix qr;             ///< Householder QR of Bᵀ (m <= d) or of B (m > d)
    BasisMatrix r_inverse;      ///< R⁻¹, r×r, r = min(m, d)
    BasisVector tau;            ///< the QR's reflector coefficients
    BasisVector reduced_force;  ///< Bᵀ F_{k|prec}, d
    BasisVector step;           ///< Z Bᵀ F_{k|prec}, then L⁻ᵀ Z Bᵀ F_{k|prec} (its q̈), n
    BasisVector lower_step;     ///< L Z Bᵀ F_{k|prec} = J_{k|prec}ᵀ F_{k|prec} (its Γ), n
    BasisVector y, t, w;        ///< R⁻ᵀ e, R⁻ᵀ Bᵀ e, ... (r); w: n
  };

  MassMatrixFactorization factor{1};
  Eigen::MatrixXd null_space;  ///< N_prec(k), n×n; after Solve: N of all active levels
  Eigen::VectorXd torque;      ///< Γ (output), n
  Eigen::VectorXd joint_acceleration;  ///< q̈ = A⁻¹(Γ − b̂ − ĝ) predicted by the model (output), n
  std::vector<Level> levels;
  Basis basis;
  std::vector<TaskLevelDiagnostics> diagnostics;  ///< one per level, in priority order (output)
};

}  // namespace dac::control
