// BM_HierarchySolve/lwr: TaskHierarchySolver with the three levels of eq. (20) on n = 7
// (IF 1 DOF, tangent 2 DOF, posture 7 DOF), by the null-space basis (the default). Baselines in
// the same binary: BM_HierarchySolveEigen/lwr, the same solve by the eigendecomposition reference
// (HierarchyFactorization::kEigen, what the solver did before the basis); a hand-written
// single-task (3 DOF) operational-space controller with plain Eigen, and the tests' single-task
// reference (tests/systems/control/operational_space_reference.h).
//
// BM_ControlTick/lwr/N: one whole 1 kHz tick of the constrained controller as the real-time loop
// runs it, through HandsOnController (a diagram of blocks): a new q (FixValue) →
// RobotDynamicsEvaluator (LWR model) → dynamics; a static N-point cloud → MetaballField (the
// index is built once, not per tick) → field; the controller's mode and tangent-frame updates
// (UpdateModeAt, what its periodic events do), then the torque: FieldAtToolSampler →
// ImplicitFunctionTask + CartesianTangentTask + PostureTask → the constrained TaskHierarchy →
// ConstraintModeSwitch (the free hierarchy is not computed). Baselines in the same binary:
// BM_ControlTickLaws/lwr/N, the same tick written by hand on the laws with the controller's
// options and order (checked at setup to give the same torque, tick for tick), which separates
// the framework's cost (BM_ControlTickRatio/lwr/N runs the two in turn and reports the median
// ratio); and BM_RobotDynamics/lwr, RobotModel::ComputeDynamics alone at a new q
// each iteration (BM_ControlTickRatio also runs it in turn with the two ticks and reports
// diagram/dynamics, the tick over the dynamics it needs, as the median of each round's ratio).
// BM_MetaballRebuild/N is what a new cloud costs (40 Hz, not per tick). The cloud is a 2.5 mm grid
// (R = 5 mm) under the tool, so a query sees the same few neighbours whatever N.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/control/cartesian_tangent_task_law.h"
#include "dac/systems/control/field_at_tool.h"
#include "dac/systems/control/hands_on_controller.h"
#include "dac/systems/control/implicit_function_task_law.h"
#include "dac/systems/control/mode_switch.h"
#include "dac/systems/control/posture_task_law.h"
#include "dac/systems/control/task_hierarchy_solver.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/robot_dynamics_evaluator.h"
#include "dac/systems/multibody/robot_model.h"
#include "systems/control/operational_space_reference.h"

namespace {

using dac::control::TaskSpec;

dac::multibody::RobotDynamics LwrLikeDynamics() {
  const int n = 7;
  dac::multibody::RobotDynamics d(n);
  const Eigen::MatrixXd m = Eigen::MatrixXd::Random(n, n);
  d.mass_matrix = m * m.transpose() + Eigen::MatrixXd::Identity(n, n);
  d.coriolis.setRandom();
  d.gravity.setRandom();
  d.tool_jacobian.setRandom();
  d.tool_bias_acceleration.setRandom();
  return d;
}

/// BM_HierarchySolve/lwr (default, HierarchyFactorization::kNullSpaceBasis) and its baseline
/// BM_HierarchySolveEigen/lwr (kEigen, the eigendecomposition reference: every level's Λ by a
/// symmetric eigendecomposition, the posture level's 7×7 every tick), the same hierarchy.
void HierarchySolve(benchmark::State& state, dac::control::HierarchyFactorization factorization) {
  const int n = 7;
  const auto d = LwrLikeDynamics();
  std::vector<TaskSpec> tasks = {TaskSpec("if", 1, n), TaskSpec("tangent", 2, n),
                                 TaskSpec("posture", n, n)};
  for (auto& t : tasks) {
    t.jacobian.setRandom();
    t.bias_acceleration.setRandom();
    t.reference_acceleration.setRandom();
  }
  tasks[2].jacobian.setIdentity();
  const dac::control::TaskHierarchySolver solver(n, {1, 2, n}, {.factorization = factorization});
  auto ws = solver.MakeWorkspace();
  for (auto _ : state) {
    solver.Solve(d, tasks, &ws);
    benchmark::DoNotOptimize(ws.torque.data());
    benchmark::ClobberMemory();
  }
}
void BM_HierarchySolve(benchmark::State& state) {
  HierarchySolve(state, dac::control::HierarchyFactorization::kNullSpaceBasis);
}
BENCHMARK(BM_HierarchySolve)->Name("BM_HierarchySolve/lwr");
void BM_HierarchySolveEigen(benchmark::State& state) {
  HierarchySolve(state, dac::control::HierarchyFactorization::kEigen);
}
BENCHMARK(BM_HierarchySolveEigen)->Name("BM_HierarchySolveEigen/lwr");

void BM_SingleTaskOscBaseline(benchmark::State& state) {
  // Hand-written eq. (13)/(18)/(14) for the 3-DOF tool task, preallocated plain Eigen.
  const int n = 7;
  const auto d = LwrLikeDynamics();
  const Eigen::MatrixXd j = d.tool_jacobian;
  const Eigen::Vector3d jdqd = d.tool_bias_acceleration, ref = Eigen::Vector3d::Random();
  Eigen::LLT<Eigen::MatrixXd> llt(n);
  Eigen::MatrixXd ainv_jt(n, 3);
  Eigen::Matrix3d lambda;
  Eigen::MatrixXd jbar(n, 3);
  Eigen::Vector3d force;
  Eigen::VectorXd torque(n);
  for (auto _ : state) {
    llt.compute(d.mass_matrix);
    ainv_jt = j.transpose();
    llt.solveInPlace(ainv_jt);
    lambda = (j * ainv_jt).inverse();
    jbar.noalias() = ainv_jt * lambda;
    force.noalias() = lambda * (ref - jdqd);
    force.noalias() += jbar.transpose() * (d.coriolis + d.gravity);
    torque.noalias() = j.transpose() * force;
    benchmark::DoNotOptimize(torque.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_SingleTaskOscBaseline)->Name("BM_SingleTaskOscBaseline/lwr");

void BM_OperationalSpace(benchmark::State& state) {
  const int n = 7;
  const auto d = LwrLikeDynamics();
  const Eigen::Vector3d ref = Eigen::Vector3d::Random();
  dac::control::test::OperationalSpaceReference osc(n, 3);
  Eigen::VectorXd force(3), torque(n);
  for (auto _ : state) {
    osc.FactorMassMatrix(d.mass_matrix);
    osc.Update(d.tool_jacobian, d.tool_bias_acceleration, d.coriolis, d.gravity);
    osc.ComputeForce(ref, force);
    osc.ComputeTorque(force, torque);
    benchmark::DoNotOptimize(torque.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_OperationalSpace)->Name("BM_OperationalSpace/lwr");

// ---- the whole tick ------------------------------------------------------------------------

using dac::multibody::RobotDynamics;
using dac::multibody::RobotModel;
using dac::multibody::RobotState;

const RobotModel& Lwr() {
  static const RobotModel model = RobotModel::FromUrdfFile(
      std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/lwr4plus.urdf");
  return model;
}

Eigen::VectorXd NominalQ() {
  Eigen::VectorXd q(7);
  q << 0.1, 0.5, -0.2, -1.2, 0.3, 0.6, 0.0;
  return q;
}

/// The configuration of tick k: small motions about the nominal one (the tool stays over the
/// cloud, within reach of its points).
void ConfigurationAt(int k, RobotState* s) {
  static const Eigen::VectorXd q0 = NominalQ();
  for (int j = 0; j < 7; ++j) {
    s->q(j) = q0(j) + 0.001 * std::sin(0.05 * k + 0.5 * j);
    s->v(j) = 0.1 * std::cos(0.05 * k + 0.5 * j);
  }
}

/// N points on a horizontal grid of spacing 2.5 mm, 3 mm under the tool at the nominal q.
dac::constraints::PointCloud CloudUnderTool(int num_points) {
  auto ws = Lwr().MakeWorkspace();
  RobotDynamics d(7);
  Lwr().ComputeDynamics(ws, NominalQ(), Eigen::VectorXd::Zero(7), d);
  const int rows = static_cast<int>(std::lround(4.0 * std::sqrt(num_points / 10.0)));
  const int cols = num_points / rows;
  const double h = 0.0025;
  Eigen::Matrix3Xd p(3, rows * cols);
  int k = 0;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      p.col(k++) =
          d.tool_position + Eigen::Vector3d((i - rows / 2 + 0.5) * h, (j - cols / 2) * h, -0.003);
    }
  }
  return dac::constraints::PointCloud(std::move(p));
}

void BM_RobotDynamics(benchmark::State& state) {
  auto ws = Lwr().MakeWorkspace();
  RobotDynamics d(7);
  RobotState s{NominalQ(), Eigen::VectorXd::Zero(7)};
  int k = 0;
  for (auto _ : state) {
    ConfigurationAt(k++, &s);
    Lwr().ComputeDynamics(ws, s.q, s.v, d);
    benchmark::DoNotOptimize(d.mass_matrix.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_RobotDynamics)->Name("BM_RobotDynamics/lwr");

namespace ctl = dac::control;
namespace sys = dac::systems;

/// The controller's options for the tick: its defaults, except that it never disengages (the
/// tool 3 mm over the grid sits at f ≈ 0.24, above the default f_disengage = 0.1; f ≤ T < 1
/// everywhere), so every tick is a constrained one.
ctl::HandsOnControllerOptions TickOptions() {
  ctl::HandsOnControllerOptions o;
  o.disengage_level = 1.0;
  return o;
}

/// The tick through the controller as a diagram: [robot_state → RobotDynamicsEvaluator →
/// dynamics], [cloud → MetaballField → field], both → HandsOnController (constrained), whose
/// torque is exported. Tick(k): the configuration of tick k, the mode and frame updates of the
/// controller's periodic events (UpdateModeAt), then the torque.
class DiagramTick {
 public:
  DiagramTick(const dac::constraints::PointCloud& cloud, const ctl::HandsOnControllerOptions& o) {
    sys::DiagramBuilder b;
    auto* robot = b.AddNamedSystem<dac::multibody::RobotDynamicsEvaluator>("robot", Lwr());
    auto* metaballs = b.AddNamedSystem<dac::constraints::MetaballField>(
        "metaballs", dac::constraints::ImplicitFieldOptions{});
    auto* controller = b.AddNamedSystem<ctl::HandsOnController>("controller", 7, o);
    state_in_ = b.ExportInput(robot->get_robot_state_input_port(), "robot_state");
    b.ConnectToExportedInput(state_in_, controller->get_robot_state_input_port());
    b.Connect(robot->get_dynamics_output_port(), controller->get_dynamics_input_port());
    b.FixInput(metaballs->get_cloud_input_port(), cloud);
    b.Connect(metaballs->get_field_output_port(), controller->get_field_input_port());
    torque_out_ = b.ExportOutput(controller->get_torque_output_port(), "torque");
    diagram_ = b.Build("control");
    controller_ = controller;
    metaballs_ = metaballs;
    context_ = diagram_->CreateDefaultContext();
    controller_context_ = &controller->GetMyMutableContextFromRoot(context_.get());
    controller->SetMode(controller_context_, ctl::ConstraintMode::kConstrained);
  }
  const Eigen::VectorXd& Tick(int k) {
    ConfigurationAt(k, &state_.get_mutable_value<RobotState>());
    diagram_->get_input_port(state_in_).FixValue(context_.get(), state_);
    controller_->UpdateModeAt(controller_context_);
    return diagram_->get_output_port(torque_out_).Eval(*context_);
  }
  bool Constrained() const {
    return controller_->get_mode_output_port().Eval(*controller_context_)(0) == 1.0;
  }
  bool ImplicitFunctionActive() const {
    return controller_->GetImplicitFunctionState(*controller_context_).active;
  }
  double Level() const {
    return controller_->get_level_set_output_port().Eval(*controller_context_)(0);
  }
  /// "" while constrained with the IF task engaged; otherwise what is wrong.
  std::string Problem() const {
    if (Constrained() && ImplicitFunctionActive()) return "";
    return std::string(Constrained() ? "the IF task is inactive" : "the controller disengaged") +
           " at f = " + std::to_string(Level());
  }
  std::int64_t Rebuilds() const {
    return metaballs_->num_rebuilds(metaballs_->GetMyContextFromRoot(*context_));
  }

 private:
  std::unique_ptr<sys::Diagram> diagram_;
  const ctl::HandsOnController* controller_ = nullptr;
  const dac::constraints::MetaballField* metaballs_ = nullptr;
  std::unique_ptr<sys::Context> context_;
  sys::Context* controller_context_ = nullptr;
  sys::Value<RobotState> state_{RobotState{NominalQ(), Eigen::VectorXd::Zero(7)}};
  int state_in_ = -1, torque_out_ = -1;
};

/// The same tick by hand on the laws, in the controller's order and with its options: the model,
/// one field sample at the tool point, the mode update (ModeSwitch) and the frame update
/// (stored ← the stored frame rotated onto the normal), then the IF task (eq. 15/17), the tangent
/// task from the stored frame with the tool point as target, the posture task, and the eq. (20)
/// hierarchy.
class LawsTick {
 public:
  LawsTick(const dac::constraints::PointCloud& cloud, const ctl::HandsOnControllerOptions& o)
      : field_(cloud, dac::constraints::ImplicitFieldOptions{}),
        switch_(o.engage_level, o.disengage_level),
        if_law_(7, o.implicit_function),
        tangent_law_(7, o.tangent),
        posture_law_(7, o.posture),
        solver_(7, {1, 2, 7}, o.hierarchy),
        ws_(Lwr().MakeWorkspace()),
        hws_(solver_.MakeWorkspace()),
        d_(7),
        s_{NominalQ(), Eigen::VectorXd::Zero(7)},
        q_des_(o.posture_target.size() == 0 ? Eigen::VectorXd::Zero(7) : o.posture_target),
        stored_(o.initial_frame),
        tasks_{if_law_.MakeTaskSpec(), tangent_law_.MakeTaskSpec(), posture_law_.MakeTaskSpec()},
        torque_(Eigen::VectorXd::Zero(7)) {}
  const Eigen::VectorXd& Tick(int k) {
    ConfigurationAt(k, &s_);
    Lwr().ComputeDynamics(ws_, s_.q, s_.v, d_);
    ctl::SampleFieldAt(field_, d_.tool_position, &at_);
    mode_ = switch_.Next(mode_, at_.f);
    ctl::CartesianTangentTaskLaw::UpdateFrame(
        at_.gradient, tangent_law_.parameters().min_gradient_norm, &stored_);
    if_law_.Compute(at_, d_, &tasks_[0]);  // eq. (9)–(11), (15)/(17)
    ctl::TangentFrame frame = stored_;
    tangent_law_.Compute(at_, d_, ctl::TargetAtToolPoint(d_.tool_position), &frame, &tasks_[1]);
    posture_law_.Compute(s_, q_des_, &tasks_[2]);
    solver_.Solve(d_, tasks_, &hws_);  // eq. (20)
    torque_ = hws_.torque;
    return torque_;
  }
  bool Constrained() const { return mode_ == ctl::ConstraintMode::kConstrained; }

 private:
  dac::constraints::ImplicitField field_;
  ctl::ModeSwitch switch_;
  ctl::ImplicitFunctionTaskLaw if_law_;
  ctl::CartesianTangentTaskLaw tangent_law_;
  ctl::PostureTaskLaw posture_law_;
  ctl::TaskHierarchySolver solver_;
  dac::multibody::RobotWorkspace ws_;
  ctl::TaskHierarchyWorkspace hws_;
  RobotDynamics d_;
  RobotState s_;
  Eigen::VectorXd q_des_;
  ctl::FieldAtTool at_;
  ctl::ConstraintMode mode_ = ctl::ConstraintMode::kConstrained;
  ctl::TangentFrame stored_;
  std::vector<TaskSpec> tasks_;
  Eigen::VectorXd torque_;
};

/// Runs both ticks side by side for `ticks` ticks: "" if they gave the same torque every tick
/// (the same arithmetic), else what differed.
std::string LawsVersusDiagram(const dac::constraints::PointCloud& cloud, int ticks) {
  const ctl::HandsOnControllerOptions o = TickOptions();
  DiagramTick diagram(cloud, o);
  LawsTick laws(cloud, o);
  for (int k = 0; k < ticks; ++k) {
    const Eigen::VectorXd a = diagram.Tick(k);
    const Eigen::VectorXd& b = laws.Tick(k);
    if (std::string problem = diagram.Problem(); !problem.empty()) return problem;
    if (!laws.Constrained()) return "the laws' mode switch disengaged";
    if (a != b) {
      return "tick " + std::to_string(k) + ": the laws' torque differs from the diagram's by " +
             std::to_string((a - b).cwiseAbs().maxCoeff()) + " N m";
    }
  }
  return "";
}

void BM_ControlTick(benchmark::State& state) {
  const auto cloud = CloudUnderTool(static_cast<int>(state.range(0)));
  DiagramTick tick(cloud, TickOptions());
  int k = 0;
  tick.Tick(k++);  // builds the field's index once, sizes every buffer
  if (const std::string problem = tick.Problem(); !problem.empty()) {
    state.SkipWithError(problem.c_str());
    return;
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(tick.Tick(k++).data());
    benchmark::ClobberMemory();
  }
  if (const std::string problem = tick.Problem(); !problem.empty()) {
    state.SkipWithError(problem.c_str());
  }
  state.counters["rebuilds"] = static_cast<double>(tick.Rebuilds());
}
BENCHMARK(BM_ControlTick)->Name("BM_ControlTick/lwr")->Arg(1000)->Arg(100000);

void BM_ControlTickLaws(benchmark::State& state) {
  const auto cloud = CloudUnderTool(static_cast<int>(state.range(0)));
  // The laws must compute what the diagram computes, tick for tick.
  if (const std::string problem = LawsVersusDiagram(cloud, 200); !problem.empty()) {
    state.SkipWithError(problem.c_str());
    return;
  }
  LawsTick tick(cloud, TickOptions());
  int k = 0;
  tick.Tick(k++);
  for (auto _ : state) {
    benchmark::DoNotOptimize(tick.Tick(k++).data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ControlTickLaws)->Name("BM_ControlTickLaws/lwr")->Arg(1000)->Arg(100000);

// The two ticks in turn, a batch each, many times over: the counters are the medians of the
// per-turn times (ns per tick) and of their ratio. Sharing every slow or fast phase of a noisy
// machine, the ratio holds where that of the two separate runs above can drift.
/// BM_RobotDynamics's work in the form of a tick: the configuration of tick k, the model's
/// dynamics.
class DynamicsTick {
 public:
  const Eigen::MatrixXd& Tick(int k) {
    ConfigurationAt(k, &s_);
    Lwr().ComputeDynamics(ws_, s_.q, s_.v, d_);
    return d_.mass_matrix;
  }

 private:
  dac::multibody::RobotWorkspace ws_ = Lwr().MakeWorkspace();
  RobotDynamics d_{7};
  RobotState s_{NominalQ(), Eigen::VectorXd::Zero(7)};
};

void BM_ControlTickRatio(benchmark::State& state) {
  const auto cloud = CloudUnderTool(static_cast<int>(state.range(0)));
  DiagramTick diagram(cloud, TickOptions());
  LawsTick laws(cloud, TickOptions());
  DynamicsTick dynamics;
  constexpr int kBatch = 32;
  int kd = 0, kl = 0, ky = 0;
  diagram.Tick(kd++);
  laws.Tick(kl++);
  auto time_batch = [](auto& tick, int* k) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kBatch; ++i) benchmark::DoNotOptimize(tick.Tick((*k)++).data());
    return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start)
               .count() /
           kBatch;
  };
  dynamics.Tick(ky++);
  std::vector<double> d, l, y, ratio, over_dynamics;
  for (auto _ : state) {
    const double td = time_batch(diagram, &kd), tl = time_batch(laws, &kl),
                 ty = time_batch(dynamics, &ky);
    d.push_back(td);
    l.push_back(tl);
    y.push_back(ty);
    ratio.push_back(td / tl);
    over_dynamics.push_back(td / ty);
  }
  if (const std::string problem = diagram.Problem(); !problem.empty()) {
    state.SkipWithError(problem.c_str());
    return;
  }
  auto median = [](std::vector<double> x) {
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
    return x[x.size() / 2];
  };
  state.counters["diagram_ns"] = median(d);
  state.counters["laws_ns"] = median(l);
  state.counters["dynamics_ns"] = median(y);
  state.counters["diagram/laws"] = median(ratio);
  state.counters["diagram/dynamics"] = median(over_dynamics);
}
BENCHMARK(BM_ControlTickRatio)->Name("BM_ControlTickRatio/lwr")->Arg(1000)->Arg(100000);

void BM_MetaballRebuild(benchmark::State& state) {
  // A new cloud of the same size into the existing field (buffers reused): the 40 Hz cost.
  const auto cloud = CloudUnderTool(static_cast<int>(state.range(0)));
  dac::constraints::ImplicitField field(cloud, dac::constraints::ImplicitFieldOptions{});
  for (auto _ : state) {
    field.Rebuild(cloud);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_MetaballRebuild)
    ->Name("BM_MetaballRebuild")
    ->Arg(1000)
    ->Arg(100000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
