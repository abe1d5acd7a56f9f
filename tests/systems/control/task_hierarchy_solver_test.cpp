// Properties of TaskHierarchySolver (eq. 19–20): exact reference accelerations for feasible
// levels, strict priority, the null-space identities, running out of DOF, and no allocation.
#include "dac/systems/control/task_hierarchy_solver.h"

#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <Eigen/SVD>

#include "allocation_counter.h"
#include "control_test_support.h"
#include "operational_space_reference.h"

namespace dac::control {
namespace {

using test::ForwardDynamics;
using test::RandomDynamics;
using test::RandomMatrix;
using test::RandomVector;

std::vector<TaskSpec> RandomTasks(const std::vector<int>& dims, int n) {
  std::vector<TaskSpec> tasks;
  for (std::size_t k = 0; k < dims.size(); ++k) {
    TaskSpec t("task" + std::to_string(k), dims[k], n);
    t.jacobian = RandomMatrix(dims[k], n);
    t.bias_acceleration = RandomVector(dims[k]);
    t.reference_acceleration = RandomVector(dims[k]);
    tasks.push_back(std::move(t));
  }
  return tasks;
}

/// Random level dimensions (1..n each) whose sum is at most `budget`.
std::vector<int> RandomDims(int n, int budget) {
  std::vector<int> dims;
  int left = budget;
  const int levels = *rc::gen::inRange(1, 5);
  for (int k = 0; k < levels && left > 0; ++k) {
    const int m = *rc::gen::inRange(1, std::min(n, left) + 1);
    dims.push_back(m);
    left -= m;
  }
  return dims;
}

double TaskError(const TaskSpec& t, const Eigen::VectorXd& qdd) {
  return (t.jacobian * qdd + t.bias_acceleration - t.reference_acceleration).norm();
}

TaskHierarchyOptions RandomOptions() {
  TaskHierarchyOptions o;
  o.compensation_space =
      *rc::gen::arbitrary<bool>() ? CompensationSpace::kJointSpace : CompensationSpace::kTaskSpace;
  return o;
}

RC_GTEST_PROP(TaskHierarchy, EveryFeasibleTaskReachesItsReferenceAcceleration, ()) {
  const int n = *rc::gen::inRange(2, 9);
  const auto dims = RandomDims(n, n);
  const auto d = RandomDynamics(n);
  const auto tasks = RandomTasks(dims, n);
  const TaskHierarchySolver solver(n, dims, RandomOptions());
  auto ws = solver.MakeWorkspace();
  solver.Solve(d, tasks, &ws);
  const Eigen::VectorXd qdd = ForwardDynamics(d, ws.torque);
  // Random Jacobians may be badly conditioned; skip cases the hierarchy reports as rank deficient.
  for (std::size_t k = 0; k < dims.size(); ++k) RC_PRE(ws.diagnostics[k].rank == dims[k]);
  for (std::size_t k = 0; k < dims.size(); ++k) {
    const double scale = 1.0 + ws.torque.norm() * d.mass_matrix.inverse().norm();
    RC_ASSERT(TaskError(tasks[k], qdd) <= 1e-7 * scale);
    RC_ASSERT(ws.diagnostics[k].acceleration_error <= 1e-7 * scale);
  }
  RC_ASSERT((ws.joint_acceleration - qdd).norm() <= 1e-8 * (1.0 + qdd.norm()));
}

RC_GTEST_PROP(TaskHierarchy, LowerTaskNeverChangesHigherTaskAcceleration, ()) {
  const int n = *rc::gen::inRange(2, 9);
  auto dims = RandomDims(n, 2 * n);  // may run out of DOF
  dims.push_back(*rc::gen::inRange(1, n + 1));
  const auto d = RandomDynamics(n);
  auto tasks = RandomTasks(dims, n);
  TaskHierarchyOptions options = RandomOptions();
  options.projected_jacobians = true;  // read below
  const TaskHierarchySolver solver(n, dims, options);
  auto ws = solver.MakeWorkspace();
  solver.Solve(d, tasks, &ws);
  // Strict priority holds in the directions a level keeps. A level whose projected mobility
  // J_{k|prec} A⁻¹ J_{k|prec}ᵀ has singular values near the solver's cut-off (neither cleanly
  // kept nor cleanly dropped: rapidcheck shrinks to such nearly dependent rows) gives the levels
  // below an ill-defined hold on it; such draws are discarded. The cut-off is relative to the
  // unprojected trace(J_k A⁻¹ J_kᵀ) (TaskHierarchyOptions::singular_value_tolerance), so a level
  // whose only direction is nearly dependent on the levels above is caught too.
  const Eigen::MatrixXd a_inv = d.mass_matrix.inverse();
  for (std::size_t k = 0; k + 1 < dims.size(); ++k) {
    const Eigen::MatrixXd& jp = ws.levels[k].projected_jacobian;
    const Eigen::VectorXd sv =
        Eigen::JacobiSVD<Eigen::MatrixXd>(jp * a_inv * jp.transpose()).singularValues();
    if (sv.size() == 0 || sv[0] <= 0.0) continue;
    const double cut_off_scale =
        (tasks[k].jacobian * a_inv * tasks[k].jacobian.transpose()).trace();
    for (Eigen::Index i = 0; i < sv.size(); ++i) {
      RC_PRE(sv[i] >= 1e-4 * cut_off_scale || sv[i] <= 1e-12 * sv[0]);
    }
  }
  const Eigen::VectorXd qdd1 = ForwardDynamics(d, ws.torque);
  tasks.back().reference_acceleration = 10.0 * RandomVector(dims.back());
  tasks.back().bias_acceleration = RandomVector(dims.back());
  solver.Solve(d, tasks, &ws);
  const Eigen::VectorXd qdd2 = ForwardDynamics(d, ws.torque);
  for (std::size_t k = 0; k + 1 < dims.size(); ++k) {
    const Eigen::VectorXd a1 = tasks[k].jacobian * qdd1;
    const Eigen::VectorXd a2 = tasks[k].jacobian * qdd2;
    RC_ASSERT((a1 - a2).norm() <= 1e-7 * (1.0 + a1.norm() + (qdd1 - qdd2).norm()));
  }
}

RC_GTEST_PROP(TaskHierarchy, ProjectedJacobiansAndNullSpaceSatisfyTheIdentities, ()) {
  const int n = *rc::gen::inRange(2, 9);
  const auto dims = RandomDims(n, n);
  const auto d = RandomDynamics(n);
  const auto tasks = RandomTasks(dims, n);
  const TaskHierarchySolver solver(n, dims, {.projected_jacobians = true});
  auto ws = solver.MakeWorkspace();
  solver.Solve(d, tasks, &ws);
  for (std::size_t k = 0; k < dims.size(); ++k) RC_PRE(ws.diagnostics[k].rank == dims[k]);
  const Eigen::MatrixXd a_inv = d.mass_matrix.inverse();
  const Eigen::MatrixXd& nfinal = ws.null_space;
  for (std::size_t k = 0; k < dims.size(); ++k) {
    // J_{k|prec} A⁻¹ J_iᵀ = J_k A⁻¹ (J_i N_prec(k))ᵀ = 0 for i < k (dynamic consistency).
    const Eigen::MatrixXd& jk = ws.levels[k].projected_jacobian;
    for (std::size_t i = 0; i < k; ++i) {
      RC_ASSERT((jk * a_inv * tasks[i].jacobian.transpose()).norm() <= 1e-7 * (1.0 + jk.norm()));
    }
    // J_i N = 0 for every level above the end of the hierarchy.
    RC_ASSERT((tasks[k].jacobian * nfinal).norm() <= 1e-7 * (1.0 + nfinal.norm()));
  }
  // N is a projector and dynamically consistent: N² = N, N A⁻¹ = A⁻¹ Nᵀ.
  const double scale = 1.0 + nfinal.norm() * nfinal.norm();
  RC_ASSERT((nfinal * nfinal - nfinal).norm() <= 1e-7 * scale);
  RC_ASSERT((nfinal * a_inv - a_inv * nfinal.transpose()).norm() <= 1e-7 * scale * a_inv.norm());
}

RC_GTEST_PROP(TaskHierarchy, OutOfDofStaysFiniteAndHigherTasksStayExact, ()) {
  const int n = *rc::gen::inRange(2, 8);
  // Levels that fit, then a posture task (n) that has only what is left, then a duplicate of the
  // first level (nothing left at all).
  auto dims = RandomDims(n, n);
  const int used = std::accumulate(dims.begin(), dims.end(), 0);
  dims.push_back(n);
  dims.push_back(dims.front());
  const auto d = RandomDynamics(n);
  auto tasks = RandomTasks(dims, n);
  tasks[dims.size() - 2].jacobian.setIdentity();
  tasks.back().jacobian = tasks.front().jacobian;
  const TaskHierarchySolver solver(n, dims, RandomOptions());
  auto ws = solver.MakeWorkspace();
  solver.Solve(d, tasks, &ws);
  RC_ASSERT(ws.torque.allFinite());
  for (std::size_t k = 0; k + 2 < dims.size(); ++k) RC_PRE(ws.diagnostics[k].rank == dims[k]);
  RC_ASSERT(ws.diagnostics[dims.size() - 2].rank == n - used);
  RC_ASSERT(ws.diagnostics.back().rank == 0);
  RC_ASSERT(ws.levels.back().force.norm() <= 1e-6 * (1.0 + ws.torque.norm()));
  const Eigen::VectorXd qdd = ForwardDynamics(d, ws.torque);
  for (std::size_t k = 0; k + 2 < dims.size(); ++k) {
    const double scale = 1.0 + ws.torque.norm() * d.mass_matrix.inverse().norm();
    RC_ASSERT(TaskError(tasks[k], qdd) <= 1e-7 * scale);
  }
}

RC_GTEST_PROP(TaskHierarchy, InactiveTaskContributesNothing, ()) {
  const int n = *rc::gen::inRange(2, 9);
  const std::vector<int> dims = {*rc::gen::inRange(1, n + 1), n};
  const auto d = RandomDynamics(n);
  auto tasks = RandomTasks(dims, n);
  tasks[0].active = false;
  const TaskHierarchySolver solver(n, dims);
  auto ws = solver.MakeWorkspace();
  solver.Solve(d, tasks, &ws);
  const TaskHierarchySolver alone(n, {n});
  auto ws_alone = alone.MakeWorkspace();
  alone.Solve(d, std::span<const TaskSpec>(&tasks[1], 1), &ws_alone);
  RC_ASSERT((ws.torque - ws_alone.torque).norm() <= 1e-9 * (1.0 + ws.torque.norm()));
  RC_ASSERT(!ws.diagnostics[0].active);
  RC_ASSERT(ws.diagnostics[0].rank == 0);
}

RC_GTEST_PROP(TaskHierarchy, SingleTaskInTaskSpaceIsOperationalSpaceControl, ()) {
  const int n = *rc::gen::inRange(1, 9);
  const int m = *rc::gen::inRange(1, n + 1);
  const auto d = RandomDynamics(n);
  const auto tasks = RandomTasks({m}, n);
  TaskHierarchyOptions options;
  options.compensation_space = CompensationSpace::kTaskSpace;
  const TaskHierarchySolver solver(n, {m}, options);
  auto ws = solver.MakeWorkspace();
  solver.Solve(d, tasks, &ws);
  test::OperationalSpaceReference osc(n, m);
  osc.FactorMassMatrix(d.mass_matrix);
  osc.Update(tasks[0].jacobian, tasks[0].bias_acceleration, d.coriolis, d.gravity);
  RC_PRE(osc.rank() == m);
  Eigen::VectorXd force(m), torque(n);
  osc.ComputeForce(tasks[0].reference_acceleration, force);  // eq. (18)
  osc.ComputeTorque(force, torque);                          // eq. (14)
  RC_ASSERT((ws.torque - torque).norm() <= 1e-8 * (1.0 + torque.norm()));
}

RC_GTEST_PROP(TaskHierarchy, CompensationSpacesAgreeWhenLevelsSpanAllDof, ()) {
  const int n = *rc::gen::inRange(2, 9);
  auto dims = RandomDims(n, n - 1);
  dims.push_back(n);
  const auto d = RandomDynamics(n);
  auto tasks = RandomTasks(dims, n);
  tasks.back().jacobian.setIdentity();
  TaskHierarchyOptions joint, task;
  task.compensation_space = CompensationSpace::kTaskSpace;
  const TaskHierarchySolver sj(n, dims, joint), st(n, dims, task);
  auto wj = sj.MakeWorkspace();
  auto wt = st.MakeWorkspace();
  sj.Solve(d, tasks, &wj);
  st.Solve(d, tasks, &wt);
  for (std::size_t k = 0; k + 1 < dims.size(); ++k) RC_PRE(wj.diagnostics[k].rank == dims[k]);
  RC_ASSERT((wj.torque - wt.torque).norm() <= 1e-7 * (1.0 + wj.torque.norm()));
}

RC_GTEST_PROP(TaskHierarchy, UncompensatedTermsDoNotEnterTheTorque, ()) {
  const int n = *rc::gen::inRange(2, 9);
  const auto dims = RandomDims(n, n);
  auto d = RandomDynamics(n);
  const auto tasks = RandomTasks(dims, n);
  TaskHierarchyOptions no_coriolis;
  no_coriolis.compensate_coriolis = false;
  no_coriolis.compensation_space = RandomOptions().compensation_space;
  TaskHierarchyOptions neither = no_coriolis;
  neither.compensate_gravity = false;
  const TaskHierarchySolver s1(n, dims, no_coriolis), s2(n, dims, neither);
  auto w1 = s1.MakeWorkspace();
  auto w2 = s2.MakeWorkspace();
  s1.Solve(d, tasks, &w1);
  s2.Solve(d, tasks, &w2);
  const Eigen::VectorXd t1 = w1.torque, t2 = w2.torque;
  d.coriolis = 5.0 * RandomVector(n);  // b must not matter to either
  d.gravity = 5.0 * RandomVector(n);   // g must not matter to the second
  s1.Solve(d, tasks, &w1);
  s2.Solve(d, tasks, &w2);
  RC_ASSERT((w2.torque - t2).norm() <= 1e-9 * (1.0 + t2.norm()));
  // With b = 0 the first is the fully compensating solver.
  d.coriolis.setZero();
  const TaskHierarchySolver full(
      n, dims, TaskHierarchyOptions{.compensation_space = no_coriolis.compensation_space});
  auto wf = full.MakeWorkspace();
  full.Solve(d, tasks, &wf);
  s1.Solve(d, tasks, &w1);
  RC_ASSERT((w1.torque - wf.torque).norm() <= 1e-9 * (1.0 + wf.torque.norm()));
  (void)t1;
}

// ---- the null-space basis (default) against the eigendecomposition reference ------------------

TaskHierarchyOptions WithFactorization(TaskHierarchyOptions o, HierarchyFactorization f) {
  o.factorization = f;
  o.projected_jacobians = true;  // compared too
  return o;
}

/// "" if no level of the reference solve has an eigenvalue of J_{k|prec} A⁻¹ J_{k|prec}ᵀ within a
/// factor 100 of the solver's cut-off (there, which directions a level keeps turns on rounding:
/// the two paths may rightly differ); else which level.
std::string NearTheCutOff(const multibody::RobotDynamics& d, const std::vector<TaskSpec>& tasks,
                          const TaskHierarchyWorkspace& reference, double tolerance) {
  const Eigen::MatrixXd a_inv = d.mass_matrix.inverse();
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    if (!tasks[k].active) continue;
    const Eigen::MatrixXd& jp = reference.levels[k].projected_jacobian;
    const Eigen::VectorXd sv =
        Eigen::JacobiSVD<Eigen::MatrixXd>(jp * a_inv * jp.transpose()).singularValues();
    const double cut_off =
        tolerance * (tasks[k].jacobian * a_inv * tasks[k].jacobian.transpose()).trace();
    for (Eigen::Index i = 0; i < sv.size(); ++i) {
      if (sv[i] > 1e-2 * cut_off && sv[i] < 1e2 * cut_off) return "level " + std::to_string(k);
    }
  }
  return "";
}

/// Solves with the null-space basis and with the eigendecomposition reference and asserts the
/// same Γ, q̈, per-level rank and force, and N: ‖x − x_ref‖ <= 1e-9 (1 + ‖x_ref‖), i.e. 1e-9
/// relative for values of norm above 1, 1e-9 absolute below.
void AssertSameAsReference(int n, const std::vector<int>& dims, const multibody::RobotDynamics& d,
                           const std::vector<TaskSpec>& tasks, const TaskHierarchyOptions& o) {
  const TaskHierarchySolver basis(n, dims,
                                  WithFactorization(o, HierarchyFactorization::kNullSpaceBasis));
  const TaskHierarchySolver eigen(n, dims, WithFactorization(o, HierarchyFactorization::kEigen));
  auto wb = basis.MakeWorkspace();
  auto we = eigen.MakeWorkspace();
  eigen.Solve(d, tasks, &we);
  const std::string near = NearTheCutOff(d, tasks, we, o.singular_value_tolerance);
  RC_PRE(near.empty());
  basis.Solve(d, tasks, &wb);
  // A level that keeps fewer directions than it has in what the levels above left: the
  // null-space path handed it (and those below) over to the eigendecomposition.
  bool lost = false, out_of_dof = false;
  int left = n;
  for (std::size_t k = 0; k < dims.size(); ++k) {
    if (!tasks[k].active) continue;
    lost = lost || we.diagnostics[k].rank < std::min(dims[k], left);
    out_of_dof = out_of_dof || dims[k] > left;
    left -= we.diagnostics[k].rank;
  }
  RC_CLASSIFY(lost, "rank lost near the cut-off");
  RC_CLASSIFY(out_of_dof, "out of DOF");
  const auto close = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& ref) {
    return (x - ref).norm() <= 1e-9 * (1.0 + ref.norm());
  };
  RC_ASSERT(close(wb.torque, we.torque));
  RC_ASSERT(close(wb.joint_acceleration, we.joint_acceleration));
  RC_ASSERT(close(wb.null_space, we.null_space));
  for (std::size_t k = 0; k < dims.size(); ++k) {
    RC_ASSERT(wb.diagnostics[k].active == we.diagnostics[k].active);
    RC_ASSERT(wb.diagnostics[k].rank == we.diagnostics[k].rank);
    if (!tasks[k].active) continue;
    RC_ASSERT(close(wb.levels[k].force, we.levels[k].force));
    RC_ASSERT(close(wb.levels[k].projected_jacobian, we.levels[k].projected_jacobian));
    RC_ASSERT(
        close(wb.diagnostics[k].achieved_acceleration, we.diagnostics[k].achieved_acceleration));
  }
}

TaskHierarchyOptions RandomCompensation() {
  TaskHierarchyOptions o = RandomOptions();
  o.compensate_coriolis = *rc::gen::arbitrary<bool>();
  return o;
}

RC_GTEST_PROP(TaskHierarchy, NullSpaceBasisGivesTheEigenReferenceTorque, ()) {
  // Well-conditioned random hierarchies, possibly running out of DOF, often ending with the
  // posture task (J = I) of eq. (20)/(21), with inactive levels now and then.
  const int n = *rc::gen::inRange(2, 9);
  auto dims = RandomDims(n, 2 * n);
  const bool posture = *rc::gen::arbitrary<bool>();
  if (posture) dims.push_back(n);
  const auto d = RandomDynamics(n);
  auto tasks = RandomTasks(dims, n);
  if (posture) tasks.back().jacobian.setIdentity();
  for (auto& t : tasks) t.active = *rc::gen::weightedElement<bool>({{5, true}, {1, false}});
  AssertSameAsReference(n, dims, d, tasks, RandomCompensation());
}

RC_GTEST_PROP(TaskHierarchy, NullSpaceBasisGivesTheEigenReferenceTorqueNearRankLoss, ()) {
  // A level whose first row is a combination of the rows above plus ε times a random row (ε = 0:
  // exactly dependent; 1e-7, 1e-5: the projected mobility ~ε², below the cut-off, the direction
  // is dropped; 3e-2: kept but ill-conditioned), optionally a repeated row inside the level, then
  // the posture task: the null-space path must hand those levels over to the reference.
  const int n = *rc::gen::inRange(3, 9);
  auto dims = RandomDims(n, n - 1);
  const int m = *rc::gen::inRange(1, n + 1);
  dims.push_back(m);
  dims.push_back(n);
  const auto d = RandomDynamics(n);
  auto tasks = RandomTasks(dims, n);
  const std::size_t j = dims.size() - 2;
  const double eps = *rc::gen::element(0.0, 1e-7, 1e-5, 3e-2);
  Eigen::RowVectorXd row = eps * RandomVector(n).transpose();
  for (std::size_t k = 0; k < j; ++k) {
    row += RandomVector(dims[k]).transpose() * tasks[k].jacobian;
  }
  tasks[j].jacobian.row(0) = row;
  if (m > 1 && *rc::gen::arbitrary<bool>()) tasks[j].jacobian.row(m - 1) = row;
  tasks.back().jacobian.setIdentity();
  AssertSameAsReference(n, dims, d, tasks, RandomCompensation());
}

TEST(TaskHierarchy, NullSpaceBasisKeepsAndDropsAtTheReferenceCutOff) {
  // Unit point mass in 3D: x, then (1, ε, 0), whose projected mobility is ε², against the cut-off
  // 1e-6 (1 + ε²); then (y, z). Above the cut-off the direction is kept (rank 1), below it is
  // dropped (rank 0) and the posture level gets it, as with the eigendecomposition.
  const int n = 3;
  multibody::RobotDynamics d(n);
  d.mass_matrix.setIdentity();
  d.gravity << 0.1, -0.2, 9.81;
  std::vector<TaskSpec> tasks = {TaskSpec("x", 1, n), TaskSpec("x_eps_y", 1, n),
                                 TaskSpec("posture", 3, n)};
  tasks[0].jacobian << 1, 0, 0;
  tasks[0].reference_acceleration << 0.5;
  tasks[1].reference_acceleration << -0.25;
  tasks[2].jacobian.setIdentity();
  tasks[2].reference_acceleration << 0.1, 0.2, 0.3;
  for (const double eps2 : {2e-6, 0.5e-6}) {
    tasks[1].jacobian << 1, std::sqrt(eps2), 0;
    const TaskHierarchySolver basis(n, {1, 1, 3});
    const TaskHierarchySolver eigen(n, {1, 1, 3},
                                    {.factorization = HierarchyFactorization::kEigen});
    auto wb = basis.MakeWorkspace();
    auto we = eigen.MakeWorkspace();
    basis.Solve(d, tasks, &wb);
    eigen.Solve(d, tasks, &we);
    const int expected = eps2 > 1e-6 ? 1 : 0;
    EXPECT_EQ(wb.diagnostics[1].rank, expected) << eps2;
    EXPECT_EQ(we.diagnostics[1].rank, expected) << eps2;
    EXPECT_EQ(wb.diagnostics[2].rank, 2 - expected) << eps2;
    EXPECT_LE((wb.torque - we.torque).norm(), 1e-9 * (1.0 + we.torque.norm())) << eps2;
    EXPECT_LE((wb.null_space - we.null_space).norm(), 1e-9) << eps2;
  }
}

TEST(TaskHierarchy, SolveAllocatesNothing) {
  // The LWR hierarchy of eq. (20): IF (1), tangent (2), posture (7).
  const int n = 7;
  const std::vector<int> dims = {1, 2, 7};
  multibody::RobotDynamics d(n);
  Eigen::MatrixXd m = Eigen::MatrixXd::Random(n, n);
  d.mass_matrix = m * m.transpose() + Eigen::MatrixXd::Identity(n, n);
  d.coriolis.setRandom();
  d.gravity.setRandom();
  std::vector<TaskSpec> tasks;
  for (std::size_t k = 0; k < dims.size(); ++k) {
    TaskSpec t("t" + std::to_string(k), dims[k], n);
    t.jacobian.setRandom();
    t.bias_acceleration.setRandom();
    t.reference_acceleration.setRandom();
    tasks.push_back(std::move(t));
  }
  const std::vector<const TaskSpec*> pointers = {&tasks[0], &tasks[1], &tasks[2]};
  for (auto space : {CompensationSpace::kJointSpace, CompensationSpace::kTaskSpace}) {
    const TaskHierarchySolver solver(n, dims, TaskHierarchyOptions{.compensation_space = space});
    auto ws = solver.MakeWorkspace();
    const long count = test::CountAllocations([&] {
      for (int i = 0; i < 20; ++i) {
        solver.Solve(d, tasks, &ws);
        solver.Solve(d, pointers, &ws);
      }
    });
    EXPECT_EQ(count, 0);
    EXPECT_TRUE(ws.torque.allFinite());
    EXPECT_EQ(ws.diagnostics[2].rank, 4);
  }
  // Either factorisation, with the projected Jacobians, the posture task's J = I, and a tangent
  // level whose first row is the IF row (rank 1: the null-space path hands it to the reference).
  tasks[2].jacobian.setIdentity();
  std::vector<TaskSpec> singular = tasks;
  singular[1].jacobian.row(0) = singular[0].jacobian.row(0);
  for (auto f : {HierarchyFactorization::kNullSpaceBasis, HierarchyFactorization::kEigen}) {
    const TaskHierarchySolver solver(
        n, dims, TaskHierarchyOptions{.factorization = f, .projected_jacobians = true});
    auto ws = solver.MakeWorkspace();
    const long count = test::CountAllocations([&] {
      for (int i = 0; i < 20; ++i) {
        solver.Solve(d, tasks, &ws);
        solver.Solve(d, singular, &ws);
      }
    });
    EXPECT_EQ(count, 0);
    EXPECT_EQ(ws.diagnostics[1].rank, 1);
    EXPECT_EQ(ws.diagnostics[2].rank, 5);
  }
  // The counter does see Eigen's allocations (it is not vacuous).
  EXPECT_GT(test::CountAllocations([] {
              Eigen::MatrixXd big = Eigen::MatrixXd::Random(50, 50);
              EXPECT_GT(big.norm(), 0.0);
            }),
            0);
}

TEST(TaskHierarchy, RejectsBadInputWithPreciseMessages) {
  const int n = 3;
  const TaskHierarchySolver solver(n, {1, 3});
  auto ws = solver.MakeWorkspace();
  multibody::RobotDynamics d(n);
  d.mass_matrix.setIdentity();
  std::vector<TaskSpec> tasks = {TaskSpec("if", 1, n), TaskSpec("posture", 3, n)};
  tasks[0].jacobian << 1, 0, 0;
  tasks[1].jacobian.setIdentity();
  EXPECT_NO_THROW(solver.Solve(d, tasks, &ws));

  auto expect_message = [&](const std::string& needle) {
    try {
      solver.Solve(d, tasks, &ws);
      ADD_FAILURE() << "no exception, expected one mentioning '" << needle << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  tasks[1].reference_acceleration(1) = std::nan("");
  expect_message("task 'posture'");
  tasks[1].reference_acceleration(1) = 0.0;
  tasks[1].active = false;  // an inactive task may hold anything finite or not
  tasks[1].jacobian(0, 0) = std::nan("");
  EXPECT_NO_THROW(solver.Solve(d, tasks, &ws));
  tasks[1].active = true;
  tasks[1].jacobian(0, 0) = 1.0;
  tasks[0].Resize(2, n);
  expect_message("level 0 (task 'if') must be 1 DOF x 3 joints");
  tasks[0].Resize(1, n);
  d.mass_matrix(0, 0) = -1.0;
  expect_message("not positive definite");
  d.mass_matrix(0, 0) = 1.0;
  d.mass_matrix(0, 1) = 0.5;
  expect_message("not symmetric");
  d.mass_matrix(0, 1) = 0.0;
  EXPECT_THROW(solver.Solve(d, std::span<const TaskSpec>(tasks.data(), 1), &ws),
               std::invalid_argument);
  const TaskHierarchySolver other(n, {2});
  auto wrong = other.MakeWorkspace();
  EXPECT_THROW(solver.Solve(d, tasks, &wrong), std::invalid_argument);
  EXPECT_THROW(TaskHierarchySolver(0, {1}), std::invalid_argument);
  EXPECT_THROW(TaskHierarchySolver(3, {}), std::invalid_argument);
  EXPECT_THROW(TaskHierarchySolver(3, {1, 0}), std::invalid_argument);
  EXPECT_THROW(TaskHierarchySolver(3, {1}, TaskHierarchyOptions{.singular_value_tolerance = -1}),
               std::invalid_argument);
}

TEST(TaskHierarchy, DiagnosticsReportRankAndAchievedAcceleration) {
  // Point mass in 3D: task 1 = x, task 2 = x again (nothing left), task 3 = (y, z).
  const int n = 3;
  multibody::RobotDynamics d(n);
  d.mass_matrix = 2.0 * Eigen::Matrix3d::Identity();
  d.gravity << 0, 0, 19.62;
  std::vector<TaskSpec> tasks = {TaskSpec("x", 1, n), TaskSpec("x_again", 1, n),
                                 TaskSpec("yz", 2, n)};
  tasks[0].jacobian << 1, 0, 0;
  tasks[0].reference_acceleration << 1.5;
  tasks[1].jacobian << 1, 0, 0;
  tasks[1].reference_acceleration << -4.0;  // conflicts with x, must lose
  tasks[2].jacobian << 0, 1, 0, 0, 0, 1;
  tasks[2].reference_acceleration << 0.5, -0.25;
  const TaskHierarchySolver solver(n, {1, 1, 2});
  auto ws = solver.MakeWorkspace();
  solver.Solve(d, tasks, &ws);
  EXPECT_EQ(ws.diagnostics[0].rank, 1);
  EXPECT_EQ(ws.diagnostics[1].rank, 0);
  EXPECT_EQ(ws.diagnostics[2].rank, 2);
  EXPECT_NEAR(ws.diagnostics[0].achieved_acceleration(0), 1.5, 1e-12);
  EXPECT_NEAR(ws.diagnostics[1].achieved_acceleration(0), 1.5, 1e-12);
  EXPECT_NEAR(ws.diagnostics[1].acceleration_error, 5.5, 1e-12);
  EXPECT_NEAR(ws.diagnostics[2].acceleration_error, 0.0, 1e-12);
  EXPECT_TRUE(ws.torque.isApprox(Eigen::Vector3d(3.0, 1.0, -0.5 + 19.62), 1e-12));
}

}  // namespace
}  // namespace dac::control
