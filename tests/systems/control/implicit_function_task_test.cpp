// ImplicitFunctionTask: ports as the header lists them; the block matches the law on the field
// sampled at the tool point (a FieldAtTool fixed from SampleFieldAt, and through a
// FieldAtToolSampler), ‖J_IF‖ = 1 through the block, eq. (15) vs (17) selection, bad inputs name
// the port or the sizes, and closed loops on the planar3 arm [plant → sampler → IF task →
// hierarchy]: a static field from a few points drives f → 0, and with known surface motion and Kd =
// 2√Kp the level-set response is critically damped (where ‖J_f J‖ = 1) while eq. (17) lags the
// moving surface; with the default normalize_level (e = f/‖J_f J‖) it stays critically damped for a
// random field radius R (so ‖J_f J‖ ≠ 1), where the printed e = f overshoots.
#include "dac/systems/control/implicit_function_task.h"

#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <typeinfo>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "block_test_support.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/control/field_at_tool_sampler.h"
#include "dac/systems/control/posture_task.h"
#include "dac/systems/control/task_hierarchy.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/vector_logger.h"

namespace dac::control {
namespace {

using multibody::RobotDynamics;
using systems::Context;

/// The field sampled at the tool point, as FieldAtToolSampler would give it.
FieldAtTool SampleAt(const constraints::ImplicitField& field, const Eigen::Vector3d& x) {
  FieldAtTool at;
  SampleFieldAt(field, x, &at);
  return at;
}

ImplicitFunctionTaskLaw::Parameters Gains(double kp, double kd, bool feed_forward = true) {
  ImplicitFunctionTaskLaw::Parameters p;
  p.kp = kp;
  p.kd = kd;
  p.use_feed_forward = feed_forward;
  return p;
}

RC_GTEST_PROP(ImplicitFunctionTask, JacobianHasUnitNormThroughTheBlock, ()) {
  static const multibody::RobotModel model = test::Planar3();
  const auto qi = *rc::gen::container<std::vector<int>>(3, rc::gen::inRange(-2000, 2001));
  const auto vi = *rc::gen::container<std::vector<int>>(3, rc::gen::inRange(-1000, 1001));
  Eigen::VectorXd q(3), v(3);
  for (int i = 0; i < 3; ++i) {
    q(i) = qi[static_cast<size_t>(i)] * 1e-3;
    v(i) = vi[static_cast<size_t>(i)] * 1e-3;
  }
  const RobotDynamics d = test::DynamicsAt(model, q, v);
  // A few points scattered around the tool, within the radius of effect.
  const auto offsets = *rc::gen::container<std::vector<int>>(10, rc::gen::inRange(-30, 31));
  Eigen::Matrix3Xd points(3, 5);
  for (int k = 0; k < 5; ++k) {
    points.col(k) =
        d.tool_position + Eigen::Vector3d(offsets[2 * k] * 1e-3, offsets[2 * k + 1] * 1e-3, 0.0);
  }
  ImplicitFunctionTask block(3, Gains(100, 20));
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), d);
  block.get_field_at_tool_input_port().FixValue(
      context.get(), SampleAt(test::MakeField(points, 0.05, 0.025), d.tool_position));
  const TaskSpec& task = block.get_task_output_port().Eval(*context);
  RC_ASSERT(task.dimension() == 1);
  RC_ASSERT(task.num_joints() == 3);
  RC_CLASSIFY(task.active);
  if (task.active) RC_ASSERT(std::abs(task.jacobian.norm() - 1.0) < 1e-12);
}

TEST(ImplicitFunctionTask, OutputsMatchTheLawOnTheSampledField) {
  const auto model = test::Planar3();
  const Eigen::Vector3d q(0.3, 0.7, 0.5), v(0.2, -0.4, 0.3);
  const RobotDynamics d = test::DynamicsAt(model, q, v);
  Eigen::Matrix3Xd points(3, 3);
  points << d.tool_position.x() + 0.01, d.tool_position.x() - 0.02, d.tool_position.x(),
      d.tool_position.y() - 0.03, d.tool_position.y() - 0.025, d.tool_position.y() + 0.04, 0, 0, 0;
  const auto field = test::MakeField(points, 0.06, 0.03);
  const auto params = Gains(50, 10);
  ImplicitFunctionTask block(3, params, "if");
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), d);
  block.get_field_at_tool_input_port().FixValue(context.get(), SampleAt(field, d.tool_position));

  // Independently: sample the field, run the law.
  const constraints::FieldSample sample = field.Evaluate(d.tool_position);
  const ImplicitFunctionTaskLaw law(3, params);
  TaskSpec expected = law.MakeTaskSpec("if");
  const ImplicitFunctionTaskState s = law.Compute(sample, d, &expected);
  ASSERT_TRUE(s.active);

  const TaskSpec& task = block.get_task_output_port().Eval(*context);
  EXPECT_EQ(task.name, "if");
  EXPECT_TRUE(task.active);
  EXPECT_TRUE(task.jacobian.isApprox(expected.jacobian, 1e-14));
  EXPECT_NEAR(task.bias_acceleration(0), expected.bias_acceleration(0), 1e-12);
  EXPECT_NEAR(task.reference_acceleration(0), expected.reference_acceleration(0), 1e-12);
  const Eigen::VectorXd& st = block.get_state_output_port().Eval(*context);
  ASSERT_EQ(st.size(), ImplicitFunctionTask::kStateSize);
  EXPECT_DOUBLE_EQ(st(ImplicitFunctionTask::kLevel), s.level);
  EXPECT_DOUBLE_EQ(st(ImplicitFunctionTask::kLevel), field.Value(d.tool_position));
  EXPECT_NEAR(st(ImplicitFunctionTask::kVelocity), s.velocity, 1e-14);
  EXPECT_EQ(st(ImplicitFunctionTask::kDesiredVelocity), 0.0);  // static field
  EXPECT_EQ(st(ImplicitFunctionTask::kActive), 1.0);
  EXPECT_EQ(st(ImplicitFunctionTask::kFeedForward), 0.0);
  // eq. (17) for a static field: ẍ_ref = −Kp f − Kd ẋ_IF.
  EXPECT_NEAR(st(ImplicitFunctionTask::kReferenceAcceleration),
              -params.kp * s.level / s.jacobian_norm - params.kd * s.velocity, 1e-10);
}

TEST(ImplicitFunctionTask, PredictedUsesEq15OnMovingFieldsAndUnpredictedEq17) {
  const auto model = test::Planar3();
  const RobotDynamics d =
      test::DynamicsAt(model, Eigen::Vector3d(0.2, 0.9, 0.4), Eigen::Vector3d(0.1, 0.2, -0.3));
  Eigen::Matrix3Xd points(3, 2);
  points.col(0) = d.tool_position + Eigen::Vector3d(0.02, -0.02, 0.0);
  points.col(1) = d.tool_position + Eigen::Vector3d(-0.01, -0.03, 0.0);
  Eigen::Matrix3Xd velocities(3, 2);
  velocities << 0.05, 0.05, 0.1, 0.1, 0, 0;
  constraints::ImplicitFieldOptions options;
  options.radius = 0.06;
  options.r_min = 0.03;
  const constraints::ImplicitField moving(
      constraints::PointCloud(points, velocities, Eigen::Matrix3Xd(3, 0)), options);

  for (const bool predicted : {true, false}) {
    ImplicitFunctionTaskLaw::Parameters gains = Gains(80, 18, predicted);
    gains.normalize_level = false;  // the printed form, e = f (the law test checks e = f/s)
    ImplicitFunctionTask block(3, gains);
    auto context = block.CreateDefaultContext();
    block.get_dynamics_input_port().FixValue(context.get(), d);
    block.get_field_at_tool_input_port().FixValue(context.get(), SampleAt(moving, d.tool_position));
    const Eigen::VectorXd& st = block.get_state_output_port().Eval(*context);
    EXPECT_EQ(st(ImplicitFunctionTask::kFeedForward), predicted ? 1.0 : 0.0);
    const double f = st(ImplicitFunctionTask::kLevel), xif = st(ImplicitFunctionTask::kVelocity);
    const double xdes = st(ImplicitFunctionTask::kDesiredVelocity);
    const double xdd = st(ImplicitFunctionTask::kDesiredAcceleration);
    const double ref = st(ImplicitFunctionTask::kReferenceAcceleration);
    if (predicted) {
      EXPECT_NE(xdes, 0.0);
      EXPECT_NEAR(ref, xdd - 80 * f + 18 * (xdes - xif), 1e-9);  // eq. (15)
    } else {
      EXPECT_NEAR(ref, -80 * f - 18 * xif, 1e-9);  // eq. (17)
    }
  }
}

TEST(ImplicitFunctionTask, FarFromThePointsTheTaskIsInactive) {
  const auto model = test::Planar3();
  const RobotDynamics d =
      test::DynamicsAt(model, Eigen::Vector3d(0.2, 0.3, 0.4), Eigen::Vector3d::Zero());
  Eigen::Matrix3Xd points(3, 1);
  points.col(0) = d.tool_position + Eigen::Vector3d(0.5, 0.0, 0.0);
  const auto field = test::MakeField(points, 0.05, 0.025);
  ImplicitFunctionTask block(3, Gains(10, 2));
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), d);
  block.get_field_at_tool_input_port().FixValue(context.get(), SampleAt(field, d.tool_position));
  EXPECT_FALSE(block.get_task_output_port().Eval(*context).active);
  const Eigen::VectorXd& st = block.get_state_output_port().Eval(*context);
  EXPECT_DOUBLE_EQ(st(ImplicitFunctionTask::kLevel), field.threshold());
  EXPECT_EQ(st(ImplicitFunctionTask::kActive), 0.0);
  // The port's model value (a default FieldAtTool: f = 0, ∇f = 0) is inactive too.
  block.get_field_at_tool_input_port().FixValue(context.get(), FieldAtTool{});
  EXPECT_FALSE(block.get_task_output_port().Eval(*context).active);
}

TEST(ImplicitFunctionTask, PortsAreAsDocumented) {
  ImplicitFunctionTask block(7, Gains(10, 2));
  ASSERT_EQ(block.num_input_ports(), 2);
  ASSERT_EQ(block.num_output_ports(), 2);
  EXPECT_EQ(block.get_dynamics_input_port().get_name(), "dynamics");
  EXPECT_EQ(block.get_field_at_tool_input_port().get_name(), "field_at_tool");
  EXPECT_EQ(block.get_field_at_tool_input_port()->type_info(), typeid(FieldAtTool));
  EXPECT_EQ(block.get_task_output_port().get_name(), "task");
  EXPECT_EQ(block.get_state_output_port().get_name(), "state");
  EXPECT_EQ(block.get_state_output_port().size(), ImplicitFunctionTask::kStateSize);
  EXPECT_EQ(block.num_continuous_states(), 0);
  EXPECT_EQ(block.num_discrete_state_groups(), 0);
  EXPECT_EQ(block.num_abstract_states(), 0);
  EXPECT_TRUE(block.events().empty());
  EXPECT_EQ(block.num_joints(), 7);
}

TEST(ImplicitFunctionTask, MissingAndMistypedInputsNameThePort) {
  ImplicitFunctionTask block(3, Gains(10, 2));
  block.set_name("if_block");
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(3));
  test::ExpectThrowNaming<std::logic_error>([&] { block.get_task_output_port().Eval(*context); },
                                            {"field_at_tool", "if_block"});
  // The raw field is not what the port carries: it is FieldAtToolSampler's job to sample it.
  test::ExpectThrowNaming<std::logic_error>(
      [&] {
        block.get_field_at_tool_input_port().port().FixValue(context.get(),
                                                             MakeEmptyImplicitField());
      },
      {"field_at_tool"});
}

TEST(ImplicitFunctionTask, DynamicsOfTheWrongSizeThrowNamingTheSizes) {
  ImplicitFunctionTask block(3, Gains(10, 2));
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(7));
  block.get_field_at_tool_input_port().FixValue(
      context.get(), SampleAt(MakeEmptyImplicitField(), Eigen::Vector3d::Zero()));
  try {
    block.get_task_output_port().Eval(*context);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("3x7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ImplicitFunctionTask(0, Gains(1, 1)), std::invalid_argument);
  EXPECT_THROW(ImplicitFunctionTask(3, Gains(-1, 1)), std::invalid_argument);
}

// planar3 plant → sampler (+ field) → IF task over posture damping → hierarchy, closed loop in
// the Simulator; the level is logged from the sampler.
struct ArmLoop {
  std::unique_ptr<systems::Diagram> diagram;
  ImplicitFunctionTask* task = nullptr;
  systems::VectorLogger* level = nullptr;
};

ArmLoop BuildArmLoop(const Eigen::Vector3d& q0, const ImplicitFunctionTaskLaw::Parameters& gains,
                     const constraints::ImplicitField* static_field,
                     std::unique_ptr<test::MovingFieldSource> moving_field) {
  systems::DiagramBuilder b;
  auto* plant = b.AddNamedSystem<test::RobotPlant>("plant", test::Planar3(), q0);
  auto* sampler = b.AddNamedSystem<FieldAtToolSampler>("sampler", 3);
  auto* task = b.AddNamedSystem<ImplicitFunctionTask>("if_task", 3, gains);
  auto* posture = b.AddNamedSystem<PostureTask>("posture", 3, PostureTaskLaw::Parameters{0.0, 4.0});
  TaskHierarchyOptions options;
  auto* hierarchy =
      b.AddNamedSystem<TaskHierarchy>("hierarchy", 3, std::vector<int>{1, 3}, options);
  auto* logger = b.AddNamedSystem<systems::VectorLogger>("level", 1, 1e-3);
  b.Connect(plant->GetOutputPort("dynamics"), sampler->get_dynamics_input_port());
  b.Connect(plant->GetOutputPort("dynamics"), task->get_dynamics_input_port());
  b.Connect(sampler->get_field_at_tool_output_port(), task->get_field_at_tool_input_port());
  b.Connect(plant->GetOutputPort("dynamics"), hierarchy->get_dynamics_input_port());
  b.Connect(plant->GetOutputPort("robot_state"), posture->get_robot_state_input_port());
  b.Connect(task->get_task_output_port(), hierarchy->get_task_input_port(0));
  b.Connect(posture->get_task_output_port(), hierarchy->get_task_input_port(1));
  b.Connect(hierarchy->get_torque_output_port(), plant->GetInputPort("torque"));
  b.Connect(sampler->get_level_set_output_port(), logger->get_input_port());
  b.FixInput(plant->GetInputPort("tool_force"), Eigen::VectorXd(Eigen::Vector3d::Zero()));
  b.FixInput(posture->get_q_desired_input_port(), Eigen::VectorXd(Eigen::Vector3d::Zero()));
  if (moving_field) {
    auto* source = b.AddSystem(std::move(moving_field));
    source->set_name("field");
    b.Connect(source->get_output_port(0), sampler->get_field_input_port());
  } else {
    b.FixInput(sampler->get_field_input_port(), *static_field);
  }
  ArmLoop loop;
  loop.task = task;
  loop.level = logger;
  loop.diagram = b.Build("arm_loop");
  return loop;
}

systems::SimulatorConfig Accurate() {
  systems::SimulatorConfig config;
  config.integrator = systems::IntegratorScheme::kCvodeAdams;
  config.nonlinear_solver = systems::NonlinearSolverType::kFixedPoint;
  config.relative_tolerance = 1e-8;
  config.absolute_tolerance = 1e-10;
  config.progress_bar = false;
  return config;
}

TEST(ImplicitFunctionTask, PlanarArmReachesTheZeroSetOfAStaticFieldFromAFewPoints) {
  const Eigen::Vector3d q0(0.4, 0.6, 0.5);
  const auto model = test::Planar3();
  const RobotDynamics d0 = test::DynamicsAt(model, q0, Eigen::Vector3d::Zero());
  // Five points on a line 7 cm below the tool; R = 10 cm, so the zero set is ~5 cm off the line.
  Eigen::Matrix3Xd points(3, 5);
  for (int k = 0; k < 5; ++k) {
    points.col(k) = d0.tool_position + Eigen::Vector3d(-0.04 + 0.02 * k, -0.07, 0.0);
  }
  const auto field = test::MakeField(points, 0.1, 0.05);
  const double f0 = field.Value(d0.tool_position);
  ASSERT_GT(f0, 0.05);
  ASSERT_LT(f0, field.threshold());
  auto loop = BuildArmLoop(q0, Gains(100, 20), &field, nullptr);
  systems::Simulator sim(*loop.diagram, nullptr, Accurate());
  sim.AdvanceTo(3.0);
  const auto& log = loop.level->GetLog(loop.level->GetMyContextFromRoot(sim.get_context()));
  const double f_end = log.data()(0, log.num_samples() - 1);
  EXPECT_LT(std::abs(f_end), 1e-6 * f0) << "f0 = " << f0;
}

TEST(ImplicitFunctionTask, KnownMotionLevelResponseIsCriticallyDampedWithKdTwoRootKp) {
  // One point moving with known motion; f = T − ψ(r), zero set the sphere r = r_min = R/2, where
  // ‖∇f‖ = |ψ′(R/2)| = 3.0625/R. R is chosen so that s = ‖J_f J‖ = 1 there: then
  // f̈ = −Kp f − Kd ḟ (ImplicitFunctionTaskLaw) and Kd = 2√Kp is critical damping.
  const Eigen::Vector3d q0(0.4, 0.6, 0.5);
  const auto model = test::Planar3();
  const RobotDynamics d0 = test::DynamicsAt(model, q0, Eigen::Vector3d::Zero());
  const Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  const double jn = (d0.tool_jacobian.transpose() * normal).norm();
  const double radius = 3.0625 * jn, r_min = radius / 2;
  constraints::ImplicitFieldOptions options;
  options.radius = radius;
  options.r_min = r_min;
  const double offset = 0.03;  // start 3 cm outside the zero set
  Eigen::Matrix3Xd point(3, 1);
  point.col(0) = d0.tool_position - (r_min + offset) * normal;
  const Eigen::Vector3d amplitude(0.02, 0.03, 0.0);
  const double omega = 3.0;
  const double kp = 400, kd = 2 * std::sqrt(kp);

  auto run = [&](bool predicted, std::vector<double>* times, std::vector<double>* levels) {
    auto loop =
        BuildArmLoop(q0, Gains(kp, kd, predicted), nullptr,
                     std::make_unique<test::MovingFieldSource>(point, amplitude, omega, options));
    systems::Simulator sim(*loop.diagram, nullptr, Accurate());
    sim.AdvanceTo(1.5);
    const auto& log = loop.level->GetLog(loop.level->GetMyContextFromRoot(sim.get_context()));
    times->assign(log.sample_times().data(), log.sample_times().data() + log.num_samples());
    levels->assign(log.data().data(), log.data().data() + log.num_samples());
  };
  std::vector<double> t, f, t17, f17;
  run(true, &t, &f);
  run(false, &t17, &f17);
  const double f0 = f.front();
  ASSERT_GT(f0, 0.0);
  double min_f = f0, late = 0.0, late17 = 0.0;
  for (size_t k = 0; k < f.size(); ++k) {
    min_f = std::min(min_f, f[k]);
    if (t[k] >= 1.0) {
      late = std::max(late, std::abs(f[k]));
      late17 = std::max(late17, std::abs(f17[k]));
    }
  }
  EXPECT_GE(min_f, -0.02 * f0) << "overshoot " << -min_f / f0 * 100 << " %";
  // Critically damped, not sluggish: (1 + ωt) e^{−ωt} at ωt = 6 (t = 0.3 s) is 1.7 %.
  const size_t k03 = static_cast<size_t>(std::lround(0.3 / 1e-3));
  EXPECT_LT(std::abs(f[k03]), 0.05 * f0) << "f(0.3 s) / f0 = " << f[k03] / f0;
  // eq. (15) tracks the moving surface; eq. (17) lags it.
  EXPECT_LT(late, 1e-3 * f0);
  EXPECT_GT(late17, 10 * late);
}

// Runs a rapidcheck property for only `cases` cases (each simulates, so the default 100 would be
// slow); the seed and the other parameters still come from RC_PARAMS, as for RC_GTEST_PROP.
template <typename Testable>
void CheckProperty(Testable&& testable, int cases) {
  rc::detail::TestParams params = rc::detail::configuration().testParams;
  params.maxSuccess = cases;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  rc::detail::TestMetadata metadata;
  metadata.id = std::string(info->test_suite_name()) + "/" + info->name();
  metadata.description = info->name();
  const auto result = rc::detail::checkTestable(std::forward<Testable>(testable), metadata, params);
  if (!result.template is<rc::detail::SuccessResult>()) {
    std::ostringstream message;
    rc::detail::printResultMessage(result, message);
    FAIL() << message.str();
  }
}

/// The known-motion run of KnownMotionLevelResponseIsCriticallyDampedWithKdTwoRootKp with a field
/// of radius R = 3.0625 ‖Jᵀn‖ / s, i.e. ‖J_f J‖ = s on the zero set (s = 1 in that test).
struct KnownMotionRun {
  double f0 = 0.0;          ///< initial level
  double min_f = 0.0;       ///< lowest level reached (overshoot if < 0)
  double f_at_03 = 0.0;     ///< level at t = 0.3 s
  double late_error = 0.0;  ///< max |f| over t ∈ [1, 1.5] s
};

KnownMotionRun RunKnownMotion(double s, double kp, double kd, bool normalize_level) {
  const Eigen::Vector3d q0(0.4, 0.6, 0.5);
  const auto model = test::Planar3();
  const RobotDynamics d0 = test::DynamicsAt(model, q0, Eigen::Vector3d::Zero());
  const Eigen::Vector3d normal = Eigen::Vector3d::UnitY();
  const double jn = (d0.tool_jacobian.transpose() * normal).norm();
  constraints::ImplicitFieldOptions options;
  options.radius = 3.0625 * jn / s;
  options.r_min = options.radius / 2;
  const double offset = 0.03;  // start 3 cm outside the zero set (well inside the support)
  Eigen::Matrix3Xd point(3, 1);
  point.col(0) = d0.tool_position - (options.r_min + offset) * normal;
  ImplicitFunctionTaskLaw::Parameters gains = Gains(kp, kd, true);
  gains.normalize_level = normalize_level;
  auto loop = BuildArmLoop(q0, gains, nullptr,
                           std::make_unique<test::MovingFieldSource>(
                               point, Eigen::Vector3d(0.02, 0.03, 0.0), 3.0, options));
  systems::Simulator sim(*loop.diagram, nullptr, Accurate());
  sim.AdvanceTo(1.5);
  const auto& log = loop.level->GetLog(loop.level->GetMyContextFromRoot(sim.get_context()));
  KnownMotionRun run;
  run.f0 = log.data()(0, 0);
  run.min_f = run.f0;
  for (int k = 0; k < log.num_samples(); ++k) {
    const double t = log.sample_times()(k), f = log.data()(0, k);
    run.min_f = std::min(run.min_f, f);
    if (std::abs(t - 0.3) < 0.5e-3) run.f_at_03 = f;
    if (t >= 1.0) run.late_error = std::max(run.late_error, std::abs(f));
  }
  return run;
}

TEST(ImplicitFunctionTask, NormalizedLevelIsCriticallyDampedWithKdTwoRootKpForARandomFieldRadius) {
  // eq. (15), known motion, e = f/‖J_f J‖: f̈ ≈ −Kp f − Kd ḟ whatever R, so Kd = 2√Kp gives no
  // overshoot (beyond 2 %) for ‖J_f J‖ = s anywhere in [1/4, 4] (R over a 16× range).
  CheckProperty(
      [] {
        const double s = std::pow(2.0, *rc::gen::inRange(-20, 21) / 10.0);
        const double kp = 400, kd = 2 * std::sqrt(kp);
        const KnownMotionRun run = RunKnownMotion(s, kp, kd, /*normalize_level=*/true);
        RC_LOG() << "s = " << s << ", f0 = " << run.f0 << ", min f = " << run.min_f << "\n";
        RC_ASSERT(run.f0 > 0.0);
        RC_ASSERT(run.min_f >= -0.02 * run.f0);
        // Not sluggish either: (1 + ωt) e^{−ωt} at ωt = 6 is 1.7 %.
        RC_ASSERT(std::abs(run.f_at_03) < 0.05 * run.f0);
        RC_ASSERT(run.late_error < 1e-3 * run.f0);  // and it tracks the moving surface
      },
      4);
}

TEST(ImplicitFunctionTask, PrintedLevelErrorNeedsRetunedGainsWhenTheFieldIsSteep) {
  // The same loop with e = f (normalize_level false) where ‖J_f J‖ = 4: f̈ ≈ −4 Kp f − Kd ḟ, so
  // Kd = 2√Kp is a damping ratio of 1/2 (16 % overshoot for a step) — what normalisation fixes.
  const double kp = 400, kd = 2 * std::sqrt(kp);
  const KnownMotionRun printed = RunKnownMotion(4.0, kp, kd, /*normalize_level=*/false);
  EXPECT_LT(printed.min_f, -0.05 * printed.f0) << "min f / f0 = " << printed.min_f / printed.f0;
  const KnownMotionRun normalized = RunKnownMotion(4.0, kp, kd, /*normalize_level=*/true);
  EXPECT_GE(normalized.min_f, -0.02 * normalized.f0);
}

}  // namespace
}  // namespace dac::control
