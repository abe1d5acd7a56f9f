// ConstraintModeSwitch (§IV.B): ports, state, witnesses and events as the header lists them; the
// mode follows the hysteresis automaton on random level sequences (engage below f_engage,
// disengage above f_disengage, NaN keeps the mode), each switch counted with its t and f; the
// witness functions' values in each mode (and for NaN) and their directions, both through the
// declarations and in a Simulator run where they fire only at the falling crossing of f_engage
// and the rising crossing of f_disengage, at the analytic times; the initialization update puts
// the mode in line with the starting level; the periodic update runs at its due times only; the
// torque output is the active mode's input and the inactive input's source is never computed
// (counting sources: the on-demand input); and bad options and contexts name what is at fault.
#include "dac/systems/control/constraint_mode_switch.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "block_test_support.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/event_engine.h"

namespace dac::control {
namespace {

using systems::Context;
using systems::DependencyTicket;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ConstraintModeSwitchOptions Levels(double engage, double disengage) {
  ConstraintModeSwitchOptions o;
  o.engage_level = engage;
  o.disengage_level = disengage;
  return o;
}

Eigen::VectorXd Level(double f) { return Eigen::VectorXd::Constant(1, f); }

/// A vector[n] source whose value is a function of time, counting its computations: it stands
/// for a hierarchy feeding one of the switch's torque inputs.
class CountingTorqueSource final : public systems::LeafSystem {
 public:
  CountingTorqueSource(int n, double scale) : scale_(scale) {
    DeclareVectorOutputPort("torque", n,
                            [this](const Context& c, Eigen::VectorXd* out) {
                              ++calls;
                              *out = Eigen::VectorXd::LinSpaced(out->size(), 1.0, 2.0) * scale_ *
                                     (1.0 + c.get_time());
                            },
                            {DependencyTicket::time()});
  }
  Eigen::VectorXd ValueAt(int n, double t) const {
    return Eigen::VectorXd::LinSpaced(n, 1.0, 2.0) * scale_ * (1.0 + t);
  }
  mutable int calls = 0;

 private:
  double scale_;
};

/// A level scripted by time: f(t) = levels[k] on [k·dt, (k+1)·dt) (the last one afterwards).
class ScriptedLevel final : public systems::LeafSystem {
 public:
  ScriptedLevel(std::vector<double> levels, double dt) : levels_(std::move(levels)), dt_(dt) {
    DeclareVectorOutputPort(
        "level", 1,
        [this](const Context& c, Eigen::VectorXd* out) { (*out)(0) = At(c.get_time()); },
        {DependencyTicket::time()});
  }
  double At(double t) const {
    const auto k = static_cast<size_t>(std::max(0.0, std::floor(t / dt_ + 1e-9)));
    return levels_[std::min(k, levels_.size() - 1)];
  }

 private:
  std::vector<double> levels_;
  double dt_;
};

/// A continuous level f(t) = c + a cos ωt (state [f, ḟ], f̈ = −ω² (f − c)).
class OscillatingLevel final : public systems::LeafSystem {
 public:
  OscillatingLevel(double center, double amplitude, double omega) : center_(center), omega_(omega) {
    DeclareContinuousState(Eigen::Vector2d(center + amplitude, 0.0));
    DeclareVectorOutputPort(
        "level", 1,
        [](const Context& c, Eigen::VectorXd* out) { (*out)(0) = c.get_continuous_state()[0]; },
        {DependencyTicket::xc()});
  }
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> xdot) const override {
    xdot[0] = c.get_continuous_state()[1];
    xdot[1] = -omega_ * omega_ * (c.get_continuous_state()[0] - center_);
  }

 private:
  double center_, omega_;
};

/// [level source, free and constrained counting sources] → switch, in one diagram.
template <class LevelSource>
struct SwitchLoop {
  std::unique_ptr<systems::Diagram> diagram;
  const ConstraintModeSwitch* block = nullptr;
  const CountingTorqueSource* free = nullptr;
  const CountingTorqueSource* constrained = nullptr;
  std::unique_ptr<Context> context;
  int torque = -1;

  template <class... Args>
  SwitchLoop(int n, const ConstraintModeSwitchOptions& options, Args&&... level_args) {
    systems::DiagramBuilder b;
    auto* level = b.AddNamedSystem<LevelSource>("level", std::forward<Args>(level_args)...);
    auto* f = b.AddNamedSystem<CountingTorqueSource>("free_source", n, 1.0);
    auto* c = b.AddNamedSystem<CountingTorqueSource>("constrained_source", n, -3.0);
    auto* s = b.AddNamedSystem<ConstraintModeSwitch>("switch", n, options);
    b.Connect(level->get_output_port(0), s->get_level_input_port());
    b.Connect(f->get_output_port(0), s->get_free_torque_input_port());
    b.Connect(c->get_output_port(0), s->get_constrained_torque_input_port());
    torque = b.ExportOutput(s->get_torque_output_port(), "torque");
    diagram = b.Build("switch_loop");
    block = s;
    free = f;
    constrained = c;
    context = diagram->CreateDefaultContext();
  }
  Context& switch_context() { return block->GetMyMutableContextFromRoot(context.get()); }
  const Eigen::VectorXd& Torque() { return diagram->get_output_port(torque).Eval(*context); }
};

/// A lone switch with its inputs fixed (level f, torques of zeros).
struct Lone {
  ConstraintModeSwitch block;
  std::unique_ptr<Context> context;
  Lone(int n, const ConstraintModeSwitchOptions& options)
      : block(n, options), context(block.CreateDefaultContext()) {
    block.get_free_torque_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(n));
    block.get_constrained_torque_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(n));
  }
  void SetLevel(double f) { block.get_level_input_port().FixValue(context.get(), Level(f)); }
};

TEST(ConstraintModeSwitch, PortsStateWitnessesAndEventsAreAsDocumented) {
  const ConstraintModeSwitch block(7, Levels(-0.1, 0.2));
  ASSERT_EQ(block.num_input_ports(), 3);
  ASSERT_EQ(block.num_output_ports(), 3);
  EXPECT_EQ(block.get_level_input_port().get_name(), "level");
  EXPECT_EQ(block.get_level_input_port().size(), 1);
  EXPECT_EQ(block.get_free_torque_input_port().get_name(), "free_torque");
  EXPECT_EQ(block.get_free_torque_input_port().size(), 7);
  EXPECT_EQ(block.get_constrained_torque_input_port().get_name(), "constrained_torque");
  EXPECT_EQ(block.get_constrained_torque_input_port().size(), 7);
  EXPECT_EQ(block.get_torque_output_port().get_name(), "torque");
  EXPECT_EQ(block.get_torque_output_port().size(), 7);
  EXPECT_EQ(block.get_mode_output_port().get_name(), "mode");
  EXPECT_EQ(block.get_mode_output_port().size(), 1);
  EXPECT_EQ(block.get_last_switch_output_port().get_name(), "last_switch");
  EXPECT_EQ(block.get_last_switch_output_port().size(), 3);
  EXPECT_EQ(block.num_continuous_states(), 0);
  EXPECT_EQ(block.num_abstract_states(), 0);
  ASSERT_EQ(block.num_discrete_state_groups(), 1);
  EXPECT_EQ(block.mode_switch().engage_level(), -0.1);
  EXPECT_EQ(block.mode_switch().disengage_level(), 0.2);
  // The torque reads its inputs on demand; mode and last_switch depend on the state only.
  EXPECT_TRUE(block.HasDirectFeedthrough(block.get_free_torque_input_port().get_index(),
                                         block.get_torque_output_port().get_index()));
  EXPECT_TRUE(block.HasDirectFeedthrough(block.get_constrained_torque_input_port().get_index(),
                                         block.get_torque_output_port().get_index()));
  EXPECT_FALSE(block.HasDirectFeedthrough(block.get_level_input_port().get_index(),
                                          block.get_torque_output_port().get_index()));
  for (const auto* out : {&block.get_mode_output_port(), &block.get_last_switch_output_port()}) {
    for (int i = 0; i < 3; ++i) EXPECT_FALSE(block.HasDirectFeedthrough(i, out->get_index()));
  }

  ASSERT_EQ(block.witnesses().size(), 2u);
  EXPECT_EQ(block.witnesses()[0].name, "engage");
  EXPECT_EQ(block.witnesses()[0].direction, systems::WitnessDirection::kPositiveThenNonPositive);
  EXPECT_EQ(block.witnesses()[0].event.action(), systems::EventAction::kUnrestrictedUpdate);
  EXPECT_EQ(block.witnesses()[1].name, "disengage");
  EXPECT_EQ(block.witnesses()[1].direction, systems::WitnessDirection::kNegativeThenNonNegative);
  EXPECT_EQ(block.witnesses()[1].event.action(), systems::EventAction::kUnrestrictedUpdate);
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

  ConstraintModeSwitchOptions o = Levels(0.0, 0.1);
  o.use_witnesses = false;
  EXPECT_TRUE(ConstraintModeSwitch(3, o).witnesses().empty());
  o.use_witnesses = true;
  o.update_period = 0.0;
  const ConstraintModeSwitch witnesses_only(3, o);
  ASSERT_EQ(witnesses_only.events().size(), 1u);
  EXPECT_EQ(witnesses_only.events()[0].trigger, systems::EventTrigger::kInitialization);
  EXPECT_EQ(witnesses_only.witnesses().size(), 2u);

  // State [mode, switches, t, f]: free, none, NaN, NaN; or constrained from the options.
  auto context = block.CreateDefaultContext();
  const Eigen::VectorXd& xd = context->get_discrete_state(0);
  ASSERT_EQ(xd.size(), ConstraintModeSwitch::kModeStateSize);
  EXPECT_EQ(xd(ConstraintModeSwitch::kMode), 0.0);
  EXPECT_EQ(xd(ConstraintModeSwitch::kSwitchCount), 0.0);
  EXPECT_TRUE(std::isnan(xd(ConstraintModeSwitch::kLastSwitchTime)));
  EXPECT_TRUE(std::isnan(xd(ConstraintModeSwitch::kLastSwitchLevel)));
  EXPECT_EQ(block.GetMode(*context), ConstraintMode::kFree);
  EXPECT_EQ(block.get_mode_output_port().Eval(*context)(0), 0.0);
  const Eigen::VectorXd& record = block.get_last_switch_output_port().Eval(*context);
  EXPECT_EQ(record(0), 0.0);
  EXPECT_TRUE(std::isnan(record(1)));
  EXPECT_TRUE(std::isnan(record(2)));
  block.SetMode(context.get(), ConstraintMode::kConstrained);
  EXPECT_EQ(block.get_mode_output_port().Eval(*context)(0), 1.0);
  EXPECT_EQ(block.GetSwitchCount(*context), 0);  // SetMode is not a switch
  o = Levels(0.0, 0.1);
  o.initial_mode = ConstraintMode::kConstrained;
  const ConstraintModeSwitch starts_constrained(3, o);
  auto c2 = starts_constrained.CreateDefaultContext();
  EXPECT_EQ(starts_constrained.GetMode(*c2), ConstraintMode::kConstrained);
  EXPECT_EQ(starts_constrained.GetSwitchCount(*c2), 0);
}

RC_GTEST_PROP(ConstraintModeSwitch, ModeFollowsTheHysteresisAutomaton, ()) {
  const double f_engage = *rc::gen::inRange(-100, 100) * 1e-3;
  const double f_disengage = f_engage + *rc::gen::inRange(1, 200) * 1e-3;
  Lone s(2, Levels(f_engage, f_disengage));
  // Levels around both thresholds, some NaN (a lost sample).
  const auto draws = *rc::gen::container<std::vector<int>>(
      80,
      rc::gen::weightedOneOf<int>({{10, rc::gen::inRange(-300, 400)}, {1, rc::gen::just(999)}}));
  bool constrained = false;
  int switches = 0;
  double last_t = kNaN, last_f = kNaN;
  for (size_t k = 0; k < draws.size(); ++k) {
    const double f = draws[k] == 999 ? kNaN : f_engage + draws[k] * 1e-3;
    const double t = 1e-3 * static_cast<double>(k);
    s.SetLevel(f);
    s.context->SetTime(t);
    // The reference automaton (§IV.B), written out.
    const bool was = constrained;
    if (!std::isnan(f)) {
      if (!constrained && f < f_engage) constrained = true;
      if (was && f > f_disengage) constrained = false;
    }
    const ConstraintMode expected =
        constrained ? ConstraintMode::kConstrained : ConstraintMode::kFree;
    RC_ASSERT(s.block.NextMode(*s.context) == expected);
    s.block.UpdateModeAt(s.context.get());
    RC_ASSERT(s.block.GetMode(*s.context) == expected);
    RC_ASSERT(s.block.get_mode_output_port().Eval(*s.context)(0) == (constrained ? 1.0 : 0.0));
    if (std::isnan(f) || (f >= f_engage && f <= f_disengage)) RC_ASSERT(constrained == was);
    if (constrained != was) {
      ++switches;
      last_t = t;
      last_f = f;
    }
    RC_ASSERT(s.block.GetSwitchCount(*s.context) == switches);
    const Eigen::VectorXd& record = s.block.get_last_switch_output_port().Eval(*s.context);
    RC_ASSERT(record(0) == static_cast<double>(switches));
    if (switches > 0) {
      RC_ASSERT(s.block.GetLastSwitchTime(*s.context) == last_t);
      RC_ASSERT(s.block.GetLastSwitchLevel(*s.context) == last_f);
      RC_ASSERT(record(1) == last_t);
      RC_ASSERT(record(2) == last_f);
    } else {
      RC_ASSERT(std::isnan(record(1)) && std::isnan(record(2)));
    }
  }
  RC_CLASSIFY(switches > 1, "switched both ways");
}

TEST(ConstraintModeSwitch, AtTheThresholdsTheModeIsKept) {
  // Strict inequalities: f = f_engage does not engage, f = f_disengage does not disengage.
  Lone s(1, Levels(0.0, 0.1));
  s.SetLevel(0.0);
  s.block.UpdateModeAt(s.context.get());
  EXPECT_EQ(s.block.GetMode(*s.context), ConstraintMode::kFree);
  s.SetLevel(-1e-12);
  s.block.UpdateModeAt(s.context.get());
  EXPECT_EQ(s.block.GetMode(*s.context), ConstraintMode::kConstrained);
  s.SetLevel(0.1);
  s.block.UpdateModeAt(s.context.get());
  EXPECT_EQ(s.block.GetMode(*s.context), ConstraintMode::kConstrained);
  s.SetLevel(0.1 + 1e-12);
  s.block.UpdateModeAt(s.context.get());
  EXPECT_EQ(s.block.GetMode(*s.context), ConstraintMode::kFree);
  EXPECT_EQ(s.block.GetSwitchCount(*s.context), 2);
}

TEST(ConstraintModeSwitch, WitnessValuesFollowTheModeAndNaNKeepsThemAwayFromZero) {
  const double f_engage = -0.02, f_disengage = 0.05;
  Lone s(2, Levels(f_engage, f_disengage));
  const auto& engage = s.block.witnesses()[0].function;
  const auto& disengage = s.block.witnesses()[1].function;
  for (const double f : {-0.5, -0.02, 0.0, 0.03, 0.05, 0.7}) {
    s.SetLevel(f);
    s.block.SetMode(s.context.get(), ConstraintMode::kFree);
    EXPECT_EQ(engage(*s.context), f - f_engage) << f;  // active while free
    EXPECT_EQ(disengage(*s.context), -1.0) << f;       // a constant below zero while free
    s.block.SetMode(s.context.get(), ConstraintMode::kConstrained);
    EXPECT_EQ(engage(*s.context), 1.0) << f;  // a constant above zero while constrained
    EXPECT_EQ(disengage(*s.context), f - f_disengage) << f;
  }
  // A NaN level: each witness sits on the far side of zero from its crossing.
  s.SetLevel(kNaN);
  s.block.SetMode(s.context.get(), ConstraintMode::kFree);
  EXPECT_EQ(engage(*s.context), 1.0);
  EXPECT_EQ(disengage(*s.context), -1.0);
  s.block.SetMode(s.context.get(), ConstraintMode::kConstrained);
  EXPECT_EQ(engage(*s.context), 1.0);
  EXPECT_EQ(disengage(*s.context), -1.0);
}

TEST(ConstraintModeSwitch, WitnessEventsSwitchAndRecordTheCrossing) {
  // The events attached to the witnesses, run as a driver runs them at a located crossing.
  SwitchLoop<ScriptedLevel> loop(2, Levels(0.0, 0.1), std::vector<double>{-0.004}, 1.0);
  systems::EventEngine engine(*loop.diagram, loop.context.get());
  ASSERT_EQ(engine.num_witnesses(), 2);
  Context& sc = loop.switch_context();
  loop.context->SetTime(0.25);
  const int engage_only[2] = {1, 0};
  engine.RunWitnessEvents(engage_only);
  EXPECT_EQ(loop.block->GetMode(sc), ConstraintMode::kConstrained);
  EXPECT_EQ(loop.block->GetSwitchCount(sc), 1);
  EXPECT_EQ(loop.block->GetLastSwitchTime(sc), 0.25);
  EXPECT_EQ(loop.block->GetLastSwitchLevel(sc), -0.004);
  // The engage event again while constrained changes nothing (it records only a change).
  engine.RunWitnessEvents(engage_only);
  EXPECT_EQ(loop.block->GetSwitchCount(sc), 1);
  loop.context->SetTime(0.5);
  const int disengage_only[2] = {0, 1};
  engine.RunWitnessEvents(disengage_only);
  EXPECT_EQ(loop.block->GetMode(sc), ConstraintMode::kFree);
  EXPECT_EQ(loop.block->GetSwitchCount(sc), 2);
  EXPECT_EQ(loop.block->GetLastSwitchTime(sc), 0.5);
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

TEST(ConstraintModeSwitch, WitnessesFireOnlyFallingThroughEngageAndRisingThroughDisengage) {
  // f(t) = c + a cos ωt starts above f_disengage, falls through f_disengage (free: no switch) and
  // f_engage (engage), rises through f_engage (constrained: no switch) and f_disengage
  // (disengage). The switches come at the analytic crossing times, and only those two.
  const double c = 0.05, a = 0.1, omega = 3.0, f_engage = 0.0, f_disengage = 0.1;
  const double t_engage = std::acos((f_engage - c) / a) / omega;
  const double t_disengage = (2 * std::numbers::pi - std::acos((f_disengage - c) / a)) / omega;
  ConstraintModeSwitchOptions o = Levels(f_engage, f_disengage);
  o.update_period = 0.0;  // witnesses alone
  SwitchLoop<OscillatingLevel> loop(2, o, c, a, omega);
  systems::Simulator sim(*loop.diagram, nullptr, Tight());
  const auto sc = [&]() -> const Context& {
    return loop.block->GetMyContextFromRoot(sim.get_context());
  };
  sim.Initialize();
  EXPECT_EQ(loop.block->GetMode(sc()), ConstraintMode::kFree);
  sim.AdvanceTo(std::numbers::pi / omega);  // the bottom: f = c − a < f_engage
  EXPECT_EQ(loop.block->GetMode(sc()), ConstraintMode::kConstrained);
  EXPECT_EQ(loop.block->GetSwitchCount(sc()), 1);
  EXPECT_NEAR(loop.block->GetLastSwitchTime(sc()), t_engage, 1e-8);
  EXPECT_NEAR(loop.block->GetLastSwitchLevel(sc()), f_engage, 1e-8);
  sim.AdvanceTo(2 * std::numbers::pi / omega - 0.05);  // near the top again, before the next fall
  EXPECT_EQ(loop.block->GetMode(sc()), ConstraintMode::kFree);
  EXPECT_EQ(loop.block->GetSwitchCount(sc()), 2);
  EXPECT_NEAR(loop.block->GetLastSwitchTime(sc()), t_disengage, 1e-8);
  EXPECT_NEAR(loop.block->GetLastSwitchLevel(sc()), f_disengage, 1e-8);
  EXPECT_EQ(sim.get_statistics().root_crossings, 2);
}

TEST(ConstraintModeSwitch, InitializationPutsTheModeInLineWithTheStartingLevel) {
  struct Case {
    ConstraintMode initial;
    double f;
    ConstraintMode expected;
    int switches;
  };
  for (const Case& k :
       {Case{ConstraintMode::kFree, -0.01, ConstraintMode::kConstrained, 1},
        Case{ConstraintMode::kFree, 0.05, ConstraintMode::kFree, 0},
        Case{ConstraintMode::kConstrained, 0.05, ConstraintMode::kConstrained, 0},
        Case{ConstraintMode::kConstrained, 0.2, ConstraintMode::kFree, 1},
        Case{ConstraintMode::kFree, kNaN, ConstraintMode::kFree, 0},
        Case{ConstraintMode::kConstrained, kNaN, ConstraintMode::kConstrained, 0}}) {
    SCOPED_TRACE("f = " + std::to_string(k.f));
    ConstraintModeSwitchOptions o = Levels(0.0, 0.1);
    o.initial_mode = k.initial;
    o.update_period = 0.0;  // the initialization update alone
    SwitchLoop<ScriptedLevel> loop(2, o, std::vector<double>{k.f}, 1.0);
    systems::EventEngine engine(*loop.diagram, loop.context.get());
    engine.RunInitializationEvents();
    const Context& sc = loop.switch_context();
    EXPECT_EQ(loop.block->GetMode(sc), k.expected);
    EXPECT_EQ(loop.block->GetSwitchCount(sc), k.switches);
    if (k.switches > 0) {
      EXPECT_EQ(loop.block->GetLastSwitchTime(sc), 0.0);
      EXPECT_EQ(loop.block->GetLastSwitchLevel(sc), k.f);
    }
  }
}

TEST(ConstraintModeSwitch, PeriodicUpdateRunsAtItsDueTimesCountingSwitches) {
  // The level changes every 1 ms; the update runs every 2 ms, so it sees only the even samples:
  // the 1 ms dip below f_engage at 3 ms is missed, the one at 6–7 ms is caught at 6 ms.
  const std::vector<double> levels = {0.05,  0.05, 0.05, -0.01, 0.05, 0.05, -0.02,
                                      -0.02, 0.05, 0.09, 0.15,  0.15, 0.15};
  ConstraintModeSwitchOptions o = Levels(0.0, 0.1);
  o.use_witnesses = false;
  o.update_period = 2e-3;
  SwitchLoop<ScriptedLevel> loop(2, o, levels, 1e-3);
  systems::EventEngine engine(*loop.diagram, loop.context.get());
  engine.RunInitializationEvents();
  const Context& sc = loop.switch_context();
  std::vector<int> ran;
  std::vector<ConstraintMode> modes;
  for (int k = 0; k < static_cast<int>(levels.size()); ++k) {
    loop.context->SetTime(1e-3 * k);
    ran.push_back(engine.RunPeriodicEventsDue());
    modes.push_back(loop.block->GetMode(sc));
  }
  for (size_t k = 0; k < ran.size(); ++k) EXPECT_EQ(ran[k], k % 2 == 0 ? 1 : 0) << k;
  using M = ConstraintMode;
  const std::vector<M> expected = {
      M::kFree, M::kFree,        M::kFree,        M::kFree,        M::kFree,
      M::kFree, M::kConstrained, M::kConstrained, M::kConstrained, M::kConstrained,
      M::kFree, M::kFree,        M::kFree};
  EXPECT_EQ(modes, expected);
  EXPECT_EQ(loop.block->GetSwitchCount(sc), 2);
  EXPECT_NEAR(loop.block->GetLastSwitchTime(sc), 10e-3, 1e-15);
  EXPECT_EQ(loop.block->GetLastSwitchLevel(sc), 0.15);
}

TEST(ConstraintModeSwitch, TorqueIsTheActiveInputAndTheOtherSourceIsNeverComputed) {
  const int n = 3;
  SwitchLoop<ScriptedLevel> loop(n, Levels(0.0, 0.1), std::vector<double>{0.05}, 1.0);
  Context& sc = loop.switch_context();
  // Free: the free input, and the constrained source not computed at all.
  EXPECT_EQ(loop.Torque(), loop.free->ValueAt(n, 0.0));
  EXPECT_EQ(loop.free->calls, 1);
  EXPECT_EQ(loop.constrained->calls, 0);
  loop.Torque();  // cached
  EXPECT_EQ(loop.free->calls, 1);
  // Both sources change with time: the torque follows the free one, the other stays idle.
  for (int k = 1; k <= 5; ++k) {
    loop.context->SetTime(0.1 * k);
    EXPECT_EQ(loop.Torque(), loop.free->ValueAt(n, 0.1 * k));
  }
  EXPECT_EQ(loop.free->calls, 6);
  EXPECT_EQ(loop.constrained->calls, 0);
  // Constrained: the torque is recomputed from the constrained input (a mode change invalidates
  // it), and now the free source is idle.
  loop.block->SetMode(&sc, ConstraintMode::kConstrained);
  EXPECT_EQ(loop.Torque(), loop.constrained->ValueAt(n, 0.5));
  EXPECT_EQ(loop.constrained->calls, 1);
  for (int k = 6; k <= 8; ++k) {
    loop.context->SetTime(0.1 * k);
    EXPECT_EQ(loop.Torque(), loop.constrained->ValueAt(n, 0.1 * k));
  }
  EXPECT_EQ(loop.constrained->calls, 4);
  EXPECT_EQ(loop.free->calls, 6);
  // Back to free: the free source is brought up to date on demand.
  loop.block->SetMode(&sc, ConstraintMode::kFree);
  EXPECT_EQ(loop.Torque(), loop.free->ValueAt(n, 0.8));
  EXPECT_EQ(loop.free->calls, 7);
  EXPECT_EQ(loop.constrained->calls, 4);
}

TEST(ConstraintModeSwitch, EitherTorqueInputInvalidatesTheTorque) {
  // Fixed torque inputs: a new value on the active input changes the torque; a new value on the
  // inactive one invalidates it too (then recomputed from the active input, unchanged).
  Lone s(2, Levels(0.0, 0.1));
  s.SetLevel(0.05);
  const int entry = s.block.get_torque_output_port()->cache_index();
  s.block.get_free_torque_input_port().FixValue(s.context.get(), Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(s.block.get_torque_output_port().Eval(*s.context), Eigen::Vector2d(1.0, 2.0));
  s.block.get_constrained_torque_input_port().FixValue(s.context.get(), Eigen::Vector2d(5.0, 6.0));
  EXPECT_FALSE(s.context->is_cache_entry_valid(entry));
  EXPECT_EQ(s.block.get_torque_output_port().Eval(*s.context), Eigen::Vector2d(1.0, 2.0));
  s.block.get_free_torque_input_port().FixValue(s.context.get(), Eigen::Vector2d(3.0, 4.0));
  EXPECT_EQ(s.block.get_torque_output_port().Eval(*s.context), Eigen::Vector2d(3.0, 4.0));
  s.block.SetMode(s.context.get(), ConstraintMode::kConstrained);
  EXPECT_EQ(s.block.get_torque_output_port().Eval(*s.context), Eigen::Vector2d(5.0, 6.0));
  // The level does not enter the torque: a new level leaves it cached.
  s.SetLevel(-1.0);
  EXPECT_TRUE(s.context->is_cache_entry_valid(entry));
}

TEST(ConstraintModeSwitch, BadOptionsNameTheOption) {
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { ConstraintModeSwitch(0, ConstraintModeSwitchOptions{}); }, {"num_joints", "0"});
  test::ExpectThrowNaming<std::invalid_argument>([] { ConstraintModeSwitch(3, Levels(0.1, 0.1)); },
                                                 {"disengage_level", "engage_level"});
  test::ExpectThrowNaming<std::invalid_argument>([] { ConstraintModeSwitch(3, Levels(0.2, 0.1)); },
                                                 {"disengage_level"});
  test::ExpectThrowNaming<std::invalid_argument>([] { ConstraintModeSwitch(3, Levels(kNaN, 0.1)); },
                                                 {"engage_level"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { ConstraintModeSwitch(3, Levels(0.0, std::numeric_limits<double>::infinity())); },
      {"disengage_level"});
  for (const double period : {-1e-3, kNaN, std::numeric_limits<double>::infinity()}) {
    ConstraintModeSwitchOptions o;
    o.update_period = period;
    test::ExpectThrowNaming<std::invalid_argument>([&] { ConstraintModeSwitch(3, o); },
                                                   {"update_period"});
  }
  ConstraintModeSwitchOptions o;
  o.use_witnesses = false;
  o.update_period = 0.0;
  test::ExpectThrowNaming<std::invalid_argument>([&] { ConstraintModeSwitch(3, o); },
                                                 {"use_witnesses", "update_period"});
}

TEST(ConstraintModeSwitch, BadContextsAndMissingInputsNameWhatIsAtFault) {
  ConstraintModeSwitch block(2, Levels(0.0, 0.1));
  block.set_name("switch");
  ConstraintModeSwitch other(2, Levels(0.0, 0.1));
  other.set_name("other");
  auto context = block.CreateDefaultContext();
  test::ExpectThrowNaming<std::invalid_argument>([&] { other.GetMode(*context); },
                                                 {"GetMode", "switch", "other"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { other.SetMode(context.get(), ConstraintMode::kFree); }, {"SetMode"});
  test::ExpectThrowNaming<std::invalid_argument>([&] { other.UpdateModeAt(context.get()); },
                                                 {"UpdateModeAt"});
  test::ExpectThrowNaming<std::invalid_argument>([&] { other.GetSwitchCount(*context); },
                                                 {"GetSwitchCount"});
  // The level is needed to decide; the torque input of the active mode to compute the torque.
  test::ExpectThrowNaming<std::logic_error>([&] { block.NextMode(*context); }, {"level", "switch"});
  test::ExpectThrowNaming<std::logic_error>([&] { block.get_torque_output_port().Eval(*context); },
                                            {"free_torque", "switch"});
  block.get_free_torque_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(2));
  EXPECT_NO_THROW(block.get_torque_output_port().Eval(*context));  // the other is not read
  block.SetMode(context.get(), ConstraintMode::kConstrained);
  test::ExpectThrowNaming<std::logic_error>([&] { block.get_torque_output_port().Eval(*context); },
                                            {"constrained_torque", "switch"});
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_free_torque_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(3)); },
      {"free_torque", "2", "3"});
}

}  // namespace
}  // namespace dac::control
