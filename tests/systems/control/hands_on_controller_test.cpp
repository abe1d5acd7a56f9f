// HandsOnController (§IV.B): ports, state, witnesses and events as the header lists them; free
// mode is eq. (21) and constrained mode eq. (20), torque for torque against TaskHierarchySolver
// called directly on the laws (random LWR configurations and clouds); the mode follows the
// hysteresis automaton on random level sequences (no chatter between f_engage and f_disengage);
// in a Simulator run the witnesses put the switches at the analytic crossing times of a scripted
// level, and without witnesses the switch comes at the next periodic mode update;
// GetImplicitFunctionState is the IF law's result for the context's inputs in either mode,
// without evaluating the torque (a cache entry, not what an earlier evaluation left); a full tick
// [RobotDynamicsEvaluator + MetaballField (10³ points) → HandsOnController] allocates nothing;
// bad options and missing or ill-sized inputs name what is at fault.
#include "dac/systems/control/hands_on_controller.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "allocation_counter.h"
#include "block_test_support.h"
#include "control_test_support.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/constraints/wendland_kernel.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/robot_dynamics_evaluator.h"

namespace dac::control {
namespace {

using multibody::RobotDynamics;
using multibody::RobotState;

const multibody::RobotModel& LwrModel() {
  static const multibody::RobotModel model = test::Lwr();
  return model;
}

HandsOnControllerOptions Options(double engage, double disengage) {
  HandsOnControllerOptions o;
  o.engage_level = engage;
  o.disengage_level = disengage;
  return o;
}

TEST(HandsOnController, PortsStateWitnessesAndEventsAreAsDocumented) {
  HandsOnController block(7, HandsOnControllerOptions{});
  ASSERT_EQ(block.num_input_ports(), 3);
  ASSERT_EQ(block.num_output_ports(), 4);
  EXPECT_EQ(block.get_dynamics_input_port().get_name(), "dynamics");
  EXPECT_EQ(block.get_robot_state_input_port().get_name(), "robot_state");
  EXPECT_EQ(block.get_field_input_port().get_name(), "field");
  EXPECT_EQ(block.get_torque_output_port().get_name(), "torque");
  EXPECT_EQ(block.get_torque_output_port().size(), 7);
  EXPECT_EQ(block.get_mode_output_port().get_name(), "mode");
  EXPECT_EQ(block.get_mode_output_port().size(), 1);
  EXPECT_EQ(block.get_level_set_output_port().get_name(), "level_set");
  EXPECT_EQ(block.get_level_set_output_port().size(), 1);
  EXPECT_EQ(block.get_last_switch_output_port().get_name(), "last_switch");
  EXPECT_EQ(block.get_last_switch_output_port().size(), 3);
  EXPECT_EQ(block.num_joints(), 7);
  EXPECT_EQ(block.num_continuous_states(), 0);
  EXPECT_EQ(block.num_discrete_state_groups(), 1);
  EXPECT_EQ(block.num_abstract_states(), 1);
  ASSERT_EQ(block.witnesses().size(), 2u);
  EXPECT_EQ(block.witnesses()[0].name, "engage");
  EXPECT_EQ(block.witnesses()[0].direction, systems::WitnessDirection::kPositiveThenNonPositive);
  EXPECT_EQ(block.witnesses()[1].name, "disengage");
  EXPECT_EQ(block.witnesses()[1].direction, systems::WitnessDirection::kNegativeThenNonNegative);
  int initialization = 0, periodic = 0;
  for (const auto& e : block.events()) {
    if (e.trigger == systems::EventTrigger::kInitialization) ++initialization;
    if (e.trigger == systems::EventTrigger::kPeriodic) {
      ++periodic;
      EXPECT_EQ(e.period, 1e-3);
      EXPECT_EQ(e.action(), systems::EventAction::kUnrestrictedUpdate);
    }
  }
  EXPECT_EQ(initialization, 1);
  EXPECT_EQ(periodic, 1);

  HandsOnControllerOptions o;
  o.use_witnesses = false;
  EXPECT_TRUE(HandsOnController(7, o).witnesses().empty());
  o.use_witnesses = true;
  o.mode_update_period = 0.0;
  HandsOnController witnesses_only(7, o);
  EXPECT_EQ(witnesses_only.events().size(), 1u);  // the initialization update only

  auto context = block.CreateDefaultContext();
  const Eigen::VectorXd& xd = context->get_discrete_state(0);
  ASSERT_EQ(xd.size(), HandsOnController::kModeStateSize);
  EXPECT_EQ(xd(HandsOnController::kMode), 0.0);
  EXPECT_EQ(block.GetMode(*context), ConstraintMode::kFree);
  EXPECT_EQ(block.GetSwitchCount(*context), 0);
  EXPECT_TRUE(std::isnan(block.GetLastSwitchTime(*context)));
  EXPECT_TRUE(std::isnan(block.GetLastSwitchLevel(*context)));
  EXPECT_EQ(block.get_mode_output_port().Eval(*context)(0), 0.0);
  block.SetMode(context.get(), ConstraintMode::kConstrained);
  EXPECT_EQ(block.get_mode_output_port().Eval(*context)(0), 1.0);
  EXPECT_EQ(block.GetSwitchCount(*context), 0);  // SetMode is not a switch
}

/// The LWR at a random configuration with a few points near the tool.
struct LwrScene {
  RobotState state;
  RobotDynamics dynamics;
  constraints::ImplicitField field;
};

LwrScene MakeLwrScene() {
  const int n = 7;
  Eigen::VectorXd q0(n);
  q0 << 0.1, 0.5, -0.2, -1.2, 0.3, 0.6, 0.0;
  LwrScene s{{q0 + test::RandomVector(n) * 0.5, test::RandomVector(n)},
             RobotDynamics(n),
             MakeEmptyImplicitField()};
  s.dynamics = test::DynamicsAt(LwrModel(), s.state.q, s.state.v);
  const int count = *rc::gen::inRange(1, 6);
  Eigen::Matrix3Xd points(3, count);
  for (int k = 0; k < count; ++k) {
    points.col(k) = s.dynamics.tool_position + test::RandomVector(3) * 0.04;
  }
  constraints::ImplicitFieldOptions options;
  options.radius = 0.06;
  options.r_min = 0.03;
  if (*rc::gen::arbitrary<bool>()) {
    s.field = constraints::ImplicitField(
        constraints::PointCloud(points, test::RandomMatrix(3, count) * 0.1,
                                test::RandomMatrix(3, count)),
        options);
  } else {
    s.field = constraints::ImplicitField(constraints::PointCloud(points), options);
  }
  return s;
}

HandsOnControllerOptions RandomOptions() {
  HandsOnControllerOptions o;
  o.implicit_function.kp = *rc::gen::inRange(0, 500) * 1.0;
  o.implicit_function.kd = *rc::gen::inRange(0, 50) * 1.0;
  o.implicit_function.use_feed_forward = *rc::gen::arbitrary<bool>();
  o.cartesian.kd = *rc::gen::inRange(0, 20) * 1.0;
  o.tangent.kd = *rc::gen::inRange(0, 20) * 1.0;
  o.posture.kp = *rc::gen::inRange(0, 20) * 1.0;
  o.posture.kd = *rc::gen::inRange(0, 20) * 1.0;
  o.posture_target = test::RandomVector(7);
  o.hierarchy.compensate_coriolis = *rc::gen::arbitrary<bool>();
  return o;
}

void ExpectSameTorque(const Eigen::VectorXd& got, const Eigen::VectorXd& expected) {
  RC_ASSERT(got.size() == expected.size());
  RC_ASSERT((got - expected).norm() <= 1e-9 * (1.0 + expected.norm()));
}

void AssertSameImplicitFunctionState(const ImplicitFunctionTaskState& got,
                                     const ImplicitFunctionTaskState& expected) {
  RC_ASSERT(got.active == expected.active);
  RC_ASSERT(got.feed_forward == expected.feed_forward);
  RC_ASSERT(got.level == expected.level);
  RC_ASSERT(got.jacobian_norm == expected.jacobian_norm);
  RC_ASSERT(got.jacobian_norm_rate == expected.jacobian_norm_rate);
  RC_ASSERT(got.velocity == expected.velocity);
  RC_ASSERT(got.desired_velocity == expected.desired_velocity);
  RC_ASSERT(got.desired_acceleration == expected.desired_acceleration);
  RC_ASSERT(got.bias_acceleration == expected.bias_acceleration);
  RC_ASSERT(got.reference_acceleration == expected.reference_acceleration);
}

/// What ImplicitFunctionTaskLaw::Compute gives for `scene` (the block's IF law with options `o`).
ImplicitFunctionTaskState LawsImplicitFunctionState(const LwrScene& scene,
                                                    const HandsOnControllerOptions& o) {
  FieldAtTool at;
  SampleFieldAt(scene.field, scene.dynamics.tool_position, &at);
  const ImplicitFunctionTaskLaw law(7, o.implicit_function);
  TaskSpec task = law.MakeTaskSpec();
  return law.Compute(at.sample, scene.dynamics, &task);
}

// GetImplicitFunctionState is a cache entry computed from the context: the law's result for the
// current inputs in either mode, without evaluating the torque, and current after an input
// changes (nothing left over from an earlier evaluation).
RC_GTEST_PROP(HandsOnController, ImplicitFunctionStateIsTheLawsForTheContextInEitherMode, ()) {
  const HandsOnControllerOptions o = RandomOptions();
  HandsOnController block(7, o);
  auto context = block.CreateDefaultContext();
  const ConstraintMode mode =
      *rc::gen::arbitrary<bool>() ? ConstraintMode::kConstrained : ConstraintMode::kFree;
  block.SetMode(context.get(), mode);
  const int torque_entry = block.get_torque_output_port().cache_index();
  int active = 0;
  for (int k = 0; k < 3; ++k) {
    const LwrScene scene = MakeLwrScene();
    block.get_dynamics_input_port().FixValue(context.get(), scene.dynamics);
    block.get_robot_state_input_port().FixValue(context.get(), scene.state);
    block.get_field_input_port().FixValue(context.get(), scene.field);
    const ImplicitFunctionTaskState expected = LawsImplicitFunctionState(scene, o);
    active += expected.active ? 1 : 0;
    AssertSameImplicitFunctionState(block.GetImplicitFunctionState(*context), expected);
    RC_ASSERT(!context->is_cache_entry_valid(torque_entry));  // the torque was not evaluated
    if (*rc::gen::arbitrary<bool>()) {  // evaluating the torque changes nothing
      block.get_torque_output_port().Eval(*context);
      AssertSameImplicitFunctionState(block.GetImplicitFunctionState(*context), expected);
    }
  }
  RC_CLASSIFY(mode == ConstraintMode::kConstrained, "constrained");
  RC_CLASSIFY(active > 0, "IF task active in a scene");
}

RC_GTEST_PROP(HandsOnController, FreeModeIsEq21, ()) {
  const LwrScene scene = MakeLwrScene();
  const HandsOnControllerOptions o = RandomOptions();
  HandsOnController block(7, o);
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), scene.dynamics);
  block.get_robot_state_input_port().FixValue(context.get(), scene.state);
  block.get_field_input_port().FixValue(context.get(), scene.field);
  block.SetMode(context.get(), ConstraintMode::kFree);
  const Eigen::VectorXd torque = block.get_torque_output_port().Eval(*context);

  // eq. (21): Cartesian task at target (x, 0, 0) over the posture task, solved directly.
  const CartesianTaskLaw cartesian(7, o.cartesian);
  const PostureTaskLaw posture(7, o.posture);
  TaskSpec c = cartesian.MakeTaskSpec(), p = posture.MakeTaskSpec();
  CartesianTarget target;
  target.position = scene.dynamics.tool_position;
  cartesian.Compute(scene.dynamics, target, &c);
  posture.Compute(scene.state, o.posture_target, &p);
  const TaskHierarchySolver solver(7, {3, 7}, o.hierarchy);
  auto ws = solver.MakeWorkspace();
  const TaskSpec* tasks[2] = {&c, &p};
  solver.Solve(scene.dynamics, std::span<const TaskSpec* const>(tasks, 2), &ws);
  ExpectSameTorque(torque, ws.torque);
  RC_ASSERT(block.get_level_set_output_port().Eval(*context)(0) ==
            scene.field.Value(scene.dynamics.tool_position));
}

RC_GTEST_PROP(HandsOnController, ConstrainedModeIsEq20, ()) {
  const LwrScene scene = MakeLwrScene();
  const HandsOnControllerOptions o = RandomOptions();
  HandsOnController block(7, o);
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), scene.dynamics);
  block.get_robot_state_input_port().FixValue(context.get(), scene.state);
  block.get_field_input_port().FixValue(context.get(), scene.field);
  block.SetMode(context.get(), ConstraintMode::kConstrained);
  // The IF law's quantities are the block's own cache entry: readable before any torque.
  const ImplicitFunctionTaskState before_torque = block.GetImplicitFunctionState(*context);
  const Eigen::VectorXd torque = block.get_torque_output_port().Eval(*context);

  // eq. (20): IF task over the tangent task over the posture task, solved directly.
  FieldAtTool at;
  SampleFieldAt(scene.field, scene.dynamics.tool_position, &at);
  const ImplicitFunctionTaskLaw implicit_function(7, o.implicit_function);
  const CartesianTangentTaskLaw tangent(7, o.tangent);
  const PostureTaskLaw posture(7, o.posture);
  TaskSpec i = implicit_function.MakeTaskSpec(), t = tangent.MakeTaskSpec(),
           p = posture.MakeTaskSpec();
  const ImplicitFunctionTaskState if_state =
      implicit_function.Compute(at.sample, scene.dynamics, &i);
  CartesianTarget target;
  target.position = scene.dynamics.tool_position;
  TangentFrame frame = o.initial_frame;
  tangent.Compute(at.sample, scene.dynamics, target, &frame, &t);
  posture.Compute(scene.state, o.posture_target, &p);
  const TaskHierarchySolver solver(7, {1, 2, 7}, o.hierarchy);
  auto ws = solver.MakeWorkspace();
  const TaskSpec* tasks[3] = {&i, &t, &p};
  solver.Solve(scene.dynamics, std::span<const TaskSpec* const>(tasks, 3), &ws);
  RC_CLASSIFY(if_state.active, "IF task active");
  ExpectSameTorque(torque, ws.torque);
  AssertSameImplicitFunctionState(before_torque, if_state);
  AssertSameImplicitFunctionState(block.GetImplicitFunctionState(*context), if_state);
  // The two modes differ whenever the IF task pulls (a sanity check that both were computed).
  if (if_state.active && std::abs(if_state.reference_acceleration) > 1e-3) {
    block.SetMode(context.get(), ConstraintMode::kFree);
    RC_ASSERT(!block.get_torque_output_port().Eval(*context).isApprox(torque, 1e-12));
  }
}

// A tool point (3-"joint" Cartesian robot, J = I, A = I) at height z above one point at the
// origin: the level is f(z) = T − ψ(z), increasing in z on (0, R), so heights script levels.
constexpr double kRadius = 0.05, kRMin = 0.025;

Eigen::Matrix3Xd OnePointAtOrigin() { return Eigen::Matrix3Xd::Zero(3, 1); }

double LevelAtHeight(double z) {
  const constraints::WendlandKernel kernel(kRadius);
  return kernel.Value(kRMin) - kernel.Value(z);
}

RobotDynamics ToolAt(double z) {
  RobotDynamics d(3);
  d.mass_matrix.setIdentity();
  d.tool_jacobian.setIdentity();
  d.tool_position = Eigen::Vector3d(0.0, 0.0, z);
  return d;
}

RC_GTEST_PROP(HandsOnController, ModeFollowsTheHysteresisAutomatonWithoutChatter, ()) {
  const double z_engage = 0.024, z_disengage = 0.036;  // f_engage < 0 < f_disengage
  const double f_engage = LevelAtHeight(z_engage), f_disengage = LevelAtHeight(z_disengage);
  HandsOnController block(3, Options(f_engage, f_disengage));
  auto context = block.CreateDefaultContext();
  block.get_field_input_port().FixValue(context.get(),
                                        test::MakeField(OnePointAtOrigin(), kRadius, kRMin));
  block.get_robot_state_input_port().FixValue(
      context.get(), RobotState{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)});
  // A random walk of heights, some steps large (crossing both thresholds), most small (noise
  // between them).
  const auto steps = *rc::gen::container<std::vector<int>>(
      60, rc::gen::weightedOneOf<int>(
              {{4, rc::gen::inRange(-20, 21)}, {1, rc::gen::inRange(-200, 201)}}));
  double z = 0.03;
  bool constrained = false;
  int switches = 0;
  for (size_t k = 0; k < steps.size(); ++k) {
    z = std::clamp(z + steps[k] * 1e-4, 0.012, 0.048);
    block.get_dynamics_input_port().FixValue(context.get(), ToolAt(z));
    const double f = block.get_level_set_output_port().Eval(*context)(0);
    RC_ASSERT(std::abs(f - LevelAtHeight(z)) < 1e-12);
    context->SetTime(1e-3 * static_cast<double>(k));
    block.UpdateModeAt(context.get());
    // The reference automaton (ModeSwitch's rule, written out).
    const bool was = constrained;
    if (!constrained && f < f_engage) constrained = true;
    if (constrained && f > f_disengage) constrained = false;
    if (constrained != was) ++switches;
    RC_ASSERT((block.GetMode(*context) == ConstraintMode::kConstrained) == constrained);
    RC_ASSERT(block.get_mode_output_port().Eval(*context)(0) == (constrained ? 1.0 : 0.0));
    // Between the thresholds the mode never changes.
    if (f > f_engage && f < f_disengage) RC_ASSERT(constrained == was);
    if (constrained != was) {
      RC_ASSERT(block.GetLastSwitchLevel(*context) == f);
      RC_ASSERT(block.GetLastSwitchTime(*context) == 1e-3 * static_cast<double>(k));
      const Eigen::VectorXd& record = block.get_last_switch_output_port().Eval(*context);
      RC_ASSERT(record(0) == static_cast<double>(switches));
      RC_ASSERT(record(1) == 1e-3 * static_cast<double>(k));
      RC_ASSERT(record(2) == f);
    }
  }
  RC_CLASSIFY(switches > 0, "switched");
  RC_ASSERT(block.GetSwitchCount(*context) == switches);
}

// The scripted level of the Simulator runs: the probe's height z(t) = z_c + a cos ωt sweeps
// from z_c + a down to z_c − a and back over one period, crossing both thresholds each way.
struct Script {
  double center = 0.03, amplitude = 0.012, omega = 3.0;
  double z_engage = 0.0237, z_disengage = 0.0361;
  /// Falling through z_engage (first half period) and rising through z_disengage (second).
  double EngageTime() const { return std::acos((z_engage - center) / amplitude) / omega; }
  double DisengageTime() const {
    return (2 * std::numbers::pi - std::acos((z_disengage - center) / amplitude)) / omega;
  }
};

struct ProbeLoop {
  std::unique_ptr<systems::Diagram> diagram;
  HandsOnController* controller = nullptr;
};

template <class Probe>
ProbeLoop BuildProbeLoop(const Script& s, const HandsOnControllerOptions& options) {
  systems::DiagramBuilder b;
  auto* probe =
      b.AddNamedSystem<Probe>("probe", Eigen::Vector2d::Zero(), s.center, s.amplitude, s.omega);
  auto* controller = b.AddNamedSystem<HandsOnController>("hands_on", 3, options);
  b.Connect(probe->GetOutputPort("dynamics"), controller->get_dynamics_input_port());
  b.Connect(probe->GetOutputPort("robot_state"), controller->get_robot_state_input_port());
  b.FixInput(controller->get_field_input_port(),
             test::MakeField(OnePointAtOrigin(), kRadius, kRMin));
  b.ExportOutput(controller->get_torque_output_port(), "torque");
  ProbeLoop loop;
  loop.controller = controller;
  loop.diagram = b.Build("probe_loop");
  return loop;
}

systems::SimulatorConfig Tight() {
  systems::SimulatorConfig config;
  config.integrator = systems::IntegratorScheme::kCvodeAdams;
  config.nonlinear_solver = systems::NonlinearSolverType::kFixedPoint;
  config.relative_tolerance = 1e-11;
  config.absolute_tolerance = 1e-13;
  config.progress_bar = false;
  return config;
}

TEST(HandsOnController, WitnessesLocateBothSwitchesAtTheAnalyticCrossingTimes) {
  const Script s;
  const double t_engage = s.EngageTime(), t_disengage = s.DisengageTime();
  const double f_engage = LevelAtHeight(s.z_engage), f_disengage = LevelAtHeight(s.z_disengage);
  // Witnesses alone, and witnesses with the periodic update as well (which must not move them).
  // Observed here: |Δt| ≈ 1e-10 s alone, ≈ 4e-9 s with the 1 ms update (CVODE restarts each
  // period, so the probe's integrated height carries a little more error); the tolerance is
  // 2e-8 s, five orders below the 1 ms quantisation of the discrete fallback.
  for (const double period : {0.0, 1e-3}) {
    SCOPED_TRACE("mode_update_period = " + std::to_string(period));
    HandsOnControllerOptions o = Options(f_engage, f_disengage);
    o.mode_update_period = period;
    auto loop = BuildProbeLoop<test::OscillatingProbe>(s, o);
    systems::Simulator sim(*loop.diagram, nullptr, Tight());
    const auto& c = [&]() -> const systems::Context& {
      return loop.controller->GetMyContextFromRoot(sim.get_context());
    };
    sim.Initialize();
    EXPECT_EQ(loop.controller->GetMode(c()), ConstraintMode::kFree);  // starts at z_c + a
    // Half a period: the probe went down through z_disengage (no effect: free) and z_engage.
    sim.AdvanceTo(std::numbers::pi / s.omega);
    EXPECT_EQ(loop.controller->GetMode(c()), ConstraintMode::kConstrained);
    EXPECT_EQ(loop.controller->GetSwitchCount(c()), 1);
    EXPECT_NEAR(loop.controller->GetLastSwitchTime(c()), t_engage, 2e-8);
    EXPECT_NEAR(loop.controller->GetLastSwitchLevel(c()), f_engage, 1e-6 * std::abs(f_engage));
    // Back up through z_engage (no effect: constrained) and z_disengage, then stop before the
    // next fall through z_disengage.
    sim.AdvanceTo(t_disengage + 0.1);
    EXPECT_EQ(loop.controller->GetMode(c()), ConstraintMode::kFree);
    EXPECT_EQ(loop.controller->GetSwitchCount(c()), 2);
    EXPECT_NEAR(loop.controller->GetLastSwitchTime(c()), t_disengage, 2e-8);
    EXPECT_NEAR(loop.controller->GetLastSwitchLevel(c()), f_disengage,
                1e-6 * std::abs(f_disengage));
    EXPECT_EQ(sim.get_statistics().root_crossings, 2);
  }
}

TEST(HandsOnController, WithoutWitnessesTheSwitchComesAtTheNextModeUpdate) {
  const Script s;
  const double t_engage = s.EngageTime(), t_disengage = s.DisengageTime();
  const double period = 1e-3;
  HandsOnControllerOptions o = Options(LevelAtHeight(s.z_engage), LevelAtHeight(s.z_disengage));
  o.use_witnesses = false;
  o.mode_update_period = period;
  for (const bool continuous : {false, true}) {
    SCOPED_TRACE(continuous ? "continuous probe" : "discrete-time probe");
    auto loop = continuous ? BuildProbeLoop<test::OscillatingProbe>(s, o)
                           : BuildProbeLoop<test::ScriptedProbe>(s, o);
    systems::Simulator sim(*loop.diagram, nullptr, Tight());
    const auto& c = [&]() -> const systems::Context& {
      return loop.controller->GetMyContextFromRoot(sim.get_context());
    };
    sim.AdvanceTo(std::numbers::pi / s.omega);
    ASSERT_EQ(loop.controller->GetSwitchCount(c()), 1);
    // The first update at or after the crossing: t_k = ⌈t_engage / period⌉ · period.
    EXPECT_NEAR(loop.controller->GetLastSwitchTime(c()), std::ceil(t_engage / period) * period,
                1e-12);
    sim.AdvanceTo(t_disengage + 0.1);
    ASSERT_EQ(loop.controller->GetSwitchCount(c()), 2);
    EXPECT_NEAR(loop.controller->GetLastSwitchTime(c()), std::ceil(t_disengage / period) * period,
                1e-12);
    EXPECT_EQ(loop.controller->GetMode(c()), ConstraintMode::kFree);
    EXPECT_EQ(sim.get_statistics().root_crossings, 0);
  }
}

TEST(HandsOnController, InitializationPutsAToolStartingInsideInConstrainedMode) {
  Script s;
  s.center = 0.015;
  s.amplitude = 0.001;  // z ∈ [0.014, 0.016], always below z_engage
  auto loop = BuildProbeLoop<test::OscillatingProbe>(
      s, Options(LevelAtHeight(s.z_engage), LevelAtHeight(s.z_disengage)));
  systems::Simulator sim(*loop.diagram, nullptr, Tight());
  sim.Initialize();
  const auto& c = loop.controller->GetMyContextFromRoot(sim.get_context());
  EXPECT_EQ(loop.controller->GetMode(c), ConstraintMode::kConstrained);
  EXPECT_EQ(loop.controller->GetSwitchCount(c), 1);
  EXPECT_EQ(loop.controller->GetLastSwitchTime(c), 0.0);
}

TEST(HandsOnController, BadOptionsNameTheOption) {
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { HandsOnController(0, HandsOnControllerOptions{}); }, {"num_joints"});
  test::ExpectThrowNaming<std::invalid_argument>([] { HandsOnController(7, Options(0.1, 0.1)); },
                                                 {"disengage_level", "engage_level"});
  test::ExpectThrowNaming<std::invalid_argument>([] { HandsOnController(7, Options(0.2, 0.1)); },
                                                 {"disengage_level"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { HandsOnController(7, Options(std::nan(""), 0.1)); }, {"engage_level"});
  HandsOnControllerOptions o;
  o.mode_update_period = -1e-3;
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"mode_update_period"});
  o.mode_update_period = 0.0;
  o.use_witnesses = false;
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"use_witnesses", "mode_update_period"});
  o = HandsOnControllerOptions{};
  o.posture_target = Eigen::VectorXd::Zero(3);
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"posture_target", "3", "7"});
  o.posture_target = Eigen::VectorXd::Constant(7, std::nan(""));
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"posture_target"});
  o = HandsOnControllerOptions{};
  o.implicit_function.kp = -1.0;
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"ImplicitFunctionTaskLaw", "kp"});
  o = HandsOnControllerOptions{};
  o.posture.kd = -1.0;
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"PostureTaskLaw", "kd"});
  o = HandsOnControllerOptions{};
  o.hierarchy.singular_value_tolerance = -1.0;
  EXPECT_THROW(HandsOnController(7, o), std::invalid_argument);
}

TEST(HandsOnController, MissingAndIllSizedInputsNameThePort) {
  HandsOnController block(3, HandsOnControllerOptions{});
  block.set_name("hands_on");
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), ToolAt(0.03));
  block.get_robot_state_input_port().FixValue(
      context.get(), RobotState{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)});
  test::ExpectThrowNaming<std::logic_error>([&] { block.get_torque_output_port().Eval(*context); },
                                            {"field", "hands_on"});
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_level_set_output_port().Eval(*context); }, {"field", "hands_on"});
  block.get_field_input_port().FixValue(context.get(),
                                        test::MakeField(OnePointAtOrigin(), kRadius, kRMin));
  EXPECT_NO_THROW(block.get_torque_output_port().Eval(*context));

  HandsOnController no_state(3, HandsOnControllerOptions{});
  no_state.set_name("no_state");
  auto c2 = no_state.CreateDefaultContext();
  no_state.get_dynamics_input_port().FixValue(c2.get(), ToolAt(0.03));
  no_state.get_field_input_port().FixValue(c2.get(), MakeEmptyImplicitField());
  test::ExpectThrowNaming<std::logic_error>([&] { no_state.get_torque_output_port().Eval(*c2); },
                                            {"robot_state", "no_state"});

  // Dynamics or state of a robot with another joint count: the laws name the sizes.
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(7));
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { block.get_torque_output_port().Eval(*context); }, {"3x7", "3 joints"});
  block.get_dynamics_input_port().FixValue(context.get(), ToolAt(0.03));
  block.get_robot_state_input_port().FixValue(
      context.get(), RobotState{Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)});
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { block.get_torque_output_port().Eval(*context); }, {"PostureTaskLaw", "size 3"});
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_field_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(3)); },
      {"field", "hands_on"});

  // Accessors refuse a context that is not the block's own.
  HandsOnController other(3, HandsOnControllerOptions{});
  other.set_name("other");
  test::ExpectThrowNaming<std::invalid_argument>([&] { other.GetMode(*context); },
                                                 {"GetMode", "hands_on", "other"});
  test::ExpectThrowNaming<std::invalid_argument>([&] { other.UpdateModeAt(context.get()); },
                                                 {"UpdateModeAt"});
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

TEST(HandsOnController, FullTickAllocatesNothingWithANewConfigurationEachTick) {
  // [robot_state → RobotDynamicsEvaluator → dynamics], [cloud (10³ points) → MetaballField →
  // field], both → HandsOnController; each tick: a new q, the periodic mode update, the torque.
  const int n = 7;
  Eigen::VectorXd q0(n);
  q0 << 0.1, 0.5, -0.2, -1.2, 0.3, 0.6, 0.0;
  const RobotDynamics d0 = test::DynamicsAt(LwrModel(), q0, Eigen::VectorXd::Zero(n));
  const Eigen::Vector3d x0 = d0.tool_position;
  constraints::ImplicitFieldOptions field_options;  // R = 5 mm, r_min = 2.5 mm
  const constraints::PointCloud cloud(Grid1000(x0.x(), x0.y(), x0.z() - 0.003, 0.0025));

  systems::DiagramBuilder b;
  auto* robot = b.AddNamedSystem<multibody::RobotDynamicsEvaluator>("robot", LwrModel());
  auto* metaballs = b.AddNamedSystem<constraints::MetaballField>("metaballs", field_options);
  auto* controller = b.AddNamedSystem<HandsOnController>("hands_on", n, Options(0.0, 0.05));
  const int state_in = b.ExportInput(robot->get_robot_state_input_port(), "robot_state");
  b.ConnectToExportedInput(state_in, controller->get_robot_state_input_port());
  b.Connect(robot->get_dynamics_output_port(), controller->get_dynamics_input_port());
  b.FixInput(metaballs->get_cloud_input_port(), cloud);
  b.Connect(metaballs->get_field_output_port(), controller->get_field_input_port());
  const int torque_out = b.ExportOutput(controller->get_torque_output_port(), "torque");
  auto diagram = b.Build("hands_on_tick");
  auto context = diagram->CreateDefaultContext();
  systems::Context& cc = controller->GetMyMutableContextFromRoot(context.get());

  systems::Value<RobotState> state_value(RobotState{q0, Eigen::VectorXd::Zero(n)});
  const Eigen::VectorXd phase = Eigen::VectorXd::LinSpaced(n, 0.0, 3.0);
  int constrained_ticks = 0, free_ticks = 0;
  auto tick = [&](int k) {
    RobotState& s = state_value.get_mutable_value<RobotState>();
    for (int j = 0; j < n; ++j) {
      s.q(j) = q0(j) + 0.004 * std::sin(0.05 * k + phase(j));
      s.v(j) = 0.2 * std::cos(0.05 * k + phase(j));
    }
    diagram->get_input_port(state_in).FixValue(context.get(), state_value);
    context->SetTime(1e-3 * k);
    controller->UpdateModeAt(&cc);  // what the periodic update does before the outputs at t_k
    (controller->GetMode(cc) == ConstraintMode::kConstrained ? constrained_ticks : free_ticks)++;
    return diagram->get_output_port(torque_out).Eval(*context)(0);
  };
  for (int k = 0; k < 200; ++k) tick(k);  // warm-up: both modes, every buffer sized
  ASSERT_GT(constrained_ticks, 0);
  ASSERT_GT(free_ticks, 0);
  constrained_ticks = free_ticks = 0;
  std::vector<double> torques(1000);
  const long allocations = test::CountAllocations([&] {
    for (int k = 0; k < 1000; ++k) torques[static_cast<size_t>(k)] = tick(200 + k);
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(constrained_ticks, 0);
  EXPECT_GT(free_ticks, 0);
  EXPECT_NE(torques[0], torques[1]);  // the ticks did compute
  EXPECT_EQ(metaballs->num_rebuilds(metaballs->GetMyContextFromRoot(*context)), 1);
}

}  // namespace
}  // namespace dac::control
