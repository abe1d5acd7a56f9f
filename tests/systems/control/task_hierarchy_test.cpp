// TaskHierarchy block: it is the solver behind ports (same Γ), strict priority holds through the
// block, ports are validated, and a whole control diagram [dynamics + field → FieldAtToolSampler →
// IF task + tangent task + posture task → hierarchy] makes no heap allocation per tick with
// changing dynamics, also with the robot model and the metaball field in the loop [robot_state →
// RobotDynamicsEvaluator, 10³-point cloud → MetaballField] and a new configuration every tick.
#include "dac/systems/control/task_hierarchy.h"

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <Eigen/Cholesky>

#include "allocation_counter.h"
#include "block_test_support.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/control/cartesian_tangent_task.h"
#include "dac/systems/control/field_at_tool_sampler.h"
#include "dac/systems/control/implicit_function_task.h"
#include "dac/systems/control/posture_task.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/robot_dynamics_evaluator.h"

namespace dac::control {
namespace {

using multibody::RobotDynamics;

// Generic (full-rank) random data from a seed: uniform entries in [-1, 1].
struct Random {
  explicit Random(unsigned seed) : engine(seed) {}
  Eigen::MatrixXd Matrix(int rows, int cols) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = u(engine);
    return m;
  }
  RobotDynamics Dynamics(int n) {
    RobotDynamics d(n);
    const Eigen::MatrixXd m = Matrix(n, n);
    d.mass_matrix = m * m.transpose() + 0.2 * Eigen::MatrixXd::Identity(n, n);
    d.coriolis = Matrix(n, 1);
    d.gravity = Matrix(n, 1);
    d.tool_jacobian = Matrix(3, n);
    return d;
  }
  std::vector<TaskSpec> Tasks(const std::vector<int>& dims, int n) {
    std::vector<TaskSpec> tasks;
    for (size_t k = 0; k < dims.size(); ++k) {
      TaskSpec t("t" + std::to_string(k), dims[k], n);
      t.jacobian = Matrix(dims[k], n);
      t.bias_acceleration = Matrix(dims[k], 1);
      t.reference_acceleration = Matrix(dims[k], 1);
      tasks.push_back(std::move(t));
    }
    return tasks;
  }
  std::mt19937 engine;
};

Eigen::VectorXd ForwardDynamics(const RobotDynamics& d, const Eigen::VectorXd& torque) {
  return d.mass_matrix.llt().solve(torque - d.coriolis - d.gravity);
}

double Error(const TaskSpec& t, const Eigen::VectorXd& qdd) {
  return (t.jacobian * qdd + t.bias_acceleration - t.reference_acceleration).norm();
}

RC_GTEST_PROP(TaskHierarchy, StrictPriorityThroughTheBlock, (unsigned seed)) {
  Random random(seed);
  const int n = 7;
  const std::vector<int> dims = {2, 3, n};  // the last level runs out of DOF
  const RobotDynamics d = random.Dynamics(n);
  std::vector<TaskSpec> tasks = random.Tasks(dims, n);
  TaskHierarchy block(n, dims);
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), d);
  for (int k = 0; k < 3; ++k) block.get_task_input_port(k).FixValue(context.get(), tasks[k]);
  const Eigen::VectorXd qdd = ForwardDynamics(d, block.get_torque_output_port().Eval(*context));
  // The two feasible levels are met exactly.
  RC_ASSERT(Error(tasks[0], qdd) < 1e-8);
  RC_ASSERT(Error(tasks[1], qdd) < 1e-8);

  // A new reference for a lower level never changes what a higher level gets.
  const Eigen::VectorXd level0 = tasks[0].jacobian * qdd;
  const Eigen::VectorXd level1 = tasks[1].jacobian * qdd;
  tasks[2].reference_acceleration = random.Matrix(n, 1) * 10.0;
  block.get_task_input_port(2).FixValue(context.get(), tasks[2]);
  const Eigen::VectorXd qdd2 = ForwardDynamics(d, block.get_torque_output_port().Eval(*context));
  RC_ASSERT((tasks[0].jacobian * qdd2 - level0).norm() < 1e-8);
  RC_ASSERT((tasks[1].jacobian * qdd2 - level1).norm() < 1e-8);
  tasks[1].reference_acceleration = random.Matrix(3, 1) * 10.0;
  block.get_task_input_port(1).FixValue(context.get(), tasks[1]);
  const Eigen::VectorXd qdd3 = ForwardDynamics(d, block.get_torque_output_port().Eval(*context));
  RC_ASSERT((tasks[0].jacobian * qdd3 - level0).norm() < 1e-8);
  RC_ASSERT(Error(tasks[1], qdd3) < 1e-8);
}

TEST(TaskHierarchy, TorqueAndDiagnosticsAreTheSolversOwn) {
  const int n = 5;
  const std::vector<int> dims = {1, 2, n};
  Random random(1);
  const RobotDynamics d = random.Dynamics(n);
  const std::vector<TaskSpec> tasks = random.Tasks(dims, n);
  TaskHierarchyOptions options;
  options.compensate_coriolis = false;
  TaskHierarchy block(n, dims, options);
  EXPECT_EQ(block.num_levels(), 3);
  EXPECT_EQ(block.get_input_port(0).get_name(), "dynamics");
  EXPECT_EQ(block.get_input_port(3).get_name(), "task_2");
  EXPECT_EQ(block.get_output_port(0).get_name(), "torque");
  EXPECT_EQ(block.get_output_port(1).get_name(), "diagnostics");
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), d);
  for (int k = 0; k < 3; ++k) block.get_task_input_port(k).FixValue(context.get(), tasks[k]);

  const TaskHierarchySolver solver(n, dims, options);
  auto ws = solver.MakeWorkspace();
  solver.Solve(d, tasks, &ws);
  EXPECT_TRUE(block.get_torque_output_port().Eval(*context).isApprox(ws.torque, 1e-14));
  const TaskHierarchyDiagnostics& diag = block.get_diagnostics_output_port().Eval(*context);
  ASSERT_EQ(diag.levels.size(), 3u);
  EXPECT_TRUE(diag.joint_acceleration.isApprox(ws.joint_acceleration, 1e-14));
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(diag.levels[k].rank, ws.diagnostics[k].rank);
    EXPECT_EQ(diag.levels[k].active, ws.diagnostics[k].active);
    EXPECT_NEAR(diag.levels[k].acceleration_error, ws.diagnostics[k].acceleration_error, 1e-12);
  }
  EXPECT_EQ(diag.levels[2].rank, n - 3);
}

TEST(TaskHierarchy, AnInactiveTaskContributesNothing) {
  const int n = 4;
  Random random(2);
  const RobotDynamics d = random.Dynamics(n);
  std::vector<TaskSpec> tasks = random.Tasks({2, n}, n);
  TaskHierarchy two(n, {2, n}), one(n, {n});
  auto c2 = two.CreateDefaultContext();
  auto c1 = one.CreateDefaultContext();
  tasks[0].active = false;
  two.get_dynamics_input_port().FixValue(c2.get(), d);
  two.get_task_input_port(0).FixValue(c2.get(), tasks[0]);
  two.get_task_input_port(1).FixValue(c2.get(), tasks[1]);
  one.get_dynamics_input_port().FixValue(c1.get(), d);
  one.get_task_input_port(0).FixValue(c1.get(), tasks[1]);
  EXPECT_TRUE(two.get_torque_output_port().Eval(*c2).isApprox(
      one.get_torque_output_port().Eval(*c1), 1e-12));
}

TEST(TaskHierarchy, BadLevelsAndSizesAreReported) {
  TaskHierarchy block(3, {1, 3});
  EXPECT_THROW(block.get_task_input_port(2), std::out_of_range);
  EXPECT_THROW(TaskHierarchy(3, {}), std::invalid_argument);
  EXPECT_THROW(TaskHierarchy(0, {1}), std::invalid_argument);
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), Random(3).Dynamics(3));
  block.get_task_input_port(0).FixValue(context.get(), TaskSpec("wrong", 2, 3));
  block.get_task_input_port(1).FixValue(context.get(), TaskSpec("posture", 3, 3));
  try {
    block.get_torque_output_port().Eval(*context);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wrong"), std::string::npos) << e.what();
  }
}

TEST(TaskHierarchy, ControlDiagramTickAllocatesNothingWithChangingDynamics) {
  const auto model = test::Lwr();
  const int n = model.num_joints();
  Eigen::VectorXd q0(n);
  q0 << 0.1, 0.5, -0.2, -1.2, 0.3, 0.6, 0.0;
  // Dynamics at a few nearby configurations, computed up front (RobotModel is not under test).
  std::vector<RobotDynamics> dynamics;
  std::vector<multibody::RobotState> states;
  for (int k = 0; k < 8; ++k) {
    Eigen::VectorXd q = q0 + 0.002 * Eigen::VectorXd::LinSpaced(n, -1.0, 1.0) * std::sin(k);
    Eigen::VectorXd v = 0.05 * Eigen::VectorXd::LinSpaced(n, 1.0, -1.0) * std::cos(k);
    dynamics.push_back(test::DynamicsAt(model, q, v));
    states.push_back({q, v});
  }
  // A surface patch (2.5 mm spacing, R = 5 mm) just below the tool.
  const Eigen::Vector3d x0 = dynamics[0].tool_position;
  const auto field = test::MakeField(
      test::PatchPoints(x0.x(), x0.y(), x0.z() - 0.004, 0.03, 0.0025), 0.005, 0.0025);

  systems::DiagramBuilder b;
  auto* sampler = b.AddNamedSystem<FieldAtToolSampler>("sampler", n);
  auto* if_task = b.AddNamedSystem<ImplicitFunctionTask>(
      "if", n, ImplicitFunctionTaskLaw::Parameters{.kp = 100.0, .kd = 20.0});
  auto* tangent =
      b.AddNamedSystem<CartesianTangentTask>("tangent", n, CartesianTangentTaskLaw::Parameters{});
  auto* posture = b.AddNamedSystem<PostureTask>("posture", n, PostureTaskLaw::Parameters{0.0, 5.0});
  auto* hierarchy = b.AddNamedSystem<TaskHierarchy>("hierarchy", n, std::vector<int>{1, 2, n});
  const int dyn = b.ExportInput(sampler->get_dynamics_input_port(), "dynamics");
  b.ConnectToExportedInput(dyn, if_task->get_dynamics_input_port());
  b.ConnectToExportedInput(dyn, tangent->get_dynamics_input_port());
  b.ConnectToExportedInput(dyn, hierarchy->get_dynamics_input_port());
  const int st = b.ExportInput(posture->get_robot_state_input_port(), "robot_state");
  b.FixInput(sampler->get_field_input_port(), field);
  b.Connect(sampler->get_field_at_tool_output_port(), if_task->get_field_at_tool_input_port());
  b.Connect(sampler->get_field_at_tool_output_port(), tangent->get_field_at_tool_input_port());
  b.FixInput(tangent->get_target_input_port(), Eigen::VectorXd(Eigen::VectorXd::Zero(9)));
  b.FixInput(posture->get_q_desired_input_port(), Eigen::VectorXd(Eigen::VectorXd::Zero(n)));
  b.Connect(if_task->get_task_output_port(), hierarchy->get_task_input_port(0));
  b.Connect(tangent->get_task_output_port(), hierarchy->get_task_input_port(1));
  b.Connect(posture->get_task_output_port(), hierarchy->get_task_input_port(2));
  const int torque = b.ExportOutput(hierarchy->get_torque_output_port(), "torque");
  const int level = b.ExportOutput(sampler->get_level_set_output_port(), "level_set");
  auto diagram = b.Build("control");
  auto context = diagram->CreateDefaultContext();
  systems::Context& tangent_context = tangent->GetMyMutableContextFromRoot(context.get());

  systems::Value<RobotDynamics> dyn_value(dynamics[0]);
  systems::Value<multibody::RobotState> state_value(states[0]);
  auto tick = [&](int k) {
    dyn_value.get_mutable_value<RobotDynamics>() = dynamics[static_cast<size_t>(k % 8)];
    state_value.get_mutable_value<multibody::RobotState>() = states[static_cast<size_t>(k % 8)];
    diagram->get_input_port(dyn).FixValue(context.get(), dyn_value);
    diagram->get_input_port(st).FixValue(context.get(), state_value);
    const double tau0 = diagram->get_output_port(torque).Eval(*context)(0);
    tangent->UpdateFrameAt(&tangent_context);  // what the periodic frame update does
    return tau0;
  };
  tick(0);  // first evaluation sizes everything
  const auto& level_set = diagram->get_output_port(level).Eval(*context);
  ASSERT_LT(level_set(0), field.threshold());  // the IF task is engaged
  std::vector<double> torques(64);
  const long allocations = test::CountAllocations([&] {
    for (int k = 1; k <= 64; ++k) torques[static_cast<size_t>(k - 1)] = tick(k);
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_NE(torques[0], torques[1]);  // the ticks did compute
  EXPECT_TRUE(if_task->get_task_output_port().Eval(if_task->GetMyContextFromRoot(*context)).active);
}

/// 40 × 25 = 1000 points on a horizontal grid (spacing h) centred on (cx, cy) at height z0.
Eigen::Matrix3Xd Grid1000(double cx, double cy, double z0, double h) {
  Eigen::Matrix3Xd p(3, 1000);
  int k = 0;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 25; ++j) {
      p.col(k++) = Eigen::Vector3d(cx + (i - 19.5) * h, cy + (j - 12) * h, z0);
    }
  }
  return p;
}

TEST(TaskHierarchy, FullControllerTickFromRobotStateAndCloudAllocatesNothing) {
  // The whole tick of eq. (20) as the real-time loop runs it: a new q (FixValue) → robot model →
  // dynamics; a static 10³-point cloud → metaball field (built once) → sampled at the tool; IF +
  // tangent + posture tasks → hierarchy → torque; then the tangent frame's periodic update.
  const auto model = test::Lwr();
  const int n = model.num_joints();
  Eigen::VectorXd q0(n);
  q0 << 0.1, 0.5, -0.2, -1.2, 0.3, 0.6, 0.0;
  const Eigen::Vector3d x0 = test::DynamicsAt(model, q0, Eigen::VectorXd::Zero(n)).tool_position;
  constraints::ImplicitFieldOptions field_options;  // R = 5 mm, r_min = 2.5 mm
  const constraints::PointCloud cloud(Grid1000(x0.x(), x0.y(), x0.z() - 0.003, 0.0025));

  systems::DiagramBuilder b;
  auto* robot = b.AddNamedSystem<multibody::RobotDynamicsEvaluator>("robot", model);
  auto* metaballs = b.AddNamedSystem<constraints::MetaballField>("metaballs", field_options);
  auto* sampler = b.AddNamedSystem<FieldAtToolSampler>("sampler", n);
  auto* if_task = b.AddNamedSystem<ImplicitFunctionTask>(
      "if", n, ImplicitFunctionTaskLaw::Parameters{.kp = 100.0, .kd = 20.0});
  auto* tangent =
      b.AddNamedSystem<CartesianTangentTask>("tangent", n, CartesianTangentTaskLaw::Parameters{});
  auto* posture = b.AddNamedSystem<PostureTask>("posture", n, PostureTaskLaw::Parameters{0.0, 5.0});
  auto* hierarchy = b.AddNamedSystem<TaskHierarchy>("hierarchy", n, std::vector<int>{1, 2, n});
  const int st = b.ExportInput(robot->get_robot_state_input_port(), "robot_state");
  b.ConnectToExportedInput(st, posture->get_robot_state_input_port());
  b.Connect(robot->get_dynamics_output_port(), sampler->get_dynamics_input_port());
  b.Connect(robot->get_dynamics_output_port(), if_task->get_dynamics_input_port());
  b.Connect(robot->get_dynamics_output_port(), tangent->get_dynamics_input_port());
  b.Connect(robot->get_dynamics_output_port(), hierarchy->get_dynamics_input_port());
  b.FixInput(metaballs->get_cloud_input_port(), cloud);
  b.Connect(metaballs->get_field_output_port(), sampler->get_field_input_port());
  b.Connect(sampler->get_field_at_tool_output_port(), if_task->get_field_at_tool_input_port());
  b.Connect(sampler->get_field_at_tool_output_port(), tangent->get_field_at_tool_input_port());
  b.FixInput(tangent->get_target_input_port(), Eigen::VectorXd(Eigen::VectorXd::Zero(9)));
  b.FixInput(posture->get_q_desired_input_port(), Eigen::VectorXd(Eigen::VectorXd::Zero(n)));
  b.Connect(if_task->get_task_output_port(), hierarchy->get_task_input_port(0));
  b.Connect(tangent->get_task_output_port(), hierarchy->get_task_input_port(1));
  b.Connect(posture->get_task_output_port(), hierarchy->get_task_input_port(2));
  const int torque = b.ExportOutput(hierarchy->get_torque_output_port(), "torque");
  auto diagram = b.Build("control");
  auto context = diagram->CreateDefaultContext();
  systems::Context& tangent_context = tangent->GetMyMutableContextFromRoot(context.get());
  const systems::Context& if_context = if_task->GetMyContextFromRoot(*context);

  systems::Value<multibody::RobotState> state_value(
      multibody::RobotState{q0, Eigen::VectorXd::Zero(n)});
  const Eigen::VectorXd phase = Eigen::VectorXd::LinSpaced(n, 0.0, 3.0);
  int active_ticks = 0;
  auto tick = [&](int k) {
    auto& s = state_value.get_mutable_value<multibody::RobotState>();
    for (int j = 0; j < n; ++j) {
      s.q(j) = q0(j) + 0.001 * std::sin(0.05 * k + phase(j));
      s.v(j) = 0.1 * std::cos(0.05 * k + phase(j));
    }
    diagram->get_input_port(st).FixValue(context.get(), state_value);
    const double tau0 = diagram->get_output_port(torque).Eval(*context)(0);
    if (if_task->get_task_output_port().Eval(if_context).active) ++active_ticks;
    tangent->UpdateFrameAt(&tangent_context);  // what the periodic frame update does
    return tau0;
  };
  for (int k = 0; k < 10; ++k) tick(k);  // warm-up sizes everything
  active_ticks = 0;
  std::vector<double> torques(1000);
  const long allocations = test::CountAllocations([&] {
    for (int k = 0; k < 1000; ++k) torques[static_cast<size_t>(k)] = tick(10 + k);
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(active_ticks, 1000);  // the tool stayed within reach of the cloud
  EXPECT_NE(torques[0], torques[1]);
  EXPECT_EQ(metaballs->num_rebuilds(metaballs->GetMyContextFromRoot(*context)), 1);
}

}  // namespace
}  // namespace dac::control
