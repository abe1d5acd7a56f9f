#pragma once
/// TaskHierarchySolver — prioritised operational-space control, Sentis' recursive null space,
/// dynamically consistent (§III.C, eq. 19–20; levels built with eq. 13).
///
///   inputs:  RobotDynamics (A, b, g), TaskSpec list {J_k, J̇_k q̇, ẍ_ref,k, active} in priority
///   order output:  Γ (n), predicted q̈, per-level diagnostics (in TaskHierarchyWorkspace)
///
///   N_prec(1) = I
///   J_{k|prec}   = J_k N_prec(k)                                      eq. (19)
///   Λ_{k|prec}   = (J_{k|prec} A⁻¹ J_{k|prec}ᵀ)⁺   (thresholded)
///   J̄_{k|prec}   = A⁻¹ J_{k|prec}ᵀ Λ_{k|prec}
///   F_{k|prec}   = Λ_{k|prec} (ẍ_ref,k − J̇_k q̇ − J_k A⁻¹(Γ_prec(k) − b̂ − ĝ))
///   Γ_prec(k+1)  = Γ_prec(k) + J_{k|prec}ᵀ F_{k|prec}                  eq. (19)
///   N_prec(k+1)  = N_prec(k) (I − J̄_{k|prec} J_{k|prec})
///
/// The force of each level compensates the accelerations the higher levels' torques produce in
/// it, so with q̈ = A⁻¹(Γ − b̂ − ĝ) every feasible level gets exactly J_k q̈ + J̇_k q̇ = ẍ_ref,k,
/// and a lower level never changes a higher level's acceleration (J_i N_prec(k) = 0, i < k).
/// For a single task in CompensationSpace::kTaskSpace this is exactly eq. (18) with (14).
///
/// Compensation. b̂ = b if compensate_coriolis else 0 (the LWR run does not compensate Coriolis),
/// ĝ = g if compensate_gravity else 0. kJointSpace (default): Γ_prec(1) = b̂ + ĝ, i.e. the full
/// joint-space terms are added once, so directions no task controls are also held against
/// gravity; kTaskSpace: Γ_prec(1) = 0 and each level carries its own μ, p as in eq. (13)/(18).
/// The two differ only by a torque in the null space of all active levels; when the levels span
/// all n DOF (eq. 20 with a posture task) they give the same Γ.
///
/// Running out of DOF. Eigenvalues of J_{k|prec} A⁻¹ J_{k|prec}ᵀ at or below
/// singular_value_tolerance · trace(J_k A⁻¹ J_kᵀ) (the task's own, unprojected mobility) are
/// dropped: such a level stays finite, contributes nothing in the lost directions, and its rank
/// is reported. Inactive tasks are skipped (rank 0, no force, N unchanged).
///
/// Factorisation (TaskHierarchyOptions::factorization). kEigen, the reference: every level's
/// Λ_{k|prec} is the thresholded inverse of J_{k|prec} A⁻¹ J_{k|prec}ᵀ by a symmetric
/// eigendecomposition (SymmetricPseudoInverse), and N_prec is carried as an n×n matrix.
/// kNullSpaceBasis (default), the same quantities without an eigendecomposition while the levels
/// keep their rank. In the mass-weighted coordinates of A = L Lᵀ (J̃ = J L⁻ᵀ, so that
/// J A⁻¹ Jᵀ = J̃ J̃ᵀ), N_prec(k) = L⁻ᵀ Z Zᵀ Lᵀ with Z (n×d) an orthonormal basis of the d DOF the
/// levels above left; for level k, with B = J̃_k Z (m×d, the task in what is left):
///
///   J_{k|prec} A⁻¹ J_{k|prec}ᵀ = B Bᵀ,   J_{k|prec} = B (L Z)ᵀ                eq. (19)
///   m <= d: Bᵀ = Q [R; 0] (Householder QR), Λ_{k|prec} = (Rᵀ R)⁻¹,                eq. (13)
///           J_{k|prec}ᵀ F = L Z Bᵀ F,  Z ← Z Q[:, m:d]  (N_prec(k+1), eq. 19)
///   m >  d: B = Q [R; 0], Λ_{k|prec} e = B (Rᵀ R)⁻² Bᵀ e, Bᵀ Λ e = (Rᵀ R)⁻¹ Bᵀ e,  Z ← ∅
///
/// (the posture level of eq. 20/21, J = I, is the second case: it takes the d DOF that are left;
/// its B = L⁻ᵀ Z is a back substitution). J_{k|prec} itself is only formed on request
/// (TaskHierarchyOptions::projected_jacobians): Γ, q̈ and N_prec do not need it. The rank check: 1 /
/// ‖R⁻¹‖²_F <= λ_min(Rᵀ R), so a level whose bound is above the threshold keeps all its min(m, d)
/// directions, as the eigendecomposition would. A level whose bound is not (near rank loss, or a
/// level with nothing left to act on) and every level below it are solved by the reference path
/// from N_prec(k) = L⁻ᵀ Z Zᵀ Lᵀ, so the thresholding is the reference's own. Used for n and every m
/// up to TaskHierarchyWorkspace::kMaxBasisSize (16), else kEigen. Both give the same Γ to rounding
/// (tests: the reference comparison properties, 1e-9).
///
/// Cost and memory: Solve allocates nothing once MakeWorkspace has sized the workspace;
/// O(Σ_k (n² m_k + m_k³)) per tick either way; on the LWR's eq. (20) hierarchy (n = 7; 1, 2, 7)
/// the null-space path is ~6x fewer instructions than the eigen path (~12k against ~75k,
/// callgrind) and 4.6x faster (BM_HierarchySolve/lwr against BM_HierarchySolveEigen/lwr). Its
/// kernels are compiled for n = 7 and for the sizes 1–7 a level's rank takes, besides any size at
/// run time: loops of known length, unrolled; the substitutions multiply by L's 1 / L_kk.

#include <array>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "dac/systems/control/task_hierarchy_workspace.h"
#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/option_fields.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

enum class CompensationSpace {
  kJointSpace,  ///< add b̂ + ĝ in joint space before the first level
  kTaskSpace,   ///< each level compensates b̂, ĝ in its own space only (eq. 13, 18)
};

enum class HierarchyFactorization {
  kNullSpaceBasis,  ///< QR of each level in a basis of what is left; eigen only near rank loss
  kEigen,           ///< the reference: a symmetric eigendecomposition per level, every tick
};

inline constexpr std::array<std::pair<CompensationSpace, std::string_view>, 2>
    kCompensationSpaceNames{
        {{CompensationSpace::kJointSpace, "joint"}, {CompensationSpace::kTaskSpace, "task"}}};
inline constexpr std::array<std::pair<HierarchyFactorization, std::string_view>, 2>
    kHierarchyFactorizationNames{{{HierarchyFactorization::kNullSpaceBasis, "null_space_basis"},
                                  {HierarchyFactorization::kEigen, "eigen"}}};

struct TaskHierarchyOptions {
  bool compensate_gravity = true;
  bool compensate_coriolis = true;  ///< false reproduces the LWR run (§IV.B)
  CompensationSpace compensation_space = CompensationSpace::kJointSpace;
  double singular_value_tolerance = 1e-6;  ///< relative to trace(J_k A⁻¹ J_kᵀ)
  HierarchyFactorization factorization = HierarchyFactorization::kNullSpaceBasis;
  /// Also fill TaskHierarchyWorkspace::Level::projected_jacobian (J_{k|prec}) on the null-space
  /// path, a diagnostic no output needs (n² d_k + m_k n d_k more per level); the eigen path always
  /// fills it.
  bool projected_jacobians = false;
};

/// The fields of TaskHierarchyOptions and their ranges (systems/framework/option_fields.h).
template <class V>
void VisitFields(V& v, TaskHierarchyOptions& h) {
  v.Boolean("compensate_gravity", h.compensate_gravity);
  v.Boolean("compensate_coriolis", h.compensate_coriolis);
  v.Choice("compensation_space", h.compensation_space, kCompensationSpaceNames);
  v.Number("singular_value_tolerance", h.singular_value_tolerance, systems::Limits::NonNegative());
  v.Choice("factorization", h.factorization, kHierarchyFactorizationNames);
  v.Boolean("projected_jacobians", h.projected_jacobians);
}

class TaskHierarchySolver {
 public:
  /// A hierarchy for an n-joint robot whose levels have the given dimensions, in priority order.
  /// Throws std::invalid_argument if num_joints < 1, the list is empty, a dimension is < 1 or the
  /// tolerance is not finite and >= 0.
  TaskHierarchySolver(int num_joints, std::vector<int> task_dimensions,
                      TaskHierarchyOptions options = {});

  /// A workspace sized for this hierarchy; make one per thread / per Context.
  TaskHierarchyWorkspace MakeWorkspace() const;

  /// Computes Γ into workspace->torque (and q̈, diagnostics). tasks[k] is level k; its size must
  /// match task_dimensions()[k] and num_joints(). Throws std::invalid_argument naming the level
  /// and task on a size mismatch, a non-finite entry in an active task or in the dynamics, or a
  /// mass matrix that is not SPD; the workspace outputs are then unspecified.
  void Solve(const multibody::RobotDynamics& dynamics, std::span<const TaskSpec> tasks,
             TaskHierarchyWorkspace* workspace) const;
  /// Same, for tasks that live in separate places (e.g. one input port each). No null entries.
  void Solve(const multibody::RobotDynamics& dynamics, std::span<const TaskSpec* const> tasks,
             TaskHierarchyWorkspace* workspace) const;

  int num_joints() const { return n_; }
  int num_levels() const { return static_cast<int>(dims_.size()); }
  const std::vector<int>& task_dimensions() const { return dims_; }
  const TaskHierarchyOptions& options() const { return options_; }

 private:
  template <typename TaskAt>
  void SolveImpl(const multibody::RobotDynamics& dynamics, int num_tasks, TaskAt task_at,
                 TaskHierarchyWorkspace* workspace) const;
  /// The levels by the null-space basis, from level 0 on; returns the first level it did not
  /// solve (num_tasks when all) with workspace->null_space = N_prec of that level. N: the joint
  /// count when fixed at compile time (= n), else Eigen::Dynamic.
  template <int N, typename TaskAt>
  int BasisLevels(int num_tasks, TaskAt task_at, TaskHierarchyWorkspace* workspace,
                  bool* null_space_is_identity) const;
  /// The levels by the eigendecomposition (the reference), from level `first` on.
  template <typename TaskAt>
  void EigenLevels(int first, int num_tasks, TaskAt task_at, TaskHierarchyWorkspace* workspace,
                   bool null_space_is_identity) const;
  void CheckWorkspace(const TaskHierarchyWorkspace* workspace) const;
  void CheckDynamics(const multibody::RobotDynamics& dynamics) const;
  void CheckTask(int level, const TaskSpec& task) const;

  int n_;
  std::vector<int> dims_;
  TaskHierarchyOptions options_;
  bool uses_basis_ = false;  ///< kNullSpaceBasis and n, every m <= kMaxBasisSize
};

}  // namespace dac::control
