// HandsOnController (§IV.B), a diagram of this folder's blocks: ports and blocks as the header
// lists them, the mode switch's witnesses and the events of the switch and the tangent task; free
// mode is eq. (21) and constrained mode eq. (20), torque for torque against TaskHierarchySolver
// called directly on the laws (random LWR configurations and clouds), and the inactive mode's
// hierarchy (and the tasks only it reads) is not computed; the mode follows the hysteresis
// automaton on random level sequences (no chatter between f_engage and f_disengage); in a
// Simulator run the witnesses put the switches at the analytic crossing times of a scripted
// level, and without witnesses the switch comes at the next periodic mode update;
// GetImplicitFunctionState is the IF law's result for the context's inputs in either mode,
// without evaluating the torque (a cache entry, not what an earlier evaluation left), and
// EvalFieldAtTool the field sampled at the tool; a full tick [RobotDynamicsEvaluator +
// MetaballField (10³ points) → HandsOnController] allocates nothing, run by the event engine (as
// the real-time executor does) or by the context helpers (UpdateModeAt); bad options and missing
// or ill-sized inputs name what is at fault.
#include "dac/systems/control/hands_on_controller.h"

#include <algorithm>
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
#include "dac/systems/framework/event_engine.h"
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

/// Whether `port` (an output of `block`, a leaf of `controller`) holds a computed value in the
/// controller's context `context`.
bool Computed(const HandsOnController& controller, const systems::Context& context,
              const systems::System& block, const systems::OutputPort& port) {
  return controller.GetSubsystemContext(block, context).is_cache_entry_valid(port.cache_index());
}

TEST(HandsOnController, PortsBlocksWitnessesAndEventsAreAsDocumented) {
  HandsOnController block(7, HandsOnControllerOptions{});
  EXPECT_EQ(block.get_name(), "hands_on_controller");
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

  // The blocks: each a subsystem of the controller, wired as the header draws it.
  const std::vector<const systems::System*> blocks = {&block.sampler(),
                                                      &block.implicit_function_task(),
                                                      &block.tangent_task(),
                                                      &block.cartesian_task(),
                                                      &block.posture_task(),
                                                      &block.free_hierarchy(),
                                                      &block.constrained_hierarchy(),
                                                      &block.switcher()};
  for (const systems::System* b : blocks) {
    bool found = false;
    for (int i = 0; i < block.num_subsystems(); ++i) found |= &block.get_subsystem(i) == b;
    EXPECT_TRUE(found) << b->get_name();
  }
  EXPECT_EQ(block.free_hierarchy().solver().task_dimensions(), (std::vector<int>{3, 7}));
  EXPECT_EQ(block.constrained_hierarchy().solver().task_dimensions(), (std::vector<int>{1, 2, 7}));
  EXPECT_EQ(block.tangent_task().target_source(), CartesianTargetSource::kToolPoint);
  EXPECT_EQ(block.tangent_task().frame_update_period(), 1e-3);
  EXPECT_EQ(block.cartesian_task().dimension(), 3);
  EXPECT_EQ(block.switcher().options().engage_level, 0.0);
  EXPECT_EQ(block.switcher().options().disengage_level, 0.1);
  EXPECT_EQ(block.mode_switch().engage_level(), 0.0);
  EXPECT_EQ(block.mode_switch().disengage_level(), 0.1);
  // The exported ports forward the blocks' own.
  EXPECT_EQ(block.get_torque_output_port()->forwarded_port(),
            &block.switcher().get_torque_output_port().port());
  EXPECT_EQ(block.get_level_set_output_port()->forwarded_port(),
            &block.sampler().get_level_set_output_port().port());

  // Witnesses on the switch; initialization + periodic updates on the switch and the tangent task.
  const ConstraintModeSwitch& sw = block.switcher();
  ASSERT_EQ(sw.witnesses().size(), 2u);
  EXPECT_EQ(sw.witnesses()[0].name, "engage");
  EXPECT_EQ(sw.witnesses()[0].direction, systems::WitnessDirection::kPositiveThenNonPositive);
  EXPECT_EQ(sw.witnesses()[1].name, "disengage");
  EXPECT_EQ(sw.witnesses()[1].direction, systems::WitnessDirection::kNegativeThenNonNegative);
  auto context = block.CreateDefaultContext();
  systems::EventCollection collection;
  block.GetEvents(context.get(), &collection);
  EXPECT_EQ(collection.witnesses.size(), 2u);
  int initialization = 0, periodic = 0;
  for (const auto& e : collection.events) {
    const systems::System* owner = collection.leaves[static_cast<size_t>(e.leaf)].system;
    EXPECT_TRUE(owner == &block.switcher() || owner == &block.tangent_task()) << owner->get_name();
    EXPECT_EQ(e.declaration->action(), systems::EventAction::kUnrestrictedUpdate);
    if (e.declaration->trigger == systems::EventTrigger::kInitialization) ++initialization;
    if (e.declaration->trigger == systems::EventTrigger::kPeriodic) {
      ++periodic;
      EXPECT_EQ(e.declaration->period, 1e-3);
    }
  }
  EXPECT_EQ(initialization, 2);
  EXPECT_EQ(periodic, 2);

  HandsOnControllerOptions o;
  o.use_witnesses = false;
  EXPECT_TRUE(HandsOnController(7, o).switcher().witnesses().empty());
  o.use_witnesses = true;
  o.mode_update_period = 0.0;
  HandsOnController witnesses_only(7, o);
  EXPECT_EQ(witnesses_only.switcher().events().size(), 1u);  // the initialization update only
  EXPECT_EQ(witnesses_only.tangent_task().events().size(), 1u);

  // State: the switch's discrete group; the helpers take the controller's context.
  const Eigen::VectorXd& xd =
      block.GetSubsystemContext(block.switcher(), *context).get_discrete_state(0);
  ASSERT_EQ(xd.size(), ConstraintModeSwitch::kModeStateSize);
  EXPECT_EQ(xd(ConstraintModeSwitch::kMode), 0.0);
  EXPECT_EQ(block.GetMode(*context), ConstraintMode::kFree);
  EXPECT_EQ(block.GetSwitchCount(*context), 0);
  EXPECT_TRUE(std::isnan(block.GetLastSwitchTime(*context)));
  EXPECT_TRUE(std::isnan(block.GetLastSwitchLevel(*context)));
  EXPECT_EQ(block.get_mode_output_port().Eval(*context)(0), 0.0);
  block.SetMode(context.get(), ConstraintMode::kConstrained);
  EXPECT_EQ(block.get_mode_output_port().Eval(*context)(0), 1.0);
  EXPECT_EQ(block.GetSwitchCount(*context), 0);  // SetMode is not a switch
  EXPECT_TRUE(std::isnan(block.get_last_switch_output_port().Eval(*context)(1)));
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

void FixScene(const HandsOnController& block, systems::Context* context, const LwrScene& scene) {
  block.get_dynamics_input_port().FixValue(context, scene.dynamics);
  block.get_robot_state_input_port().FixValue(context, scene.state);
  block.get_field_input_port().FixValue(context, scene.field);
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
  return law.Compute(at, scene.dynamics, &task);
}

// GetImplicitFunctionState is a cache entry computed from the context: the law's result for the
// current inputs in either mode, without evaluating the torque (neither hierarchy is computed),
// and current after an input changes (nothing left over from an earlier evaluation).
RC_GTEST_PROP(HandsOnController, ImplicitFunctionStateIsTheLawsForTheContextInEitherMode, ()) {
  const HandsOnControllerOptions o = RandomOptions();
  HandsOnController block(7, o);
  auto context = block.CreateDefaultContext();
  const ConstraintMode mode =
      *rc::gen::arbitrary<bool>() ? ConstraintMode::kConstrained : ConstraintMode::kFree;
  block.SetMode(context.get(), mode);
  const auto torque_computed = [&] {
    return Computed(block, *context, block.switcher(), block.switcher().get_torque_output_port());
  };
  const auto hierarchy_computed = [&](const TaskHierarchy& h) {
    return Computed(block, *context, h, h.get_torque_output_port());
  };
  int active = 0;
  for (int k = 0; k < 3; ++k) {
    const LwrScene scene = MakeLwrScene();
    FixScene(block, context.get(), scene);
    const ImplicitFunctionTaskState expected = LawsImplicitFunctionState(scene, o);
    active += expected.active ? 1 : 0;
    AssertSameImplicitFunctionState(block.GetImplicitFunctionState(*context), expected);
    RC_ASSERT(!torque_computed());  // the torque was not evaluated
    RC_ASSERT(!hierarchy_computed(block.free_hierarchy()));
    RC_ASSERT(!hierarchy_computed(block.constrained_hierarchy()));
    // The field sample the IF task read is the field at the tool point.
    const FieldAtTool& at = block.EvalFieldAtTool(*context);
    RC_ASSERT(at.f == scene.field.Value(scene.dynamics.tool_position));
    RC_ASSERT(at.f == at.f);
    if (*rc::gen::arbitrary<bool>()) {  // evaluating the torque changes nothing
      block.get_torque_output_port().Eval(*context);
      RC_ASSERT(torque_computed());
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
  FixScene(block, context.get(), scene);
  block.SetMode(context.get(), ConstraintMode::kFree);
  const Eigen::VectorXd torque = block.get_torque_output_port().Eval(*context);

  // eq. (21): Cartesian task at target (x, 0, 0) over the posture task, solved directly.
  const CartesianTaskLaw cartesian(7, o.cartesian);
  const PostureTaskLaw posture(7, o.posture);
  TaskSpec c = cartesian.MakeTaskSpec(), p = posture.MakeTaskSpec();
  cartesian.Compute(scene.dynamics, TargetAtToolPoint(scene.dynamics.tool_position), &c);
  posture.Compute(scene.state, o.posture_target, &p);
  const TaskHierarchySolver solver(7, {3, 7}, o.hierarchy);
  auto ws = solver.MakeWorkspace();
  const TaskSpec* tasks[2] = {&c, &p};
  solver.Solve(scene.dynamics, std::span<const TaskSpec* const>(tasks, 2), &ws);
  ExpectSameTorque(torque, ws.torque);
  // The constrained mode's hierarchy and the tasks only it reads were not computed (its torque
  // input is read on demand), nor was the field sampled.
  RC_ASSERT(!Computed(block, *context, block.constrained_hierarchy(),
                      block.constrained_hierarchy().get_torque_output_port()));
  RC_ASSERT(!Computed(block, *context, block.implicit_function_task(),
                      block.implicit_function_task().get_task_output_port()));
  RC_ASSERT(!Computed(block, *context, block.tangent_task(),
                      block.tangent_task().get_task_output_port()));
  RC_ASSERT(
      !Computed(block, *context, block.sampler(), block.sampler().get_field_at_tool_output_port()));
  RC_ASSERT(block.get_level_set_output_port().Eval(*context)(0) ==
            scene.field.Value(scene.dynamics.tool_position));
}

RC_GTEST_PROP(HandsOnController, ConstrainedModeIsEq20, ()) {
  const LwrScene scene = MakeLwrScene();
  const HandsOnControllerOptions o = RandomOptions();
  HandsOnController block(7, o);
  auto context = block.CreateDefaultContext();
  FixScene(block, context.get(), scene);
  block.SetMode(context.get(), ConstraintMode::kConstrained);
  // The IF law's quantities are the IF task's own cache entry: readable before any torque.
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
  const ImplicitFunctionTaskState if_state = implicit_function.Compute(at, scene.dynamics, &i);
  TangentFrame frame = o.initial_frame;
  tangent.Compute(at, scene.dynamics, TargetAtToolPoint(scene.dynamics.tool_position), &frame, &t);
  posture.Compute(scene.state, o.posture_target, &p);
  const TaskHierarchySolver solver(7, {1, 2, 7}, o.hierarchy);
  auto ws = solver.MakeWorkspace();
  const TaskSpec* tasks[3] = {&i, &t, &p};
  solver.Solve(scene.dynamics, std::span<const TaskSpec* const>(tasks, 3), &ws);
  RC_CLASSIFY(if_state.active, "IF task active");
  ExpectSameTorque(torque, ws.torque);
  AssertSameImplicitFunctionState(before_torque, if_state);
  AssertSameImplicitFunctionState(block.GetImplicitFunctionState(*context), if_state);
  // The free mode's hierarchy and the Cartesian task were not computed.
  RC_ASSERT(!Computed(block, *context, block.free_hierarchy(),
                      block.free_hierarchy().get_torque_output_port()));
  RC_ASSERT(!Computed(block, *context, block.cartesian_task(),
                      block.cartesian_task().get_task_output_port()));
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
                                                 {"options.f_disengage", "f_engage"});
  test::ExpectThrowNaming<std::invalid_argument>([] { HandsOnController(7, Options(0.2, 0.1)); },
                                                 {"options.f_disengage"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { HandsOnController(7, Options(std::nan(""), 0.1)); }, {"options.f_engage"});
  HandsOnControllerOptions o;
  o.mode_update_period = -1e-3;
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"mode_update_period"});
  o.mode_update_period = std::numeric_limits<double>::infinity();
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
                                                 {"posture.target"});
  o = HandsOnControllerOptions{};
  o.implicit_function.kp = -1.0;
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"options.implicit_function.kp"});
  o = HandsOnControllerOptions{};
  o.tangent.kd = -1.0;
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"options.tangent.kd"});
  o = HandsOnControllerOptions{};
  o.cartesian.kp = std::nan("");
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"options.cartesian.kp"});
  o = HandsOnControllerOptions{};
  o.posture.kd = -1.0;
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"options.posture.kd"});
  o = HandsOnControllerOptions{};
  o.hierarchy.singular_value_tolerance = -1.0;
  test::ExpectThrowNaming<std::invalid_argument>([&] { HandsOnController(7, o); },
                                                 {"singular_value_tolerance"});
}

TEST(HandsOnController, MissingAndIllSizedInputsNameThePort) {
  // Errors from inside the diagram name the port and the block that reads it (the field is read
  // by the sampler, the robot state by the posture task).
  HandsOnController block(3, HandsOnControllerOptions{});
  block.set_name("hands_on");
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), ToolAt(0.03));
  block.get_robot_state_input_port().FixValue(
      context.get(), RobotState{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)});
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_level_set_output_port().Eval(*context); }, {"field", "sampler"});
  test::ExpectThrowNaming<std::logic_error>([&] { block.EvalFieldAtTool(*context); },
                                            {"field", "sampler"});
  // Free, the torque does not read the field (only the constrained hierarchy does); constrained
  // it does.
  EXPECT_NO_THROW(block.get_torque_output_port().Eval(*context));
  block.SetMode(context.get(), ConstraintMode::kConstrained);
  test::ExpectThrowNaming<std::logic_error>([&] { block.get_torque_output_port().Eval(*context); },
                                            {"field", "sampler"});
  block.get_field_input_port().FixValue(context.get(),
                                        test::MakeField(OnePointAtOrigin(), kRadius, kRMin));
  EXPECT_NO_THROW(block.get_torque_output_port().Eval(*context));
  block.SetMode(context.get(), ConstraintMode::kFree);

  HandsOnController no_state(3, HandsOnControllerOptions{});
  no_state.set_name("no_state");
  auto c2 = no_state.CreateDefaultContext();
  no_state.get_dynamics_input_port().FixValue(c2.get(), ToolAt(0.03));
  no_state.get_field_input_port().FixValue(c2.get(), MakeEmptyImplicitField());
  test::ExpectThrowNaming<std::logic_error>([&] { no_state.get_torque_output_port().Eval(*c2); },
                                            {"robot_state", "posture_task"});
  // ... and the check a driver runs before starting names it too.
  test::ExpectThrowNaming<std::logic_error>([&] { no_state.ThrowIfAnyInputMissing(*c2); },
                                            {"robot_state"});

  // Dynamics or state of a robot with another joint count: the laws name the sizes, in either
  // mode.
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(7));
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { block.get_torque_output_port().Eval(*context); }, {"3x7", "3 joints"});
  block.SetMode(context.get(), ConstraintMode::kConstrained);
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { block.get_torque_output_port().Eval(*context); }, {"3x7", "3 joints"});
  block.get_dynamics_input_port().FixValue(context.get(), ToolAt(0.03));
  block.get_robot_state_input_port().FixValue(
      context.get(), RobotState{Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)});
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { block.get_torque_output_port().Eval(*context); }, {"PostureTaskLaw", "size 3"});
  test::ExpectThrowNaming<std::logic_error>(
      [&] {
        block.get_field_input_port().port().FixValue(context.get(), Eigen::VectorXd::Zero(3));
      },
      {"field", "hands_on"});

  // The helpers refuse a context that is not the controller's own.
  HandsOnController other(3, HandsOnControllerOptions{});
  other.set_name("other");
  test::ExpectThrowNaming<std::logic_error>([&] { other.GetMode(*context); },
                                            {"hands_on", "other"});
  test::ExpectThrowNaming<std::logic_error>([&] { other.UpdateModeAt(context.get()); },
                                            {"hands_on", "other"});
  test::ExpectThrowNaming<std::logic_error>([&] { other.GetImplicitFunctionState(*context); },
                                            {"hands_on", "other"});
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

/// [robot_state → RobotDynamicsEvaluator → dynamics], [cloud (10³ points) → MetaballField →
/// field], both → HandsOnController; the LWR moves a little about q0 each tick, in and out of the
/// level where the mode switches.
struct TickLoop {
  static constexpr int n = 7;
  std::unique_ptr<systems::Diagram> diagram;
  const HandsOnController* controller = nullptr;
  const constraints::MetaballField* metaballs = nullptr;
  std::unique_ptr<systems::Context> context;
  systems::Context* controller_context = nullptr;
  int state_in = -1, torque_out = -1;
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd phase = Eigen::VectorXd::LinSpaced(n, 0.0, 3.0);
  systems::Value<RobotState> state_value{
      RobotState{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)}};

  TickLoop() {
    q0 << 0.1, 0.5, -0.2, -1.2, 0.3, 0.6, 0.0;
    const RobotDynamics d0 = test::DynamicsAt(LwrModel(), q0, Eigen::VectorXd::Zero(n));
    const Eigen::Vector3d x0 = d0.tool_position;
    constraints::ImplicitFieldOptions field_options;  // R = 5 mm, r_min = 2.5 mm
    const constraints::PointCloud cloud(Grid1000(x0.x(), x0.y(), x0.z() - 0.003, 0.0025));
    systems::DiagramBuilder b;
    auto* robot = b.AddNamedSystem<multibody::RobotDynamicsEvaluator>("robot", LwrModel());
    auto* field = b.AddNamedSystem<constraints::MetaballField>("metaballs", field_options);
    auto* hands_on = b.AddNamedSystem<HandsOnController>("hands_on", n, Options(0.0, 0.05));
    state_in = b.ExportInput(robot->get_robot_state_input_port(), "robot_state");
    b.ConnectToExportedInput(state_in, hands_on->get_robot_state_input_port());
    b.Connect(robot->get_dynamics_output_port(), hands_on->get_dynamics_input_port());
    b.FixInput(field->get_cloud_input_port(), cloud);
    b.Connect(field->get_field_output_port(), hands_on->get_field_input_port());
    torque_out = b.ExportOutput(hands_on->get_torque_output_port(), "torque");
    diagram = b.Build("hands_on_tick");
    controller = hands_on;
    metaballs = field;
    context = diagram->CreateDefaultContext();
    controller_context = &controller->GetMyMutableContextFromRoot(context.get());
  }
  /// The configuration of tick k, fixed on the robot_state input, and the time t_k = k ms.
  void SetTick(int k) {
    RobotState& s = state_value.get_mutable_value<RobotState>();
    for (int j = 0; j < n; ++j) {
      s.q(j) = q0(j) + 0.004 * std::sin(0.05 * k + phase(j));
      s.v(j) = 0.2 * std::cos(0.05 * k + phase(j));
    }
    diagram->get_input_port(state_in).FixValue(context.get(), state_value);
    context->SetTime(1e-3 * k);
  }
  double Torque0() const { return diagram->get_output_port(torque_out).Eval(*context)(0); }
  bool Constrained() const {
    return controller->get_mode_output_port().Eval(*controller_context)(0) == 1.0;
  }
};

TEST(HandsOnController, FullTickRunByTheEventEngineAllocatesNothing) {
  // Each tick as the real-time executor runs it: a new q, the periodic events due at t_k (the
  // mode update and the tangent frame's), then the torque.
  TickLoop loop;
  systems::EventEngine engine(*loop.diagram, loop.context.get());
  loop.SetTick(0);
  engine.RunInitializationEvents();
  int constrained_ticks = 0, free_ticks = 0;
  auto tick = [&](int k) {
    loop.SetTick(k);
    const int ran = engine.RunPeriodicEventsDue();
    (loop.Constrained() ? constrained_ticks : free_ticks)++;
    const double tau0 = loop.Torque0();
    return ran == 2 ? tau0 : std::numeric_limits<double>::quiet_NaN();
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
  EXPECT_TRUE(std::all_of(torques.begin(), torques.end(), [](double t) {
    return std::isfinite(t);
  })) << "a tick did not run both periodic events";
  EXPECT_NE(torques[0], torques[1]);  // the ticks did compute
  EXPECT_GT(loop.controller->GetSwitchCount(*loop.controller_context), 1);
  EXPECT_EQ(loop.metaballs->num_rebuilds(loop.metaballs->GetMyContextFromRoot(*loop.context)), 1);
}

TEST(HandsOnController, FullTickThroughTheContextHelpersAllocatesNothing) {
  // The same tick stepped by hand with the controller's helpers: UpdateModeAt (what the periodic
  // events do, before the outputs at t_k), GetMode, the torque.
  TickLoop loop;
  const HandsOnController& controller = *loop.controller;
  systems::Context& cc = *loop.controller_context;
  int constrained_ticks = 0, free_ticks = 0;
  auto tick = [&](int k) {
    loop.SetTick(k);
    controller.UpdateModeAt(&cc);
    (controller.GetMode(cc) == ConstraintMode::kConstrained ? constrained_ticks : free_ticks)++;
    return loop.Torque0();
  };
  for (int k = 0; k < 200; ++k) tick(k);  // warm-up: both modes, every buffer sized
  ASSERT_GT(constrained_ticks, 0);
  ASSERT_GT(free_ticks, 0);
  constrained_ticks = free_ticks = 0;
  std::vector<double> torques(1000);
  const long allocations = test::CountAllocations([&] {
    for (int k = 0; k < 1000; ++k) torques[static_cast<size_t>(k)] = tick(200 + k);
  });
  EXPECT_EQ(allocations, 0) << allocations / 1000.0 << " per tick";
  EXPECT_GT(constrained_ticks, 0);
  EXPECT_GT(free_ticks, 0);
  EXPECT_NE(torques[0], torques[1]);  // the ticks did compute
}

}  // namespace
}  // namespace dac::control
