// JitteredHold: every delay lies in [0, max_delay) and is a function of (seed, k) only; under the
// Simulator (a diagram with continuous state, so the release witness is located) the output
// switches to the sample u(t_k) at t_k + Delay(k), holds the previous sample before that, and
// has no direct feedthrough; max_delay = 0 behaves as a ZeroOrderHold; bad arguments are named.
#include "dac/systems/primitives/jittered_hold.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/constant_vector_source.h"
#include "dac/systems/primitives/integrator.h"
#include "dac/systems/primitives/vector_logger.h"

namespace dac::systems {
namespace {

using testing::ContainsRegex;
using testing::ThrowsMessage;

RC_GTEST_PROP(JitteredHold, DelaysWithinBoundsAndDeterministicPerSeed, ()) {
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  const double period = 1e-3;
  const double max_delay = *rc::gen::inRange(0, 1000) * 1e-6;  // [0, 1) ms
  const JitteredHold a(period, 3, max_delay, seed);
  const JitteredHold b(period, 3, max_delay, seed);
  const JitteredHold other(period, 3, max_delay, seed + 1);
  int differ = 0;
  for (std::int64_t k = 0; k < 200; ++k) {
    const double d = a.Delay(k);
    RC_ASSERT(d >= 0.0);
    RC_ASSERT(d < max_delay || (max_delay == 0.0 && d == 0.0));
    RC_ASSERT(d == b.Delay(k));
    differ += d != other.Delay(k);
  }
  if (max_delay > 0.0) RC_ASSERT(differ > 190);
}

// clock (∫1 dt = t, continuous) → hold → logger after every step: the output is the sample
// time t_k of the sample it holds.
struct Switch {
  VectorLogger::Log log;
  Eigen::VectorXd release_times;  // t_k + Delay(k)
  double period;
};

Switch RunClock(double period, double max_delay, std::uint64_t seed, double duration) {
  DiagramBuilder builder;
  auto* one = builder.AddSystem<ConstantVectorSource>(Eigen::VectorXd::Ones(1));
  auto* clock = builder.AddSystem<Integrator>(1);
  auto* hold =
      builder.AddSystem<JitteredHold>(period, Eigen::VectorXd::Constant(1, -1.0), max_delay, seed);
  auto* logger = builder.AddSystem<VectorLogger>(1);
  builder.Connect(one->get_output_port(), clock->get_input_port());
  builder.Connect(clock->get_output_port(), hold->get_input_port());
  builder.Connect(hold->get_output_port(), logger->get_input_port());
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(duration);
  const int ticks = static_cast<int>(std::floor(duration / period + 1e-9)) + 1;
  Eigen::VectorXd release(ticks);
  for (int k = 0; k < ticks; ++k) release[k] = k * period + hold->Delay(k);
  return {logger->GetLog(simulator.get_context()), release, period};
}

TEST(JitteredHold, SwitchesToEachSampleAtItsDelayedTime) {
  const Switch run = RunClock(0.01, 0.008, 17, 0.3);
  const double tol = 1e-9;
  int checked = 0;
  for (int j = 0; j < run.log.num_samples(); ++j) {
    const double t = run.log.sample_times()[j];
    const double y = run.log.data()(0, j);
    // The latest sample released at or before t (none yet: the initial value).
    int k = -1;
    while (k + 1 < run.release_times.size() && run.release_times[k + 1] <= t + tol) ++k;
    if (k + 1 < run.release_times.size() && std::abs(run.release_times[k + 1] - t) < 1e-7) {
      continue;  // at a switch instant, within the root finder's tolerance
    }
    EXPECT_NEAR(y, k < 0 ? -1.0 : k * run.period, tol) << "t = " << t;
    ++checked;
  }
  EXPECT_GT(checked, 30);
  // The integrator stops at every release (a logged step ends there).
  for (int k = 0; k < run.release_times.size() - 1; ++k) {
    const auto times = run.log.sample_times();
    double nearest = 1.0;
    for (Eigen::Index j = 0; j < times.size(); ++j) {
      nearest = std::min(nearest, std::abs(times[j] - run.release_times[k]));
    }
    EXPECT_LT(nearest, 1e-9) << "release " << k << " at " << run.release_times[k];
  }
}

TEST(JitteredHold, WithoutJitterItIsAZeroOrderHold) {
  const Switch run = RunClock(0.01, 0.0, 3, 0.1);
  for (int j = 0; j < run.log.num_samples(); ++j) {
    const double t = run.log.sample_times()[j];
    // Logged after the step to t, before the events at t run.
    const double k = std::ceil(t / run.period - 1e-9) - 1;
    EXPECT_NEAR(run.log.data()(0, j), k < 0 ? -1.0 : k * run.period, 1e-9) << "t = " << t;
  }
}

TEST(JitteredHold, PortsAndNoDirectFeedthrough) {
  const JitteredHold hold(0.001, 7, 0.0005, 1);
  EXPECT_EQ(hold.GetInputPort("u").size(), 7);
  EXPECT_EQ(hold.GetOutputPort("y").size(), 7);
  EXPECT_FALSE(hold.HasDirectFeedthrough(0, 0));
}

TEST(JitteredHold, RejectsBadArgumentsNamingThem) {
  EXPECT_THAT([] { JitteredHold h(0.001, 2, 0.001, 0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("'max_delay'.*period")));
  EXPECT_THAT([] { JitteredHold h(0.001, 2, -1e-4, 0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("'max_delay'")));
  EXPECT_THAT([] { JitteredHold h(0.0, 2, 0.0, 0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("'period'")));
  EXPECT_THAT([] { JitteredHold h(0.001, 0, 0.0, 0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("'size'")));
}

}  // namespace
}  // namespace dac::systems
