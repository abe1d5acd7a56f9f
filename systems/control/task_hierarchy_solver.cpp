#include "dac/systems/control/task_hierarchy_solver.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "dac/systems/control/internal/checks.h"

namespace dac::control {

namespace {

constexpr const char* kSolve = "TaskHierarchySolver::Solve";
using internal::kLwrJoints;

using internal::AllFinite;

std::string LevelName(int level, const TaskSpec& task) {
  return "level " + std::to_string(level) + " (task '" + task.name + "')";
}

// ---- small dense kernels of the null-space-basis path --------------------------------------
// Loops on column-major storage: at the hierarchy's sizes (n ≈ 7) Eigen's blocked triangular
// solves, GEMV and coefficient-based products of dynamic blocks cost more in set-up and index
// arithmetic than in arithmetic (callgrind, LWR eq. 20 solve). Each takes Eigen matrices or
// vectors already sized (the fixed-capacity Basis buffers, the LLT's factor).

// The joint count n is a template parameter N of the kernels and of BasisLevels: N = 7 (the LWR
// 4+'s joints, SolveImpl picks it when n = 7) gives loops of known length, which the compiler
// unrolls and vectorises; N = Eigen::Dynamic takes n at run time. The operations and their order
// are the same either way (no reassociation: the same bits).

/// n: N when it is fixed at compile time, else the run-time `n`.
template <int N>
constexpr Eigen::Index Fixed(Eigen::Index n) {
  if constexpr (N > 0) {
    return N;
  } else {
    return n;
  }
}

// Loops over n: unrolled (fully when n is fixed; the unroll does not reorder the operations).
#define DAC_UNROLL_N _Pragma("GCC unroll 8")

/// A column-major view: data, leading dimension, rows, columns.
struct View {
  double* data;
  Eigen::Index ld, rows, cols;
  double& operator()(Eigen::Index i, Eigen::Index j) const { return data[i + j * ld]; }
};
struct ConstView {
  const double* data;
  Eigen::Index ld, rows, cols;
  double operator()(Eigen::Index i, Eigen::Index j) const { return data[i + j * ld]; }
};
template <typename M>
View Of(M& m) {
  return {m.data(), m.outerStride(), m.rows(), m.cols()};
}
template <typename M>
ConstView OfConst(const M& m) {
  return {m.data(), m.outerStride(), m.rows(), m.cols()};
}

// The substitutions multiply by 1 / L_kk (the factor's inverse_diagonal) rather than divide:
// the reciprocals are off the chain of dependent operations a column's solve is.

/// X ← L⁻¹ X (forward substitution), L the lower triangle (n×n), `inv` its 1 / L_kk, X n×c.
template <int N>
void ForwardSubstitute(ConstView l, const double* __restrict inv, View x) {
  const Eigen::Index n = Fixed<N>(l.rows);
  for (Eigen::Index j = 0; j < x.cols; ++j) {
    double* __restrict xj = x.data + j * x.ld;
    DAC_UNROLL_N
    for (Eigen::Index k = 0; k < n; ++k) {
      const double* __restrict lk = l.data + k * l.ld;
      if (xj[k] == 0.0) continue;  // e.g. the leading zeros of a column of J = I
      const double xk = xj[k] *= inv[k];
      DAC_UNROLL_N
      for (Eigen::Index i = k + 1; i < n; ++i) xj[i] -= lk[i] * xk;
    }
  }
}

/// X ← L⁻ᵀ X (back substitution with Lᵀ), `inv` L's 1 / L_kk, X n×c.
template <int N>
void BackSubstituteTransposed(ConstView l, const double* __restrict inv, View x) {
  const Eigen::Index n = Fixed<N>(l.rows);
  for (Eigen::Index j = 0; j < x.cols; ++j) {
    double* __restrict xj = x.data + j * x.ld;
    DAC_UNROLL_N
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      const double* __restrict li = l.data + i * l.ld;
      double s = xj[i];
      DAC_UNROLL_N
      for (Eigen::Index k = i + 1; k < n; ++k) s -= li[k] * xj[k];
      xj[i] = s * inv[i];
    }
  }
}

/// Y = L X, X n×c, Y n×c (not X's storage).
template <int N>
void MultiplyLower(ConstView l, ConstView x, View y) {
  const Eigen::Index n = Fixed<N>(l.rows);
  for (Eigen::Index j = 0; j < x.cols; ++j) {
    const double* __restrict xj = x.data + j * x.ld;
    double* __restrict yj = y.data + j * y.ld;
    DAC_UNROLL_N
    for (Eigen::Index i = 0; i < n; ++i) yj[i] = 0.0;
    DAC_UNROLL_N
    for (Eigen::Index k = 0; k < n; ++k) {
      const double* __restrict lk = l.data + k * l.ld;
      const double xk = xj[k];
      if (xk == 0.0) continue;
      DAC_UNROLL_N
      for (Eigen::Index i = k; i < n; ++i) yj[i] += lk[i] * xk;
    }
  }
}

/// C = Aᵀ B (A r×p, B r×q, C p×q); R: r when fixed.
template <int R = Eigen::Dynamic>
void MultiplyTN(ConstView a, ConstView b, View c) {
  const Eigen::Index r = Fixed<R>(a.rows);
  for (Eigen::Index j = 0; j < b.cols; ++j) {
    const double* __restrict bj = b.data + j * b.ld;
    for (Eigen::Index i = 0; i < a.cols; ++i) {
      const double* __restrict ai = a.data + i * a.ld;
      double s = 0.0;
      DAC_UNROLL_N
      for (Eigen::Index k = 0; k < r; ++k) s += ai[k] * bj[k];
      c(i, j) = s;
    }
  }
}

/// C = sign · A B + (accumulate ? C : 0) (A p×r, B r×q, C p×q, not A's or B's storage); P, R:
/// p and r when fixed.
template <int P = Eigen::Dynamic, int R = Eigen::Dynamic>
void MultiplyNN(ConstView a, ConstView b, View c, double sign = 1.0, bool accumulate = false) {
  const Eigen::Index p = Fixed<P>(a.rows), r = Fixed<R>(a.cols);
  for (Eigen::Index j = 0; j < b.cols; ++j) {
    double* __restrict cj = c.data + j * c.ld;
    if (!accumulate) {
      DAC_UNROLL_N
      for (Eigen::Index i = 0; i < p; ++i) cj[i] = 0.0;
    }
    DAC_UNROLL_N
    for (Eigen::Index k = 0; k < r; ++k) {
      const double* __restrict ak = a.data + k * a.ld;
      const double bkj = sign * b(k, j);
      DAC_UNROLL_N
      for (Eigen::Index i = 0; i < p; ++i) cj[i] += ak[i] * bkj;
    }
  }
}

/// C = Aᵀ Bᵀ (A r×p, B q×r, C p×q).
void MultiplyTT(ConstView a, ConstView b, View c) {
  for (Eigen::Index j = 0; j < b.rows; ++j) {
    for (Eigen::Index i = 0; i < a.cols; ++i) {
      const double* __restrict ai = a.data + i * a.ld;
      double s = 0.0;
      for (Eigen::Index k = 0; k < a.rows; ++k) s += ai[k] * b(j, k);
      c(i, j) = s;
    }
  }
}

/// Householder QR in place (LAPACK's geqr2, Eigen's convention): a (p×q, p >= q) becomes R in its
/// upper triangle and the reflectors H_k = I − τ_k v_k v_kᵀ below it, v_k = (0…0, 1, a(k+1:p, k)),
/// so that a = H_0 ⋯ H_{q−1} [R; 0]. P: p when fixed.
template <int P = Eigen::Dynamic>
void HouseholderQrInPlace(View a, double* tau) {
  const Eigen::Index p = Fixed<P>(a.rows);
  for (Eigen::Index k = 0; k < a.cols; ++k) {
    double* __restrict ak = a.data + k * a.ld;
    double tail = 0.0;
    DAC_UNROLL_N
    for (Eigen::Index i = k + 1; i < p; ++i) tail += ak[i] * ak[i];
    const double alpha = ak[k];
    if (tail == 0.0) {  // already upper triangular in this column
      tau[k] = 0.0;
      continue;
    }
    const double norm = std::sqrt(alpha * alpha + tail);
    const double beta = alpha >= 0.0 ? -norm : norm;
    tau[k] = (beta - alpha) / beta;
    const double scale = 1.0 / (alpha - beta);
    DAC_UNROLL_N
    for (Eigen::Index i = k + 1; i < p; ++i) ak[i] *= scale;
    ak[k] = beta;
    for (Eigen::Index j = k + 1; j < a.cols; ++j) {  // a(k:p, j) ← H_k a(k:p, j)
      double* __restrict aj = a.data + j * a.ld;
      double w = aj[k];
      DAC_UNROLL_N
      for (Eigen::Index i = k + 1; i < p; ++i) w += ak[i] * aj[i];
      w *= tau[k];
      aj[k] -= w;
      DAC_UNROLL_N
      for (Eigen::Index i = k + 1; i < p; ++i) aj[i] -= ak[i] * w;
    }
  }
}

/// R⁻¹ into r_inverse (r×r) for R the upper triangle of a's leading r×r block; false if a
/// diagonal entry of R is zero or not finite. R: r when fixed.
template <int R = Eigen::Dynamic>
bool InvertUpper(ConstView a, Eigen::Index r_runtime, View r_inverse) {
  const Eigen::Index r = Fixed<R>(r_runtime);
  DAC_UNROLL_N
  for (Eigen::Index i = 0; i < r; ++i) {
    if (!(std::abs(a(i, i)) > 0.0) || !std::isfinite(a(i, i))) return false;
  }
  DAC_UNROLL_N
  for (Eigen::Index j = 0; j < r; ++j) {  // column j: R x = e_j
    DAC_UNROLL_N
    for (Eigen::Index i = j + 1; i < r; ++i) r_inverse(i, j) = 0.0;
    r_inverse(j, j) = 1.0 / a(j, j);
    DAC_UNROLL_N
    for (Eigen::Index i = j - 1; i >= 0; --i) {
      double s = 0.0;
      for (Eigen::Index k = i + 1; k <= j; ++k) s += a(i, k) * r_inverse(k, j);
      r_inverse(i, j) = -s / a(i, i);
    }
  }
  return true;
}

/// z = Q[:, q:p] = H_0 ⋯ H_{q−1} [0; I] (p×(p−q)), the reflectors of HouseholderQrInPlace (qr
/// p×q): what ApplyReflectorsOnTheRight gives from Z = I, without the products with I. P: p
/// when fixed.
template <int P>
void TrailingQ(ConstView qr, const double* tau, View z) {
  const Eigen::Index p = Fixed<P>(qr.rows), q = qr.cols;
  for (Eigen::Index j = 0; j < p - q; ++j) {
    double* __restrict zj = z.data + j * z.ld;
    DAC_UNROLL_N
    for (Eigen::Index i = 0; i < p; ++i) zj[i] = i == q + j ? 1.0 : 0.0;
  }
  DAC_UNROLL_N
  for (Eigen::Index k = q - 1; k >= 0; --k) {  // z ← H_k z
    if (tau[k] == 0.0) continue;
    const double* __restrict vk = qr.data + k * qr.ld;
    for (Eigen::Index j = 0; j < p - q; ++j) {
      double* __restrict zj = z.data + j * z.ld;
      double w = zj[k];
      DAC_UNROLL_N
      for (Eigen::Index i = k + 1; i < p; ++i) w += vk[i] * zj[i];
      w *= tau[k];
      zj[k] -= w;
      DAC_UNROLL_N
      for (Eigen::Index i = k + 1; i < p; ++i) zj[i] -= vk[i] * w;
    }
  }
}

/// true if x (n×n) is exactly the identity (the posture task's Jacobian).
template <int N>
bool IsIdentity(const Eigen::MatrixXd& x) {
  const Eigen::Index n = Fixed<N>(x.rows());
  const double* __restrict data = x.data();
  DAC_UNROLL_N
  for (Eigen::Index j = 0; j < n; ++j) {
    DAC_UNROLL_N
    for (Eigen::Index i = 0; i < n; ++i) {
      if (data[i + j * n] != (i == j ? 1.0 : 0.0)) return false;
    }
  }
  return true;
}

/// dst ← src (p×q; dst resized, its leading dimension p), by columns; P: p when fixed.
template <int P = Eigen::Dynamic, typename Src, typename Dst>
void Assign(const Src& src, Dst& dst) {
  dst.resize(src.rows(), src.cols());
  const Eigen::Index p = Fixed<P>(src.rows()), ld = src.outerStride();
  const double* __restrict in = src.data();
  double* __restrict out = dst.data();
  for (Eigen::Index j = 0; j < src.cols(); ++j) {
    DAC_UNROLL_N
    for (Eigen::Index i = 0; i < p; ++i) out[i + j * p] = in[i + j * ld];
  }
}

/// dst ← srcᵀ (src q×p, dst p×q resized, its leading dimension p); P: p when fixed.
template <int P = Eigen::Dynamic, typename Src, typename Dst>
void AssignTransposed(const Src& src, Dst& dst) {
  dst.resize(src.cols(), src.rows());
  const Eigen::Index p = Fixed<P>(src.cols()), ld = src.outerStride();
  const double* __restrict in = src.data();
  double* __restrict out = dst.data();
  for (Eigen::Index j = 0; j < src.rows(); ++j) {
    DAC_UNROLL_N
    for (Eigen::Index i = 0; i < p; ++i) out[i + j * p] = in[j + i * ld];
  }
}

/// f.template operator()<K>(): K = k for 1 <= k <= N when N is fixed (the sizes a level's
/// rank takes: loops of known length), else K = Eigen::Dynamic.
template <int N, typename F>
decltype(auto) WithSize(Eigen::Index k, F&& f) {
  if constexpr (N > 0) {
    static_assert(N == kLwrJoints, "WithSize lists the sizes up to kLwrJoints (7)");
    switch (k) {
      case 1:
        return f.template operator()<1>();
      case 2:
        return f.template operator()<2>();
      case 3:
        return f.template operator()<3>();
      case 4:
        return f.template operator()<4>();
      case 5:
        return f.template operator()<5>();
      case 6:
        return f.template operator()<6>();
      case 7:
        return f.template operator()<7>();
      default:
        break;
    }
  }
  return f.template operator()<Eigen::Dynamic>();
}

/// Z ← Z H_0 ⋯ H_{q−1}, the reflectors of HouseholderQrInPlace (qr d×q, Z n×d); w: n scratch.
template <int N>
void ApplyReflectorsOnTheRight(ConstView qr, const double* tau, View z, double* __restrict w) {
  const Eigen::Index n = Fixed<N>(z.rows);
  for (Eigen::Index k = 0; k < qr.cols; ++k) {
    if (tau[k] == 0.0) continue;
    const double* __restrict vk = qr.data + k * qr.ld;
    const double* __restrict zk = z.data + k * z.ld;
    DAC_UNROLL_N
    for (Eigen::Index i = 0; i < n; ++i) w[i] = zk[i];  // w = Z v_k
    for (Eigen::Index j = k + 1; j < qr.rows; ++j) {
      const double* __restrict zj = z.data + j * z.ld;
      DAC_UNROLL_N
      for (Eigen::Index i = 0; i < n; ++i) w[i] += vk[j] * zj[i];
    }
    DAC_UNROLL_N
    for (Eigen::Index i = 0; i < n; ++i) w[i] *= tau[k];
    double* __restrict zk_out = z.data + k * z.ld;  // Z ← Z − τ (Z v) vᵀ
    DAC_UNROLL_N
    for (Eigen::Index i = 0; i < n; ++i) zk_out[i] -= w[i];
    for (Eigen::Index j = k + 1; j < qr.rows; ++j) {
      double* __restrict zj = z.data + j * z.ld;
      DAC_UNROLL_N
      for (Eigen::Index i = 0; i < n; ++i) zj[i] -= vk[j] * w[i];
    }
  }
}

}  // namespace

TaskHierarchySolver::TaskHierarchySolver(int num_joints, std::vector<int> task_dimensions,
                                         TaskHierarchyOptions options)
    : n_(num_joints), dims_(std::move(task_dimensions)), options_(options) {
  internal::CheckJoints("TaskHierarchySolver", num_joints);
  if (dims_.empty()) {
    throw std::invalid_argument("TaskHierarchySolver: task_dimensions is empty (need >= 1 level)");
  }
  for (std::size_t k = 0; k < dims_.size(); ++k) {
    if (dims_[k] < 1) {
      throw std::invalid_argument("TaskHierarchySolver: task_dimensions[" + std::to_string(k) +
                                  "] must be >= 1, got " + std::to_string(dims_[k]));
    }
  }
  systems::CheckOptionFields("TaskHierarchySolver", options_);  // the ranges of VisitFields
  constexpr int kMax = TaskHierarchyWorkspace::kMaxBasisSize;
  uses_basis_ = options_.factorization == HierarchyFactorization::kNullSpaceBasis && n_ <= kMax &&
                std::all_of(dims_.begin(), dims_.end(), [](int m) { return m <= kMax; });
}

TaskHierarchyWorkspace TaskHierarchySolver::MakeWorkspace() const {
  TaskHierarchyWorkspace ws;
  ws.factor = MassMatrixFactorization(n_);
  ws.null_space.setIdentity(n_, n_);
  ws.torque.setZero(n_);
  ws.joint_acceleration.setZero(n_);
  ws.levels.reserve(dims_.size());
  ws.diagnostics.resize(dims_.size());
  for (std::size_t k = 0; k < dims_.size(); ++k) {
    const int m = dims_[k];
    TaskHierarchyWorkspace::Level level{.projected_jacobian = Eigen::MatrixXd::Zero(m, n_),
                                        .lower_solve = Eigen::MatrixXd::Zero(n_, m),
                                        .scale_solve = Eigen::MatrixXd::Zero(n_, m),
                                        .mobility = Eigen::MatrixXd::Zero(m, m),
                                        .inertia = Eigen::MatrixXd::Zero(m, m),
                                        .consistent_inverse = Eigen::MatrixXd::Zero(n_, m),
                                        .projected_inverse = Eigen::MatrixXd::Zero(n_, m),
                                        .acceleration_error = Eigen::VectorXd::Zero(m),
                                        .force = Eigen::VectorXd::Zero(m),
                                        .pseudo_inverse = SymmetricPseudoInverse(m)};
    ws.levels.push_back(std::move(level));
    ws.diagnostics[k].achieved_acceleration.setZero(m);
  }
  return ws;
}

void TaskHierarchySolver::CheckWorkspace(const TaskHierarchyWorkspace* ws) const {
  if (ws == nullptr) throw std::invalid_argument(std::string(kSolve) + ": workspace is null");
  bool ok = ws->factor.num_joints() == n_ && ws->torque.size() == n_ &&
            ws->joint_acceleration.size() == n_ && ws->null_space.rows() == n_ &&
            ws->levels.size() == dims_.size() && ws->diagnostics.size() == dims_.size();
  for (std::size_t k = 0; ok && k < dims_.size(); ++k) {
    ok = ws->levels[k].force.size() == dims_[k] &&
         ws->levels[k].pseudo_inverse.size() == dims_[k] &&
         ws->diagnostics[k].achieved_acceleration.size() == dims_[k];
  }
  if (!ok) {
    throw std::invalid_argument(std::string(kSolve) +
                                ": workspace was not made by this solver's MakeWorkspace()");
  }
}

void TaskHierarchySolver::CheckDynamics(const multibody::RobotDynamics& d) const {
  if (d.coriolis.size() != n_ || d.gravity.size() != n_) {
    throw std::invalid_argument(std::string(kSolve) + ": dynamics.coriolis and dynamics.gravity " +
                                "must have size " + std::to_string(n_) + ", got " +
                                std::to_string(d.coriolis.size()) + " and " +
                                std::to_string(d.gravity.size()));
  }
  if (options_.compensate_coriolis && !AllFinite(d.coriolis)) {
    throw std::invalid_argument(std::string(kSolve) + ": dynamics.coriolis is not finite");
  }
  if (options_.compensate_gravity && !AllFinite(d.gravity)) {
    throw std::invalid_argument(std::string(kSolve) + ": dynamics.gravity is not finite");
  }
}

void TaskHierarchySolver::CheckTask(int level, const TaskSpec& task) const {
  const int m = dims_[static_cast<std::size_t>(level)];
  if (task.jacobian.rows() != m || task.jacobian.cols() != n_ ||
      task.bias_acceleration.size() != m || task.reference_acceleration.size() != m) {
    throw std::invalid_argument(
        std::string(kSolve) + ": " + LevelName(level, task) + " must be " + std::to_string(m) +
        " DOF x " + std::to_string(n_) + " joints, got jacobian " +
        internal::Dims(task.jacobian.rows(), task.jacobian.cols()) + ", bias_acceleration " +
        std::to_string(task.bias_acceleration.size()) + ", reference_acceleration " +
        std::to_string(task.reference_acceleration.size()));
  }
  if (!task.active) return;
  const char* bad = !AllFinite(task.jacobian)                 ? "jacobian"
                    : !AllFinite(task.bias_acceleration)      ? "bias_acceleration"
                    : !AllFinite(task.reference_acceleration) ? "reference_acceleration"
                                                              : nullptr;
  if (bad != nullptr) {
    throw std::invalid_argument(std::string(kSolve) + ": " + LevelName(level, task) + ": " + bad +
                                " is not finite");
  }
}

template <typename TaskAt>
void TaskHierarchySolver::SolveImpl(const multibody::RobotDynamics& dynamics, int num_tasks,
                                    TaskAt task_at, TaskHierarchyWorkspace* ws) const {
  CheckWorkspace(ws);
  if (num_tasks != num_levels()) {
    throw std::invalid_argument(std::string(kSolve) + ": got " + std::to_string(num_tasks) +
                                " tasks, the hierarchy has " + std::to_string(num_levels()) +
                                " levels");
  }
  CheckDynamics(dynamics);
  for (int k = 0; k < num_tasks; ++k) CheckTask(k, task_at(k));
  ws->factor.Factor(dynamics.mass_matrix, kSolve);

  // Γ_prec(1) and u = A⁻¹(Γ_prec − b̂ − ĝ), the joint acceleration the torque so far produces.
  Eigen::VectorXd& torque = ws->torque;
  Eigen::VectorXd& u = ws->joint_acceleration;
  torque.setZero();
  if (options_.compensate_coriolis) torque += dynamics.coriolis;
  if (options_.compensate_gravity) torque += dynamics.gravity;
  if (options_.compensation_space == CompensationSpace::kJointSpace) {
    u.setZero();
  } else {
    u = -torque;
    ws->factor.SolveInPlace(u);
    torque.setZero();
  }

  bool null_space_is_identity = true;
  int first = 0;
  if (uses_basis_) {
    first = n_ == kLwrJoints
                ? BasisLevels<kLwrJoints>(num_tasks, task_at, ws, &null_space_is_identity)
                : BasisLevels<Eigen::Dynamic>(num_tasks, task_at, ws, &null_space_is_identity);
  } else {
    ws->null_space.setIdentity();
  }
  EigenLevels(first, num_tasks, task_at, ws, null_space_is_identity);

  // Diagnostics: what the model predicts each level gets.
  for (int k = 0; k < num_tasks; ++k) {
    const TaskSpec& task = task_at(k);
    TaskLevelDiagnostics& diag = ws->diagnostics[static_cast<std::size_t>(k)];
    if (!task.active) {
      diag.achieved_acceleration.setZero();
      diag.acceleration_error = 0.0;
      continue;
    }
    diag.achieved_acceleration = task.bias_acceleration;
    if (n_ == kLwrJoints) {
      WithSize<kLwrJoints>(task.jacobian.rows(), [&]<int M>() {
        MultiplyNN<M, kLwrJoints>(OfConst(task.jacobian), OfConst(u),
                                  Of(diag.achieved_acceleration), 1.0, true);
      });
    } else {
      MultiplyNN(OfConst(task.jacobian), OfConst(u), Of(diag.achieved_acceleration), 1.0, true);
    }
    diag.acceleration_error = (diag.achieved_acceleration - task.reference_acceleration).norm();
  }
}

template <int N, typename TaskAt>
int TaskHierarchySolver::BasisLevels(int num_tasks, TaskAt task_at, TaskHierarchyWorkspace* ws,
                                     bool* null_space_is_identity) const {
  TaskHierarchyWorkspace::Basis& b = ws->basis;
  const ConstView l = OfConst(ws->factor.lower());  // L, zeros above
  const double* inv = ws->factor.inverse_diagonal().data();
  Eigen::VectorXd& torque = ws->torque;
  Eigen::VectorXd& u = ws->joint_acceleration;
  const double tolerance = options_.singular_value_tolerance;
  const int n = static_cast<int>(Fixed<N>(n_));
  bool identity = true;  // Z = I: no active level yet
  int d = n;             // the DOF the levels above left, Z is n×d
  int k = 0;
  for (; k < num_tasks; ++k) {
    const TaskSpec& task = task_at(k);
    TaskHierarchyWorkspace::Level& lv = ws->levels[static_cast<std::size_t>(k)];
    TaskLevelDiagnostics& diag = ws->diagnostics[static_cast<std::size_t>(k)];
    diag.active = task.active;
    diag.rank = 0;
    if (!task.active) continue;
    if (d == 0) break;  // nothing left to act on: the reference path gives it rank 0

    // J̃_kᵀ = L⁻¹ J_kᵀ; the cut-off's scale is the reference's, trace(J_k A⁻¹ J_kᵀ) = ‖J̃_k‖²_F.
    const int m = dims_[static_cast<std::size_t>(k)];
    AssignTransposed<N>(task.jacobian, b.weighted_t);
    ForwardSubstitute<N>(l, inv, Of(b.weighted_t));
    const double threshold = tolerance * b.weighted_t.squaredNorm();

    // Bᵀ = Zᵀ J̃_kᵀ (d×m): the task in the DOF left; B Bᵀ = J_{k|prec} A⁻¹ J_{k|prec}ᵀ (eq. 19).
    // For J_k = I (the posture task, eq. 20/21) B = L⁻ᵀ Z by back substitution.
    // unit: J_k = I below an active level (then m = n > d).
    const bool unit = !identity && m == n && IsIdentity<N>(task.jacobian);
    if (identity) {
      Assign<N>(b.weighted_t, b.reduced_t);
    } else if (unit) {
      Assign<N>(b.basis, b.upper_basis);
      BackSubstituteTransposed<N>(l, inv, Of(b.upper_basis));
      AssignTransposed(b.upper_basis, b.reduced_t);
    } else {
      b.reduced_t.resize(d, m);
      MultiplyTN<N>(OfConst(b.basis), OfConst(b.weighted_t), Of(b.reduced_t));
    }
    // m <= d: Bᵀ = Q [R; 0], B Bᵀ = Rᵀ R;  m > d: B = Q [R; 0], the nonzero eigenvalues of B Bᵀ
    // are those of Bᵀ B = Rᵀ R.
    const int r = std::min(m, d);
    if (m <= d) {
      Assign(b.reduced_t, b.qr);
    } else if (unit) {
      Assign<N>(b.upper_basis, b.qr);  // = (Bᵀ)ᵀ, without the two transposes
    } else {
      AssignTransposed(b.reduced_t, b.qr);
    }
    b.tau.resize(r);
    b.r_inverse.resize(r, r);
    // R (r×r) and R⁻¹, with loops of known length. Rank check: λ_min(Rᵀ R) >= 1 / ‖R⁻¹‖²_F; at or
    // below the cut-off the eigendecomposition decides which directions the level keeps (the
    // reference path, from this level on).
    WithSize<N>(b.qr.rows(), [&]<int P>() { HouseholderQrInPlace<P>(Of(b.qr), b.tau.data()); });
    const bool full_rank = WithSize<N>(r, [&]<int R>() {
      return InvertUpper<R>(OfConst(b.qr), r, Of(b.r_inverse)) &&
             1.0 / b.r_inverse.squaredNorm() > threshold;
    });
    if (!full_rank) break;
    diag.rank = r;

    // e = ẍ_ref − J̇q̇ − J_k A⁻¹(Γ_prec − b̂ − ĝ)
    lv.acceleration_error = task.reference_acceleration - task.bias_acceleration;
    if (unit) {
      lv.acceleration_error -= u;  // the product with I: the same values
    } else {
      WithSize<N>(m, [&]<int M>() {
        MultiplyNN<M, N>(OfConst(task.jacobian), OfConst(u), Of(lv.acceleration_error), -1.0, true);
      });
    }
    // J_{k|prec} = J_k N_prec(k) = B (L Z)ᵀ  (eq. 19), a diagnostic here (not on the tick).
    if (options_.projected_jacobians && identity) {
      lv.projected_jacobian = task.jacobian;
    } else if (options_.projected_jacobians) {
      b.lower_basis.resize(n, d);
      MultiplyLower<N>(l, OfConst(b.basis), Of(b.lower_basis));
      MultiplyTT(OfConst(b.reduced_t), OfConst(b.lower_basis), Of(lv.projected_jacobian));
    }
    // F_{k|prec} = Λ_{k|prec} e (eq. 13 with Λ = (B Bᵀ)⁺) and Bᵀ F.
    const ConstView r_inv = OfConst(b.r_inverse);
    b.y.resize(r);
    b.reduced_force.resize(d);
    if (m > d) b.t.resize(r);
    WithSize<N>(r, [&]<int R>() {
      if (m <= d) {
        MultiplyTN<R>(r_inv, OfConst(lv.acceleration_error), Of(b.y));  // R⁻ᵀ e
        MultiplyNN<R, R>(r_inv, OfConst(b.y), Of(lv.force));            // (Rᵀ R)⁻¹ e
        MultiplyNN<Eigen::Dynamic, R>(OfConst(b.reduced_t), OfConst(lv.force),
                                      Of(b.reduced_force));  // = Q₁ R⁻ᵀ e
      } else {
        MultiplyNN<R>(OfConst(b.reduced_t), OfConst(lv.acceleration_error), Of(b.t));  // Bᵀ e
        MultiplyTN<R>(r_inv, OfConst(b.t), Of(b.y));                 // R⁻ᵀ Bᵀ e
        MultiplyNN<R, R>(r_inv, OfConst(b.y), Of(b.reduced_force));  // Bᵀ F = (Rᵀ R)⁻¹ Bᵀ e
        MultiplyTN<R>(r_inv, OfConst(b.reduced_force), Of(b.y));
        MultiplyNN<R, R>(r_inv, OfConst(b.y), Of(b.t));                   // (Rᵀ R)⁻¹ Bᵀ F
        MultiplyTN<R>(OfConst(b.reduced_t), OfConst(b.t), Of(lv.force));  // F = B (Rᵀ R)⁻² Bᵀ e
      }
    });
    // Γ += J_{k|prec}ᵀ F = L Z Bᵀ F (eq. 19);  u += A⁻¹ J_{k|prec}ᵀ F = L⁻ᵀ Z Bᵀ F.
    b.step.resize(n);
    if (identity) {
      b.step = b.reduced_force;
    } else {
      MultiplyNN<N>(OfConst(b.basis), OfConst(b.reduced_force), Of(b.step));
    }
    b.lower_step.resize(n);
    MultiplyLower<N>(l, OfConst(b.step), Of(b.lower_step));
    torque += b.lower_step;
    BackSubstituteTransposed<N>(l, inv, Of(b.step));
    u += b.step;

    // N_prec(k+1) (eq. 19): the directions of B leave the basis, Z ← Z Q[:, m:d] (Q₂ spans the
    // null space of B); a level with m >= d takes all that was left.
    if (m < d && identity) {
      b.basis.resize(n, d - m);
      TrailingQ<N>(OfConst(b.qr), b.tau.data(), Of(b.basis));
    } else if (m < d) {
      b.w.resize(n);
      ApplyReflectorsOnTheRight<N>(OfConst(b.qr), b.tau.data(), Of(b.basis), b.w.data());
      // Z ← its last d − m columns, moved to the front (column-major: the first columns stay
      // in place when the column count shrinks).
      double* z = b.basis.data();
      std::copy(z + static_cast<std::ptrdiff_t>(m) * n, z + static_cast<std::ptrdiff_t>(d) * n, z);
      b.basis.conservativeResize(n, d - m);
    } else {
      b.basis.resize(n, 0);
    }
    d -= r;
    identity = false;
  }

  // N_prec of level k (the first not solved here, or that of all): L⁻ᵀ Z Zᵀ Lᵀ.
  *null_space_is_identity = identity;
  if (identity) {
    ws->null_space.setIdentity();
  } else if (d == 0) {
    ws->null_space.setZero();
  } else {
    b.upper_basis = b.basis;
    BackSubstituteTransposed<N>(l, inv, Of(b.upper_basis));
    b.lower_basis.resize(n, d);
    MultiplyLower<N>(l, OfConst(b.basis), Of(b.lower_basis));
    ws->null_space.noalias() = b.upper_basis.lazyProduct(b.lower_basis.transpose());
  }
  return k;
}

template <typename TaskAt>
void TaskHierarchySolver::EigenLevels(int first, int num_tasks, TaskAt task_at,
                                      TaskHierarchyWorkspace* ws,
                                      bool null_space_is_identity) const {
  Eigen::VectorXd& torque = ws->torque;
  Eigen::VectorXd& u = ws->joint_acceleration;
  // The matrices are small (n ≈ 7, m ≤ n): coefficient-based products (lazyProduct) skip the
  // blocked GEMM path and its set-up (callgrind, LWR eq. 20 tick: ~4 % fewer instructions per
  // Solve, 75.2k → 72.4k).
  Eigen::MatrixXd& null_space = ws->null_space;
  const double tolerance = options_.singular_value_tolerance;

  for (int k = first; k < num_tasks; ++k) {
    const TaskSpec& task = task_at(k);
    TaskHierarchyWorkspace::Level& lv = ws->levels[static_cast<std::size_t>(k)];
    TaskLevelDiagnostics& diag = ws->diagnostics[static_cast<std::size_t>(k)];
    diag.active = task.active;
    diag.rank = 0;
    if (!task.active) continue;

    // J_{k|prec} = J_k N_prec(k)  (eq. 19)
    if (null_space_is_identity) {
      lv.projected_jacobian = task.jacobian;
    } else {
      lv.projected_jacobian.noalias() = task.jacobian.lazyProduct(null_space);
    }
    // Threshold scale: trace(J_k A⁻¹ J_kᵀ) = ‖L⁻¹ J_kᵀ‖²_F.
    lv.scale_solve = task.jacobian.transpose();
    ws->factor.SolveLowerInPlace(lv.scale_solve);
    const double threshold = tolerance * lv.scale_solve.squaredNorm();

    // Λ_{k|prec} = (J_{k|prec} A⁻¹ J_{k|prec}ᵀ)⁺  (eq. 13, thresholded)
    lv.lower_solve = lv.projected_jacobian.transpose();
    ws->factor.SolveLowerInPlace(lv.lower_solve);
    lv.mobility.noalias() = lv.lower_solve.transpose().lazyProduct(lv.lower_solve);
    diag.rank = lv.pseudo_inverse.Compute(lv.mobility, threshold, lv.inertia);
    ws->factor.SolveUpperInPlace(lv.lower_solve);  // now A⁻¹ J_{k|prec}ᵀ

    // F_{k|prec} = Λ (ẍ_ref − J̇q̇ − J_k A⁻¹(Γ_prec − b̂ − ĝ))
    lv.acceleration_error = task.reference_acceleration - task.bias_acceleration;
    lv.acceleration_error.noalias() -= task.jacobian * u;
    lv.force.noalias() = lv.inertia * lv.acceleration_error;

    // Γ += J_{k|prec}ᵀ F (eq. 19); u += A⁻¹ J_{k|prec}ᵀ F.
    torque.noalias() += lv.projected_jacobian.transpose() * lv.force;
    u.noalias() += lv.lower_solve * lv.force;

    // N_prec(k+1) = N_prec(k) (I − J̄ J_{k|prec}),  J̄ = A⁻¹ J_{k|prec}ᵀ Λ.
    lv.consistent_inverse.noalias() = lv.lower_solve.lazyProduct(lv.inertia);
    if (null_space_is_identity) {
      lv.projected_inverse = lv.consistent_inverse;
    } else {
      lv.projected_inverse.noalias() = null_space.lazyProduct(lv.consistent_inverse);
    }
    null_space.noalias() -= lv.projected_inverse.lazyProduct(lv.projected_jacobian);
    null_space_is_identity = false;
  }
}

void TaskHierarchySolver::Solve(const multibody::RobotDynamics& dynamics,
                                std::span<const TaskSpec> tasks,
                                TaskHierarchyWorkspace* workspace) const {
  SolveImpl(
      dynamics, static_cast<int>(tasks.size()),
      [&](int k) -> const TaskSpec& { return tasks[static_cast<std::size_t>(k)]; }, workspace);
}

void TaskHierarchySolver::Solve(const multibody::RobotDynamics& dynamics,
                                std::span<const TaskSpec* const> tasks,
                                TaskHierarchyWorkspace* workspace) const {
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    if (tasks[k] == nullptr) {
      throw std::invalid_argument(std::string(kSolve) + ": tasks[" + std::to_string(k) +
                                  "] is null");
    }
  }
  SolveImpl(
      dynamics, static_cast<int>(tasks.size()),
      [&](int k) -> const TaskSpec& { return *tasks[static_cast<std::size_t>(k)]; }, workspace);
}

}  // namespace dac::control
