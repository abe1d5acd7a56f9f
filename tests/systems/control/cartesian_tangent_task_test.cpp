// CartesianTangentTask: ports, state and events as the header lists them (an initialization
// update and a periodic one; no target input with CartesianTargetSource::kToolPoint); the outputs
// are CartesianTangentTaskLaw's on the field sampled at the tool point (random configurations,
// clouds, targets, gains), with the tool point as target for kToolPoint; the frame output is
// orthonormal with n = ∇f/‖∇f‖; the "frame" cache entry is invalidated by the sample and the
// stored frame but not by the dynamics; the torque of the task does not depend on the tangent
// basis; the initialization update stores the frame at the start and the periodic update tick by
// tick in a Simulator run [probe → sampler → tangent task]; and bad arguments / missing, mistyped
// or ill-sized inputs name what is at fault.
#include "dac/systems/control/cartesian_tangent_task.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "block_test_support.h"
#include "control_test_support.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/control/field_at_tool_sampler.h"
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

FieldAtTool SampleAt(const constraints::ImplicitField& field, const Eigen::Vector3d& x) {
  FieldAtTool at;
  SampleFieldAt(field, x, &at);
  return at;
}

/// The index of the block's cache entry of that name.
int CacheIndex(const systems::LeafSystem& block, const std::string& name) {
  for (int i = 0; i < block.num_cache_entries(); ++i) {
    if (block.cache_entry(i).name == name) return i;
  }
  ADD_FAILURE() << "no cache entry '" << name << "'";
  return -1;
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
  EXPECT_EQ(block.target_source(), CartesianTargetSource::kInput);
  EXPECT_EQ(block.get_dynamics_input_port().get_name(), "dynamics");
  EXPECT_EQ(block.get_field_at_tool_input_port().get_name(), "field_at_tool");
  EXPECT_EQ(block.get_field_at_tool_input_port()->get_data_type(),
            systems::PortDataType::kAbstract);
  EXPECT_EQ(block.get_field_at_tool_input_port()->type_info(), typeid(FieldAtTool));
  EXPECT_EQ(block.get_target_input_port().get_name(), "target");
  EXPECT_EQ(block.get_target_input_port().size(), 9);
  EXPECT_EQ(block.get_task_output_port().get_name(), "task");
  EXPECT_EQ(block.get_frame_output_port().get_name(), "frame");
  EXPECT_EQ(block.get_frame_output_port().size(), 9);
  EXPECT_EQ(block.num_abstract_states(), 1);
  EXPECT_EQ(block.num_continuous_states(), 0);
  EXPECT_EQ(block.frame_update_period(), 1e-3);
  EXPECT_TRUE(block.witnesses().empty());
  int initialization = 0, periodic = 0;
  for (const systems::EventDeclaration& e : block.events()) {
    EXPECT_EQ(e.action(), systems::EventAction::kUnrestrictedUpdate);
    if (e.trigger == systems::EventTrigger::kInitialization) ++initialization;
    if (e.trigger == systems::EventTrigger::kPeriodic) {
      ++periodic;
      EXPECT_EQ(e.period, 1e-3);
      EXPECT_EQ(e.offset, 0.0);
    }
  }
  EXPECT_EQ(block.events().size(), 2u);
  EXPECT_EQ(initialization, 1);
  EXPECT_EQ(periodic, 1);
  // frame_update_period = 0: the initialization update only; the frame stored at the start is
  // then the one for good.
  const CartesianTangentTask once(7, CartesianTangentTaskLaw::Parameters{}, 0.0);
  ASSERT_EQ(once.events().size(), 1u);
  EXPECT_EQ(once.events()[0].trigger, systems::EventTrigger::kInitialization);

  const TangentFrame initial = CartesianTangentTask::DefaultInitialFrame();
  EXPECT_TRUE(initial.valid);
  EXPECT_EQ(initial.normal, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(initial.tangent1, Eigen::Vector3d::UnitX());
  EXPECT_EQ(initial.tangent2, Eigen::Vector3d::UnitY());
  auto context = block.CreateDefaultContext();
  EXPECT_EQ(block.GetStoredFrame(*context).tangent1, Eigen::Vector3d::UnitX());
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(7));
  block.get_field_at_tool_input_port().FixValue(
      context.get(), SampleAt(MakeEmptyImplicitField(), Eigen::Vector3d::Zero()));
  block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(9));
  const TaskSpec& task = block.get_task_output_port().Eval(*context);
  EXPECT_EQ(task.name, "cartesian_tangent");
  EXPECT_EQ(task.dimension(), 2);
  EXPECT_EQ(task.num_joints(), 7);

  // kToolPoint: no target input; asking for it names the block and the option.
  CartesianTangentTask tool_point(7, CartesianTangentTaskLaw::Parameters{}, 1e-3,
                                  CartesianTangentTask::DefaultInitialFrame(),
                                  CartesianTargetSource::kToolPoint);
  tool_point.set_name("tangent_at_tool");
  EXPECT_EQ(tool_point.target_source(), CartesianTargetSource::kToolPoint);
  ASSERT_EQ(tool_point.num_input_ports(), 2);
  EXPECT_EQ(tool_point.get_input_port(0).get_name(), "dynamics");
  EXPECT_EQ(tool_point.get_input_port(1).get_name(), "field_at_tool");
  test::ExpectThrowNaming<std::logic_error>([&] { tool_point.get_target_input_port(); },
                                            {"tangent_at_tool", "target", "kToolPoint"});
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
  block.get_field_at_tool_input_port().FixValue(
      context.get(), SampleAt(scene.field, scene.dynamics.tool_position));
  block.get_target_input_port().FixValue(context.get(), Target(xd, vd, ad));
  const TaskSpec& task = block.get_task_output_port().Eval(*context);
  const Eigen::VectorXd& frame_out = block.get_frame_output_port().Eval(*context);

  // Independently: sample the field, run the law from the stored frame.
  const constraints::FieldSample sample = scene.field.Evaluate(scene.dynamics.tool_position);
  const CartesianTangentTaskLaw law(n, gains);
  TaskSpec expected = law.MakeTaskSpec();
  TangentFrame frame = CartesianTangentTask::DefaultInitialFrame();
  const bool active =
      law.Compute(sample, scene.dynamics, CartesianTarget{xd, vd, ad}, &frame, &expected);
  RC_CLASSIFY(active);
  RC_CLASSIFY(sample.has_motion);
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
  RC_ASSERT((nrm - sample.gradient.normalized()).norm() < 1e-12);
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

RC_GTEST_PROP(CartesianTangentTask, ToolPointTargetIsTheLawWithTheToolAsTarget, ()) {
  // kToolPoint: x_des = x, ẋ_des = ẍ_des = 0, so ẍ_ref = −Kd tᵢ·ẋ and Kp has no effect.
  const int n = *rc::gen::inRange(2, 8);
  const CartesianTangentTaskLaw::Parameters gains{.kp = *rc::gen::inRange(0, 400) * 1.0,
                                                  .kd = *rc::gen::inRange(0, 40) * 1.0};
  const RandomScene scene = MakeRandomScene(n);
  CartesianTangentTask block(n, gains, 1e-3, CartesianTangentTask::DefaultInitialFrame(),
                             CartesianTargetSource::kToolPoint);
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), scene.dynamics);
  const FieldAtTool at = SampleAt(scene.field, scene.dynamics.tool_position);
  block.get_field_at_tool_input_port().FixValue(context.get(), at);
  const TaskSpec& task = block.get_task_output_port().Eval(*context);

  const CartesianTangentTaskLaw law(n, gains);
  TaskSpec expected = law.MakeTaskSpec();
  TangentFrame frame = CartesianTangentTask::DefaultInitialFrame();
  const bool active = law.Compute(
      at, scene.dynamics, TargetAtToolPoint(scene.dynamics.tool_position), &frame, &expected);
  RC_CLASSIFY(active);
  RC_ASSERT(task.active == active);
  RC_ASSERT(task.jacobian == expected.jacobian);
  RC_ASSERT(task.bias_acceleration == expected.bias_acceleration);
  RC_ASSERT(task.reference_acceleration == expected.reference_acceleration);
  if (!active) return;
  const Eigen::Vector3d damping = -gains.kd * scene.dynamics.tool_velocity;
  RC_ASSERT(std::abs(task.reference_acceleration(0) - frame.tangent1.dot(damping)) <
            1e-12 * (1 + damping.norm()));
  RC_ASSERT(std::abs(task.reference_acceleration(1) - frame.tangent2.dot(damping)) <
            1e-12 * (1 + damping.norm()));
}

TEST(CartesianTangentTask, FrameCacheEntryFollowsTheSampleAndTheStoredFrameOnly) {
  RobotDynamics d(3);
  d.tool_jacobian.setIdentity();
  d.tool_position = Eigen::Vector3d(0.01, 0.0, 0.02);
  Eigen::Matrix3Xd points(3, 1);
  points.col(0) = Eigen::Vector3d::Zero();
  const auto field = test::MakeField(points, 0.05, 0.025);
  CartesianTangentTask block(3, CartesianTangentTaskLaw::Parameters{});
  const int entry = CacheIndex(block, "frame");
  ASSERT_GE(entry, 0);
  EXPECT_EQ(block.cache_entry(entry).model->type_info(), typeid(TangentFrame));
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), d);
  block.get_field_at_tool_input_port().FixValue(context.get(), SampleAt(field, d.tool_position));
  block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(9));
  EXPECT_FALSE(context->is_cache_entry_valid(entry));
  const TangentFrame* first = &block.EvalFrame(*context);
  EXPECT_TRUE(context->is_cache_entry_valid(entry));
  EXPECT_EQ(&block.EvalFrame(*context), first);  // the cached value, not a recomputation
  // New dynamics (same sample): the frame does not depend on them.
  d.tool_velocity = Eigen::Vector3d(0.1, 0.2, 0.3);
  block.get_dynamics_input_port().FixValue(context.get(), d);
  EXPECT_TRUE(context->is_cache_entry_valid(entry));
  // A new sample: recomputed, along the new normal.
  const Eigen::Vector3d x2(0.0, 0.015, 0.015);
  block.get_field_at_tool_input_port().FixValue(context.get(), SampleAt(field, x2));
  EXPECT_FALSE(context->is_cache_entry_valid(entry));
  EXPECT_LT((block.EvalFrame(*context).normal - x2.normalized()).norm(), 1e-12);
  // Storing the frame changes the state: recomputed (from the new stored frame, the same frame).
  block.UpdateFrameAt(context.get());
  EXPECT_FALSE(context->is_cache_entry_valid(entry));
  EXPECT_LT((block.EvalFrame(*context).tangent1 - block.GetStoredFrame(*context).tangent1).norm(),
            1e-15);
  // The frame output is the cache entry's frame.
  const Eigen::VectorXd& out = block.get_frame_output_port().Eval(*context);
  EXPECT_EQ(out.segment<3>(0), block.EvalFrame(*context).normal);
  EXPECT_EQ(out.segment<3>(3), block.EvalFrame(*context).tangent1);
  EXPECT_EQ(out.segment<3>(6), block.EvalFrame(*context).tangent2);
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
    block.get_field_at_tool_input_port().FixValue(
        context.get(), SampleAt(scene.field, scene.dynamics.tool_position));
    block.get_target_input_port().FixValue(
        context.get(), Target(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0.3, 0.0, -0.1),
                              Eigen::Vector3d(1.0, -1.0, 0.5)));
    auto ws = solver.MakeWorkspace();
    const TaskSpec* tasks[1] = {&block.get_task_output_port().Eval(*context)};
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
  block.get_field_at_tool_input_port().FixValue(
      context.get(), SampleAt(test::MakeField(points, 0.05, 0.025), d.tool_position));
  block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Ones(9));
  const TaskSpec& task = block.get_task_output_port().Eval(*context);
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
  block.get_field_at_tool_input_port().FixValue(
      context.get(), SampleAt(test::MakeField(points, 0.05, 0.025), d.tool_position));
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
  // rotation each period), i.e. be UpdateFrame applied at t_k = k·1 ms from the initial frame
  // (at t = 0 twice: the initialization update, then the periodic one).
  const double omega = 4.0, amplitude = 0.012, center = 0.0;
  Eigen::Matrix3Xd points(3, 1);
  points.col(0) = Eigen::Vector3d(0.0, 0.0, 0.0);
  const auto field = test::MakeField(points, 0.05, 0.025);
  systems::DiagramBuilder b;
  auto* probe = b.AddNamedSystem<test::ScriptedProbe>("probe", Eigen::Vector2d(0.015, 0.006),
                                                      center, amplitude, omega);
  auto* sampler = b.AddNamedSystem<FieldAtToolSampler>("sampler", 3);
  auto* tangent =
      b.AddNamedSystem<CartesianTangentTask>("tangent", 3, CartesianTangentTaskLaw::Parameters{});
  b.Connect(probe->GetOutputPort("dynamics"), sampler->get_dynamics_input_port());
  b.Connect(probe->GetOutputPort("dynamics"), tangent->get_dynamics_input_port());
  b.FixInput(sampler->get_field_input_port(), field);
  b.Connect(sampler->get_field_at_tool_output_port(), tangent->get_field_at_tool_input_port());
  b.FixInput(tangent->get_target_input_port(), Eigen::VectorXd(Eigen::VectorXd::Zero(9)));
  const int frame_out = b.ExportOutput(tangent->get_frame_output_port(), "frame");
  auto diagram = b.Build("tangent_loop");
  systems::SimulatorConfig config;
  config.progress_bar = false;
  systems::Simulator sim(*diagram, nullptr, config);
  const double t_end = 0.5005;
  sim.AdvanceTo(t_end);

  TangentFrame expected = CartesianTangentTask::DefaultInitialFrame();
  ASSERT_TRUE(CartesianTangentTaskLaw::UpdateFrame(field.Evaluate(probe->Position(0.0)).gradient,
                                                   1e-9,
                                                   &expected));  // the initialization update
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

TEST(CartesianTangentTask, InitializationStoresTheFrameAtTheStart) {
  // frame_update_period = 0: only the initialization update runs, so the stored frame is the
  // initial one rotated onto the normal at t = 0, whatever happens afterwards.
  Eigen::Matrix3Xd points(3, 1);
  points.col(0) = Eigen::Vector3d::Zero();
  const auto field = test::MakeField(points, 0.05, 0.025);
  systems::DiagramBuilder b;
  auto* probe = b.AddNamedSystem<test::ScriptedProbe>("probe", Eigen::Vector2d(0.015, 0.006), 0.0,
                                                      0.012, 4.0);
  auto* sampler = b.AddNamedSystem<FieldAtToolSampler>("sampler", 3);
  auto* tangent = b.AddNamedSystem<CartesianTangentTask>(
      "tangent", 3, CartesianTangentTaskLaw::Parameters{}, 0.0,
      CartesianTangentTask::DefaultInitialFrame(), CartesianTargetSource::kToolPoint);
  b.Connect(probe->GetOutputPort("dynamics"), sampler->get_dynamics_input_port());
  b.Connect(probe->GetOutputPort("dynamics"), tangent->get_dynamics_input_port());
  b.FixInput(sampler->get_field_input_port(), field);
  b.Connect(sampler->get_field_at_tool_output_port(), tangent->get_field_at_tool_input_port());
  b.ExportOutput(tangent->get_task_output_port(), "task");
  auto diagram = b.Build("tangent_once");
  systems::SimulatorConfig config;
  config.progress_bar = false;
  systems::Simulator sim(*diagram, nullptr, config);
  const auto stored = [&]() -> const TangentFrame& {
    return tangent->GetStoredFrame(tangent->GetMyContextFromRoot(sim.get_context()));
  };
  EXPECT_EQ(stored().normal, Eigen::Vector3d::UnitZ());  // before: the initial frame
  sim.Initialize();
  TangentFrame expected = CartesianTangentTask::DefaultInitialFrame();
  ASSERT_TRUE(CartesianTangentTaskLaw::UpdateFrame(field.Evaluate(probe->Position(0.0)).gradient,
                                                   1e-9, &expected));
  EXPECT_EQ(stored().normal, expected.normal);
  EXPECT_EQ(stored().tangent1, expected.tangent1);
  EXPECT_NE(stored().normal, Eigen::Vector3d::UnitZ());
  sim.AdvanceTo(0.3);
  EXPECT_EQ(stored().normal, expected.normal);  // no periodic update
  EXPECT_EQ(stored().tangent1, expected.tangent1);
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
  test::ExpectThrowNaming<std::logic_error>([&] { block.get_task_output_port().Eval(*context); },
                                            {"field_at_tool", "tangent"});
  test::ExpectThrowNaming<std::logic_error>([&] { block.EvalFrame(*context); },
                                            {"field_at_tool", "tangent"});
  block.get_field_at_tool_input_port().FixValue(
      context.get(), SampleAt(MakeEmptyImplicitField(), Eigen::Vector3d::Zero()));
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(3)); },
      {"target", "9", "3"});
  // The raw field (or anything but a FieldAtTool) is refused naming the port.
  test::ExpectThrowNaming<std::logic_error>(
      [&] {
        block.get_field_at_tool_input_port().port().FixValue(context.get(),
                                                             MakeEmptyImplicitField());
      },
      {"field_at_tool"});
  test::ExpectThrowNaming<std::logic_error>(
      [&] {
        block.get_field_at_tool_input_port().port().FixValue(context.get(), RobotDynamics(3));
      },
      {"field_at_tool"});
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(7));
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { block.get_task_output_port().Eval(*context); },
      {"CartesianTangentTaskLaw", "3x7", "3 joints"});
}

}  // namespace
}  // namespace dac::control
