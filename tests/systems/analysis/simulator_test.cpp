#include "dac/systems/analysis/simulator.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <regex>
#include <vector>

#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"
#include "sampled_loop.h"

namespace dac::systems {
namespace {

const IntegratorScheme kAllSchemes[] = {IntegratorScheme::kCvodeBdf, IntegratorScheme::kCvodeAdams,
                                        IntegratorScheme::kArkodeExplicitRk};

SimulatorConfig Accurate(IntegratorScheme scheme) {
  SimulatorConfig config;
  config.integrator = scheme;
  config.nonlinear_solver = scheme == IntegratorScheme::kCvodeAdams
                                ? NonlinearSolverType::kFixedPoint
                                : NonlinearSolverType::kNewton;
  config.relative_tolerance = 1e-10;
  config.absolute_tolerance = 1e-12;
  config.progress_bar = false;
  return config;
}

// ẋ = A x + b, for a 2×2 A.
class LinearOde final : public LeafSystem {
 public:
  LinearOde(Eigen::Matrix2d a, Eigen::Vector2d b, Eigen::Vector2d x0) : a_(a), b_(b) {
    DeclareContinuousState(x0);
  }
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> d) const override {
    d = a_ * c.get_continuous_state() + b_;
  }

 private:
  Eigen::Matrix2d a_;
  Eigen::Vector2d b_;
};

// Decoupled scalar rates keep the analytic solution simple: x_i(t) = (x0 + b/a) e^{a t} − b/a.
RC_GTEST_PROP(Simulator, LinearOdeMatchesItsAnalyticSolution, ()) {
  const double a0 = -*rc::gen::inRange(1, 300) / 100.0;
  const double a1 = *rc::gen::inRange(-100, 50) / 100.0;
  RC_PRE(std::abs(a1) > 1e-3);
  const double b0 = *rc::gen::inRange(-200, 200) / 100.0;
  const double b1 = *rc::gen::inRange(-200, 200) / 100.0;
  const Eigen::Vector2d x0(*rc::gen::inRange(-100, 100) / 10.0,
                           *rc::gen::inRange(-100, 100) / 10.0);
  const Eigen::Matrix2d a = Eigen::Vector2d(a0, a1).asDiagonal();
  const IntegratorScheme scheme = *rc::gen::elementOf(
      std::vector<IntegratorScheme>(std::begin(kAllSchemes), std::end(kAllSchemes)));
  LinearOde ode(a, Eigen::Vector2d(b0, b1), x0);
  Simulator simulator(ode, nullptr, Accurate(scheme));
  const double t = 2.0;
  simulator.AdvanceTo(t);
  const auto x = simulator.get_context().get_continuous_state();
  const double e0 = (x0[0] + b0 / a0) * std::exp(a0 * t) - b0 / a0;
  const double e1 = (x0[1] + b1 / a1) * std::exp(a1 * t) - b1 / a1;
  RC_ASSERT(std::abs(x[0] - e0) < 1e-6 * (1 + std::abs(e0)));
  RC_ASSERT(std::abs(x[1] - e1) < 1e-6 * (1 + std::abs(e1)));
}

TEST(Simulator, UndampedOscillatorKeepsItsEnergyOver100Periods) {
  for (IntegratorScheme scheme : kAllSchemes) {
    Eigen::Matrix2d a;
    a << 0, 1, -1, 0;
    LinearOde oscillator(a, Eigen::Vector2d::Zero(), Eigen::Vector2d(1, 0));
    Simulator simulator(oscillator, nullptr, Accurate(scheme));
    simulator.AdvanceTo(200 * std::numbers::pi);
    const auto x = simulator.get_context().get_continuous_state();
    const double energy = 0.5 * x.squaredNorm();
    EXPECT_NEAR(energy, 0.5, 1e-5) << "scheme " << static_cast<int>(scheme);
    EXPECT_NEAR(x[0], 1.0, 1e-4);
    EXPECT_GT(simulator.get_statistics().steps, 100);
    EXPECT_GT(simulator.get_statistics().rhs_evaluations, simulator.get_statistics().steps);
  }
}

// Records the time of every periodic event; optionally continuous state too.
class Clocked final : public LeafSystem {
 public:
  Clocked(double period, double offset, bool continuous) {
    if (continuous) DeclareContinuousState(Eigen::VectorXd::Ones(1));
    const int log = DeclareScratch(std::vector<double>());
    DeclarePeriodicDiscreteUpdateEvent(period, offset, [](const Context&, DiscreteValues* next) {
      next->get_mutable_vector(0)[0] += 1;
    });
    DeclarePeriodicPublishEvent(period, offset, [log](const Context& c) {
      c.get_mutable_scratch<std::vector<double>>(log).push_back(c.get_time());
    });
    DeclareDiscreteState(1);
    log_ = log;
  }
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> d) const override {
    d = -c.get_continuous_state();
  }
  const std::vector<double>& times(const Context& c) const {
    return c.get_mutable_scratch<std::vector<double>>(log_);
  }

 private:
  int log_ = 0;
};

TEST(Simulator, PeriodicEventsHappenAtExactTickTimes) {
  Clocked clocked(0.001, 0.0, true);
  SimulatorConfig config = NonStiffConfig();
  config.progress_bar = false;
  Simulator simulator(clocked, nullptr, config);
  simulator.AdvanceTo(1.0);
  const auto& times = clocked.times(simulator.get_context());
  ASSERT_EQ(times.size(), 1001u);
  for (size_t k = 0; k < times.size(); ++k) ASSERT_EQ(times[k], static_cast<double>(k) * 0.001);
  EXPECT_EQ(simulator.get_context().get_discrete_state(0)[0], 1001);
  EXPECT_NEAR(simulator.get_context().get_continuous_state()[0], std::exp(-1.0), 1e-3);
}

TEST(Simulator, AMillionPeriodsDoNotDrift) {
  Clocked clocked(0.001, 0.0005, false);
  Simulator simulator(clocked);
  simulator.AdvanceTo(1000.0);
  const auto& times = clocked.times(simulator.get_context());
  ASSERT_EQ(times.size(), 1000000u);
  EXPECT_EQ(times.back(), 0.0005 + 999999.0 * 0.001);
  double accumulated = 0.0005;  // what naive t += period would give
  for (int k = 0; k < 999999; ++k) accumulated += 0.001;
  EXPECT_NE(accumulated, times.back()) << "the naive sum happens to be exact; test is moot";
  EXPECT_NEAR(times.back(), 999.9995, 1e-12);
}

// Bouncing ball: h, v; a witness on h (falling) reverses v with restitution e.
class BouncingBall final : public LeafSystem {
 public:
  BouncingBall(double h0, double restitution) {
    DeclareContinuousState(Eigen::Vector2d(h0, 0.0));
    const int log = DeclareScratch(std::vector<double>());
    log_ = log;
    DeclareWitnessFunction(
        "ground", WitnessDirection::kPositiveThenNonPositive,
        [](const Context& c) { return c.get_continuous_state()[0]; },
        UnrestrictedUpdate([restitution, log](const Context& c, State* next) {
          c.get_mutable_scratch<std::vector<double>>(log).push_back(c.get_time());
          next->get_mutable_continuous_state()[0] = 0.0;
          next->get_mutable_continuous_state()[1] = -restitution * c.get_continuous_state()[1];
        }));
  }
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> d) const override {
    d[0] = c.get_continuous_state()[1];
    d[1] = -9.81;
  }
  const std::vector<double>& impacts(const Context& c) const {
    return c.get_mutable_scratch<std::vector<double>>(log_);
  }

 private:
  int log_ = 0;
};

TEST(Simulator, WitnessLocatesEachBounceWithinTolerance) {
  for (IntegratorScheme scheme : kAllSchemes) {
    const double h0 = 1.0, e = 0.8, g = 9.81;
    BouncingBall ball(h0, e);
    Simulator simulator(ball, nullptr, Accurate(scheme));
    simulator.AdvanceTo(2.0);
    const auto& impacts = ball.impacts(simulator.get_context());
    ASSERT_GE(impacts.size(), 3u);
    // t1 = √(2h0/g); each next flight lasts 2 e^k v1 / g.
    const double v1 = std::sqrt(2 * g * h0);
    double expected = v1 / g;
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(impacts[k], expected, 1e-6) << "bounce " << k;
      expected += 2 * std::pow(e, static_cast<double>(k + 1)) * v1 / g;
    }
    EXPECT_EQ(simulator.get_statistics().root_crossings, static_cast<int64_t>(impacts.size()));
    EXPECT_GE(simulator.get_context().get_continuous_state()[0], -1e-6);
  }
}

// x = sin t as a 2-state oscillator; a witness on x − 0.5 in a chosen direction.
class Threshold final : public LeafSystem {
 public:
  explicit Threshold(WitnessDirection direction) {
    DeclareContinuousState(Eigen::Vector2d(0.0, 1.0));
    const int log = DeclareScratch(std::vector<double>());
    log_ = log;
    DeclareWitnessFunction(
        "half", direction, [](const Context& c) { return c.get_continuous_state()[0] - 0.5; },
        Publish([log](const Context& c) {
          c.get_mutable_scratch<std::vector<double>>(log).push_back(c.get_time());
        }));
  }
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> d) const override {
    d[0] = c.get_continuous_state()[1];
    d[1] = -c.get_continuous_state()[0];
  }
  const std::vector<double>& crossings(const Context& c) const {
    return c.get_mutable_scratch<std::vector<double>>(log_);
  }

 private:
  int log_ = 0;
};

TEST(Simulator, ThresholdCrossingsAreFoundInTheRequestedDirection) {
  using std::numbers::pi;
  const double up = pi / 6, down = 5 * pi / 6;
  struct Case {
    WitnessDirection direction;
    std::vector<double> expected;
  } cases[] = {
      {WitnessDirection::kNegativeThenNonNegative, {up, up + 2 * pi}},
      {WitnessDirection::kPositiveThenNonPositive, {down, down + 2 * pi}},
      {WitnessDirection::kCrossesZero, {up, down, up + 2 * pi, down + 2 * pi}},
  };
  for (const Case& c : cases) {
    Threshold system(c.direction);
    Simulator simulator(system, nullptr, Accurate(IntegratorScheme::kCvodeBdf));
    simulator.AdvanceTo(4 * pi - 0.1);
    const auto& found = system.crossings(simulator.get_context());
    ASSERT_EQ(found.size(), c.expected.size());
    for (size_t k = 0; k < found.size(); ++k) EXPECT_NEAR(found[k], c.expected[k], 1e-6);
  }
}

// ẋ = −x + u with u = −K x held over each period h (test::Plant, test::SampledController).
std::unique_ptr<Diagram> SampledLoop(double gain, double h) {
  DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<test::Plant>("plant");
  auto* controller = builder.AddNamedSystem<test::SampledController>("controller", gain, h);
  builder.Connect(plant->get_x_output_port(), controller->get_x_input_port());
  builder.Connect(controller->get_u_output_port(), plant->get_u_input_port());
  return builder.Build("loop");
}

// Hand-written reference: x_{k+1} = e^{−h} x_k + (1 − e^{−h}) u_k, u_k = −K x_k, from x_0 = 1.
double ExactSampledLoop(double gain, double h, int ticks) {
  double x = 1.0;
  for (int k = 0; k < ticks; ++k) x = std::exp(-h) * x + (1 - std::exp(-h)) * (-gain * x);
  return x;
}

TEST(Simulator, SampledControllerOnContinuousPlantMatchesExactDiscretisation) {
  const double gain = 3.0, h = 0.001;
  const auto diagram = SampledLoop(gain, h);
  const double x = ExactSampledLoop(gain, h, 1000);
  for (IntegratorScheme scheme : kAllSchemes) {
    Simulator simulator(*diagram, nullptr, Accurate(scheme));
    simulator.AdvanceTo(1.0);
    EXPECT_NEAR(simulator.get_context().get_continuous_state()[0], x, 1e-8);
    EXPECT_EQ(simulator.get_statistics().discrete_updates, 1000 + 1);
  }
}

// With reuse_step_size_after_reinit, a restart at each 1 kHz tick tries the last step grown up
// to the next tick: on a smooth plant that is one step per tick (the last step alone would be
// half a tick after the first restart cut one short, and stay there), and as accurate as the
// integrator's own choice of first step, which takes about twice the steps.
TEST(Simulator, ReusedStepAfterReinitGrowsToOneStepPerTick) {
  const double gain = 3.0, h = 0.001;
  const auto diagram = SampledLoop(gain, h);
  const double x = ExactSampledLoop(gain, h, 1000);
  for (IntegratorScheme scheme :
       {IntegratorScheme::kCvodeAdams, IntegratorScheme::kArkodeExplicitRk}) {
    SCOPED_TRACE(static_cast<int>(scheme));
    double error[2];
    long steps[2];
    for (bool reuse : {false, true}) {
      SimulatorConfig config = NonStiffConfig();
      config.integrator = scheme;
      config.reuse_step_size_after_reinit = reuse;
      config.progress_bar = false;
      Simulator simulator(*diagram, nullptr, config);
      simulator.AdvanceTo(1.0);
      EXPECT_EQ(simulator.get_statistics().reinitializations, 1000);
      error[reuse] = std::abs(simulator.get_context().get_continuous_state()[0] - x);
      steps[reuse] = simulator.get_statistics().steps;
    }
    EXPECT_LE(steps[true], 1050);
    EXPECT_GE(steps[false], 2000);
    EXPECT_LE(error[true], 2.0 * error[false] + 1e-12);
  }
}

// explicit_rk_order picks ARKODE's table of that order: the stages per step (derivative
// evaluations per step) grow with the order, a higher order needs fewer steps at the same
// tolerance, and every order is accurate on the oscillator.
TEST(Simulator, ExplicitRungeKuttaOrderPicksTheMethod) {
  Eigen::Matrix2d a;
  a << 0, 1, -1, 0;
  double last_rhs_per_step = 0.0;
  long last_steps = 0;
  for (int order : {2, 3, 4, 5}) {
    SCOPED_TRACE(order);
    LinearOde oscillator(a, Eigen::Vector2d::Zero(), Eigen::Vector2d(1, 0));
    SimulatorConfig config = Accurate(IntegratorScheme::kArkodeExplicitRk);
    config.relative_tolerance = 1e-7;
    config.absolute_tolerance = 1e-9;
    config.explicit_rk_order = order;
    Simulator simulator(oscillator, nullptr, config);
    simulator.AdvanceTo(2 * std::numbers::pi);
    const auto x = simulator.get_context().get_continuous_state();
    EXPECT_NEAR(x[0], 1.0, 1e-4);
    EXPECT_NEAR(x[1], 0.0, 1e-4);
    const auto& stats = simulator.get_statistics();
    const double rhs_per_step =
        static_cast<double>(stats.rhs_evaluations) / static_cast<double>(stats.steps);
    EXPECT_GT(rhs_per_step, last_rhs_per_step);
    if (last_steps != 0) {
      EXPECT_LT(stats.steps, last_steps);
    }
    last_rhs_per_step = rhs_per_step;
    last_steps = stats.steps;
  }
  for (int order : {1, 7, 9, -3}) {
    SimulatorConfig bad;
    bad.integrator = IntegratorScheme::kArkodeExplicitRk;
    bad.explicit_rk_order = order;
    try {
      bad.Validate();
      FAIL() << order;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("SimulatorConfig.explicit_rk_order = " +
                                           std::to_string(order)),
                std::string::npos)
          << e.what();
    }
  }
}

class Exploding final : public LeafSystem {
 public:
  Exploding() { DeclareContinuousState(Eigen::VectorXd::Ones(3)); }
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> d) const override {
    d.setZero();
    if (c.get_time() > 0.5) d[2] = std::nan("");
  }
};

TEST(Simulator, NonFiniteDerivativeNamesSystemTimeAndFlag) {
  for (IntegratorScheme scheme : kAllSchemes) {
    Exploding system;
    system.set_name("exploding");
    Simulator simulator(system, nullptr, Accurate(scheme));
    try {
      simulator.AdvanceTo(1.0);
      FAIL() << "no exception";
    } catch (const SimulationError& e) {
      EXPECT_TRUE(std::regex_search(
          e.what(), std::regex("failed at t = [0-9.]+ integrating 'exploding': .*RHSFUNC_FAIL.*"
                               "system 'exploding' returned a non-finite time derivative "
                               "\\(xdot\\[2\\] = nan\\) at t = (0\\.[5-9]|1)")))
          << e.what();
    }
  }
}

TEST(Simulator, TooMuchWorkReportsCvodesFlagName) {
  Eigen::Matrix2d a;
  a << 0, 1, -1, 0;
  LinearOde oscillator(a, Eigen::Vector2d::Zero(), Eigen::Vector2d(1, 0));
  oscillator.set_name("oscillator");
  SimulatorConfig config = Accurate(IntegratorScheme::kCvodeBdf);
  config.max_steps_between_events = 5;
  Simulator simulator(oscillator, nullptr, config);
  try {
    simulator.AdvanceTo(100.0);
    FAIL();
  } catch (const SimulationError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("integrating 'oscillator' took more than 5 "
                                                       "steps .*: TOO_MUCH_WORK")))
        << e.what();
  }
}

TEST(Simulator, MonitorCanStopTheRun) {
  BouncingBall ball(1.0, 0.5);
  Simulator simulator(ball, nullptr, Accurate(IntegratorScheme::kCvodeBdf));
  simulator.set_monitor([](const Context& c) {
    return c.get_time() >= 0.25 ? MonitorResult::kTerminate : MonitorResult::kContinue;
  });
  EXPECT_EQ(simulator.AdvanceTo(10.0), SimulatorStatus::kReachedTermination);
  EXPECT_GE(simulator.get_context().get_time(), 0.25);
  EXPECT_LT(simulator.get_context().get_time(), 1.0);
}

TEST(Simulator, RejectsBadRequestsClearly) {
  Exploding system;
  Simulator simulator(system);
  simulator.AdvanceTo(0.1);
  EXPECT_THROW(simulator.AdvanceTo(0.05), std::invalid_argument);
  EXPECT_THROW(simulator.AdvanceTo(std::nan("")), std::invalid_argument);
  SimulatorConfig bad;
  bad.relative_tolerance = -1;
  EXPECT_THROW(Simulator(system, nullptr, bad), std::invalid_argument);
  test::Plant plant;
  plant.set_name("plant");
  Simulator unfed(plant);
  try {
    unfed.Initialize();
    FAIL();
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("input 'u' of 'plant' (vector[1]) has no value"),
              std::string::npos);
  }
}

TEST(Simulator, PacingKeepsSimTimeBehindWallTime) {
  Clocked clocked(0.01, 0.0, true);
  SimulatorConfig config = NonStiffConfig();
  config.target_realtime_rate = 1.0;
  config.progress_bar = false;
  Simulator simulator(clocked, nullptr, config);
  simulator.AdvanceTo(0.2);
  EXPECT_GE(simulator.get_statistics().wall_time_s, 0.19);
}

}  // namespace
}  // namespace dac::systems
