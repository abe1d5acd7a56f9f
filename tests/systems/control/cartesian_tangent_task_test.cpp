// CartesianTangentTask: ports, state and events as the header lists them; the outputs are
// CartesianTangentTaskLaw's on the sampled field (random configurations, clouds, targets, gains),
// the frame output is orthonormal with n = ∇f/‖∇f‖, the torque of the task does not depend on
// the tangent basis, the periodic update stores the frame tick by tick in a Simulator run, and
// bad arguments / missing or ill-sized inputs name what is at fault.
#include "dac/systems/control/cartesian_tangent_task.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "block_test_support.h"
#include "control_test_support.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/control/task_hierarchy_solver.h"
#include "dac/systems/framework/diagram_builder.h"

namespace dac::control {
namespace {

using multibody::RobotDynamics;

Eigen::VectorXd Target(const Eigen::Vector3d& x, const Eigen::Vector3d& v,
                       const Eigen::Vector3d& a) {
  Eigen::VectorXd t(9);
  t << x, v, a;
  return t;
}

/// Random dynamics with the tool at a random place and a few points around it (within R), with or
/// without point velocities (known motion).
struct RandomScene {
  RobotDynamics dynamics;
  constraints::ImplicitField field;
};

RandomScene MakeRandomScene(int n) {
  RandomScene s{test::RandomDynamics(n), MakeEmptyImplicitField()};
  s.dynamics.tool_position = test::RandomVector(3);
  s.dynamics.tool_velocity = test::RandomVector(3);
  const int count = *rc::gen::inRange(1, 6);
  Eigen::Matrix3Xd points(3, count);
  for (int k = 0; k < count; ++k)
    points.col(k) = s.dynamics.tool_position + test::RandomVector(3) * 0.03;
  constraints::ImplicitFieldOptions options;
  options.radius = 0.06;
  options.r_min = 0.03;
  if (*rc::gen::arbitrary<bool>()) {
    const Eigen::Matrix3Xd velocities = test::RandomMatrix(3, count);
    s.field = constraints::ImplicitField(
        constraints::PointCloud(points, velocities, Eigen::Matrix3Xd::Zero(3, count)), options);
  } else {
    s.field = constraints::ImplicitField(constraints::PointCloud(points), options);
  }
  return s;
}

TEST(CartesianTangentTask, PortsStateAndEventsAreAsDocumented) {
  CartesianTangentTask block(7, CartesianTangentTaskLaw::Parameters{});
  ASSERT_EQ(block.num_input_ports(), 3);
  ASSERT_EQ(block.num_output_ports(), 2);
  EXPECT_EQ(block.get_dynamics_input_port().get_name(), "dynamics");
  EXPECT_EQ(block.get_field_input_port().get_name(), "field");
  EXPECT_EQ(block.get_field_input_port().get_data_type(), systems::PortDataType::kAbstract);
  EXPECT_EQ(block.get_target_input_port().get_name(), "target");
  EXPECT_EQ(block.get_target_input_port().size(), 9);
  EXPECT_EQ(block.get_task_output_port().get_name(), "task");
  EXPECT_EQ(block.get_frame_output_port().get_name(), "frame");
  EXPECT_EQ(block.get_frame_output_port().size(), 9);
  EXPECT_EQ(block.num_abstract_states(), 1);
  EXPECT_EQ(block.num_continuous_states(), 0);
  EXPECT_EQ(block.frame_update_period(), 1e-3);
  ASSERT_EQ(block.events().size(), 1u);
  EXPECT_EQ(block.events()[0].trigger, systems::EventTrigger::kPeriodic);
  EXPECT_EQ(block.events()[0].action(), systems::EventAction::kUnrestrictedUpdate);
  EXPECT_EQ(block.events()[0].period, 1e-3);
  // frame_update_period = 0: no event, the stored frame is the initial one for good.
  EXPECT_TRUE(CartesianTangentTask(7, CartesianTangentTaskLaw::Parameters{}, 0.0).events().empty());

  const TangentFrame initial = CartesianTangentTask::DefaultInitialFrame();
  EXPECT_TRUE(initial.valid);
  EXPECT_EQ(initial.normal, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(initial.tangent1, Eigen::Vector3d::UnitX());
  EXPECT_EQ(initial.tangent2, Eigen::Vector3d::UnitY());
  auto context = block.CreateDefaultContext();
  EXPECT_EQ(block.GetStoredFrame(*context).tangent1, Eigen::Vector3d::UnitX());
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(7));
  block.get_field_input_port().FixValue(context.get(), MakeEmptyImplicitField());
  block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(9));
  const auto& task = block.get_task_output_port().Eval<TaskSpec>(*context);
  EXPECT_EQ(task.name, "cartesian_tangent");
  EXPECT_EQ(task.dimension(), 2);
  EXPECT_EQ(task.num_joints(), 7);
}

RC_GTEST_PROP(CartesianTangentTask, OutputsAreTheLawOnTheSampledField, ()) {
  const int n = *rc::gen::inRange(2, 8);
  const CartesianTangentTaskLaw::Parameters gains{.kp = *rc::gen::inRange(0, 400) * 1.0,
                                                  .kd = *rc::gen::inRange(0, 40) * 1.0};
  const RandomScene scene = MakeRandomScene(n);
  const Eigen::Vector3d xd = test::RandomVector(3), vd = test::RandomVector(3),
                        ad = test::RandomVector(3);
  CartesianTangentTask block(n, gains);
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), scene.dynamics);
  block.get_field_input_port().FixValue(context.get(), scene.field);
  block.get_target_input_port().FixValue(context.get(), Target(xd, vd, ad));
  const auto& task = block.get_task_output_port().Eval<TaskSpec>(*context);
  const Eigen::VectorXd& frame_out = block.get_frame_output_port().Eval(*context);

  // Independently: sample the field, convert by hand, run the law from the stored frame.
  const constraints::FieldSample raw = scene.field.Evaluate(scene.dynamics.tool_position);
  ImplicitFieldSample sample;
  sample.value = raw.f;
  sample.gradient = raw.gradient;
  sample.hessian = raw.hessian;
  sample.has_motion = raw.has_motion;
  sample.time_derivative = raw.df_dt;
  sample.gradient_time_derivative = raw.dgradient_dt;
  sample.second_time_derivative = raw.d2f_dt2;
  const CartesianTangentTaskLaw law(n, gains);
  TaskSpec expected = law.MakeTaskSpec();
  TangentFrame frame = CartesianTangentTask::DefaultInitialFrame();
  const bool active =
      law.Compute(sample, scene.dynamics, CartesianTarget{xd, vd, ad}, &frame, &expected);
  RC_CLASSIFY(active);
  RC_CLASSIFY(raw.has_motion);
  RC_ASSERT(task.active == active);
  RC_ASSERT(task.jacobian == expected.jacobian);
  RC_ASSERT(task.bias_acceleration == expected.bias_acceleration);
  RC_ASSERT(task.reference_acceleration == expected.reference_acceleration);
  RC_ASSERT(frame_out.segment<3>(0) == frame.normal);
  RC_ASSERT(frame_out.segment<3>(3) == frame.tangent1);
  RC_ASSERT(frame_out.segment<3>(6) == frame.tangent2);
  // The evaluation does not touch the stored frame (only the periodic update does).
  RC_ASSERT(block.GetStoredFrame(*context).tangent1 == Eigen::Vector3d::UnitX());
  if (!active) return;
  // The frame: orthonormal, right-handed, n along ∇f; the rows of J are tᵢᵀ J.
  const Eigen::Vector3d nrm = frame_out.segment<3>(0), t1 = frame_out.segment<3>(3),
                        t2 = frame_out.segment<3>(6);
  RC_ASSERT((nrm - raw.gradient.normalized()).norm() < 1e-12);
  RC_ASSERT(std::abs(t1.norm() - 1.0) < 1e-12);
  RC_ASSERT(std::abs(t1.dot(nrm)) < 1e-12);
  RC_ASSERT((t2 - nrm.cross(t1)).norm() < 1e-12);
  RC_ASSERT((task.jacobian.row(0) - t1.transpose() * scene.dynamics.tool_jacobian).norm() < 1e-12);
  RC_ASSERT((task.jacobian.row(1) - t2.transpose() * scene.dynamics.tool_jacobian).norm() < 1e-12);
  // The reference is the tangential part of the Cartesian PD + feed-forward.
  const Eigen::Vector3d pd = ad + gains.kp * (xd - scene.dynamics.tool_position) +
                             gains.kd * (vd - scene.dynamics.tool_velocity);
  RC_ASSERT(std::abs(task.reference_acceleration(0) - t1.dot(pd)) < 1e-9 * (1 + pd.norm()));
  RC_ASSERT(std::abs(task.reference_acceleration(1) - t2.dot(pd)) < 1e-9 * (1 + pd.norm()));
}

RC_GTEST_PROP(CartesianTangentTask, TorqueDoesNotDependOnTheTangentBasis, ()) {
  // Two blocks whose stored frames differ by a rotation about the normal give the same Γ.
  const int n = 7;
  const RandomScene scene = MakeRandomScene(n);
  const Eigen::Vector3d grad = scene.field.Evaluate(scene.dynamics.tool_position).gradient;
  RC_PRE(grad.norm() > 1e-6);
  const double angle = *rc::gen::inRange(-3141, 3142) * 1e-3;
  TangentFrame a = CartesianTangentTask::DefaultInitialFrame();
  CartesianTangentTaskLaw::UpdateFrame(grad, 1e-9, &a);
  TangentFrame b = a;
  b.tangent1 = std::cos(angle) * a.tangent1 + std::sin(angle) * a.tangent2;
  b.tangent2 = a.normal.cross(b.tangent1);
  const CartesianTangentTaskLaw::Parameters gains{.kp = 50.0, .kd = 10.0};
  const TaskHierarchySolver solver(n, {2});
  std::vector<Eigen::VectorXd> torques;
  for (const TangentFrame& initial : {a, b}) {
    CartesianTangentTask block(n, gains, 1e-3, initial);
    auto context = block.CreateDefaultContext();
    block.get_dynamics_input_port().FixValue(context.get(), scene.dynamics);
    block.get_field_input_port().FixValue(context.get(), scene.field);
    block.get_target_input_port().FixValue(
        context.get(), Target(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0.3, 0.0, -0.1),
                              Eigen::Vector3d(1.0, -1.0, 0.5)));
    auto ws = solver.MakeWorkspace();
    const TaskSpec* tasks[1] = {&block.get_task_output_port().Eval<TaskSpec>(*context)};
    RC_ASSERT(tasks[0]->active);
    solver.Solve(scene.dynamics, std::span<const TaskSpec* const>(tasks, 1), &ws);
    torques.push_back(ws.torque);
  }
  RC_ASSERT((torques[0] - torques[1]).norm() <= 1e-8 * (1.0 + torques[0].norm()));
}

TEST(CartesianTangentTask, FarFromThePointsTheTaskIsInactiveAndTheFrameKept) {
  RobotDynamics d(3);
  d.tool_jacobian.setIdentity();
  d.tool_position = Eigen::Vector3d(1.0, 1.0, 1.0);
  Eigen::Matrix3Xd points(3, 1);
  points.col(0) = Eigen::Vector3d::Zero();
  CartesianTangentTask block(3, CartesianTangentTaskLaw::Parameters{.kp = 10.0, .kd = 1.0});
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), d);
  block.get_field_input_port().FixValue(context.get(), test::MakeField(points, 0.05, 0.025));
  block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Ones(9));
  const auto& task = block.get_task_output_port().Eval<TaskSpec>(*context);
  EXPECT_FALSE(task.active);
  EXPECT_TRUE(task.jacobian.isZero(0));
  EXPECT_TRUE(task.reference_acceleration.isZero(0));
  Eigen::VectorXd expected(9);
  expected << Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY();
  EXPECT_EQ(block.get_frame_output_port().Eval(*context), expected);
}

TEST(CartesianTangentTask, UpdateFrameAtStoresTheCurrentFrame) {
  RobotDynamics d(3);
  d.tool_jacobian.setIdentity();
  d.tool_position = Eigen::Vector3d(0.01, 0.0, 0.02);
  Eigen::Matrix3Xd points(3, 1);
  points.col(0) = Eigen::Vector3d::Zero();
  CartesianTangentTask block(3, CartesianTangentTaskLaw::Parameters{});
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), d);
  block.get_field_input_port().FixValue(context.get(), test::MakeField(points, 0.05, 0.025));
  block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(9));
  const TangentFrame current = block.EvalFrame(*context);
  EXPECT_TRUE((current.normal - d.tool_position.normalized()).norm() < 1e-12);
  EXPECT_NE(block.GetStoredFrame(*context).normal, current.normal);
  block.UpdateFrameAt(context.get());
  EXPECT_EQ(block.GetStoredFrame(*context).normal, current.normal);
  EXPECT_EQ(block.GetStoredFrame(*context).tangent1, current.tangent1);
  // A context of another system is refused by name.
  CartesianTangentTask other(3, CartesianTangentTaskLaw::Parameters{});
  other.set_name("other");
  block.set_name("tangent");
  test::ExpectThrowNaming<std::invalid_argument>([&] { other.EvalFrame(*context); },
                                                 {"EvalFrame", "tangent", "other"});
  test::ExpectThrowNaming<std::invalid_argument>([&] { other.UpdateFrameAt(context.get()); },
                                                 {"UpdateFrameAt"});
}

TEST(CartesianTangentTask, PeriodicUpdateCarriesTheFrameAlongTheSurfaceInASimulation) {
  // The probe swings past one point (off the x–z plane through it), so the normal turns by tens
  // of degrees over the run: the stored frame must have followed it tick by tick (minimal
  // rotation each period), i.e. be UpdateFrame applied at t_k = k·1 ms from the initial frame.
  const double omega = 4.0, amplitude = 0.012, center = 0.0;
  Eigen::Matrix3Xd points(3, 1);
  points.col(0) = Eigen::Vector3d(0.0, 0.0, 0.0);
  const auto field = test::MakeField(points, 0.05, 0.025);
  systems::DiagramBuilder b;
  auto* probe = b.AddNamedSystem<test::ScriptedProbe>("probe", Eigen::Vector2d(0.015, 0.006),
                                                      center, amplitude, omega);
  auto* tangent =
      b.AddNamedSystem<CartesianTangentTask>("tangent", 3, CartesianTangentTaskLaw::Parameters{});
  b.Connect(probe->GetOutputPort("dynamics"), tangent->get_dynamics_input_port());
  b.FixInput(tangent->get_field_input_port(), field);
  b.FixInput(tangent->get_target_input_port(), Eigen::VectorXd(Eigen::VectorXd::Zero(9)));
  const int frame_out = b.ExportOutput(tangent->get_frame_output_port(), "frame");
  auto diagram = b.Build("tangent_loop");
  systems::SimulatorConfig config;
  config.progress_bar = false;
  systems::Simulator sim(*diagram, nullptr, config);
  const double t_end = 0.5005;
  sim.AdvanceTo(t_end);

  TangentFrame expected = CartesianTangentTask::DefaultInitialFrame();
  for (int k = 0; k * 1e-3 <= t_end + 1e-12; ++k) {
    const Eigen::Vector3d x = probe->Position(k * 1e-3);
    ASSERT_TRUE(CartesianTangentTaskLaw::UpdateFrame(field.Evaluate(x).gradient, 1e-9, &expected));
  }
  const TangentFrame& stored =
      tangent->GetStoredFrame(tangent->GetMyContextFromRoot(sim.get_context()));
  EXPECT_LT((stored.normal - expected.normal).norm(), 1e-9);
  EXPECT_LT((stored.tangent1 - expected.tangent1).norm(), 1e-9);
  // The output at t_end uses the stored frame rotated onto the normal at t_end, continuous in n.
  const Eigen::VectorXd& f = diagram->get_output_port(frame_out).Eval(sim.get_context());
  EXPECT_LT((f.segment<3>(3) - expected.tangent1).norm(), 0.05);
  const Eigen::Vector3d n0 = field.Evaluate(probe->Position(0.0)).gradient.normalized();
  EXPECT_LT(stored.normal.dot(n0), std::cos(0.5));  // it did turn, by more than 0.5 rad
}

TEST(CartesianTangentTask, BadConstructionArgumentsNameTheArgument) {
  const CartesianTangentTaskLaw::Parameters ok{};
  test::ExpectThrowNaming<std::invalid_argument>([&] { CartesianTangentTask(0, ok); },
                                                 {"num_joints"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { CartesianTangentTask(3, CartesianTangentTaskLaw::Parameters{.kp = -1.0}); }, {"kp"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { CartesianTangentTask(3, CartesianTangentTaskLaw::Parameters{.kd = std::nan("")}); },
      {"kd"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] {
        CartesianTangentTask(3, CartesianTangentTaskLaw::Parameters{.min_gradient_norm = 0.0});
      },
      {"min_gradient_norm"});
  test::ExpectThrowNaming<std::invalid_argument>([&] { CartesianTangentTask(3, ok, -1e-3); },
                                                 {"frame_update_period"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { CartesianTangentTask(3, ok, std::numeric_limits<double>::infinity()); },
      {"frame_update_period"});
}

TEST(CartesianTangentTask, MissingAndIllSizedInputsNameThePort) {
  CartesianTangentTask block(3, CartesianTangentTaskLaw::Parameters{});
  block.set_name("tangent");
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(3));
  block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(9));
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_task_output_port().Eval<TaskSpec>(*context); }, {"field", "tangent"});
  block.get_field_input_port().FixValue(context.get(), MakeEmptyImplicitField());
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(3)); },
      {"target", "9", "3"});
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_field_input_port().FixValue(context.get(), RobotDynamics(3)); }, {"field"});
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(7));
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { block.get_task_output_port().Eval<TaskSpec>(*context); },
      {"CartesianTangentTaskLaw", "3x7", "3 joints"});
}

}  // namespace
}  // namespace dac::control
