#include "dac/systems/primitives/zero_order_hold.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/gain.h"
#include "dac/systems/primitives/sine.h"
#include "dac/systems/primitives/vector_logger.h"

namespace dac::systems {
namespace {

using testing::ContainsRegex;
using testing::ThrowsMessage;

TEST(ZeroOrderHold, HasNoDirectFeedthrough) {
  ZeroOrderHold zoh(0.1, 2);
  EXPECT_FALSE(zoh.HasDirectFeedthrough(0, 0));
  EXPECT_EQ(zoh.GetInputPort("u").size(), 2);
  EXPECT_EQ(zoh.GetOutputPort("y").size(), 2);
}

// sine → hold (period `period`, offset `offset`) → fine logger; a second logger samples the sine
// at the hold's own event times, so both see the same instants.
struct HoldRun {
  VectorLogger::Log held;
  VectorLogger::Log sampled;
};

HoldRun RunHold(double period, double offset, double fine_period, double duration) {
  DiagramBuilder builder;
  auto* sine = builder.AddSystem<Sine>(Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(7.0, 3.0),
                                       Eigen::Vector2d(0.3, -1.0));
  auto* zoh = builder.AddSystem<ZeroOrderHold>(period, Eigen::Vector2d(-5.0, -5.0), offset);
  auto* fine = builder.AddSystem<VectorLogger>(2, fine_period);
  auto* at_samples = builder.AddSystem<VectorLogger>(2, period, offset);
  builder.Connect(sine->get_value_output_port(), zoh->get_input_port());
  builder.Connect(zoh->get_output_port(), fine->get_input_port());
  builder.Connect(sine->get_value_output_port(), at_samples->get_input_port());
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(duration);
  return {fine->GetLog(simulator.get_context()), at_samples->GetLog(simulator.get_context())};
}

void ExpectHeldIsLastSample(const HoldRun& run, const Eigen::Vector2d& initial) {
  const auto held_t = run.held.sample_times();
  const auto sample_t = run.sampled.sample_times();
  ASSERT_GT(run.sampled.num_samples(), 2);
  int changes = 0;
  for (int k = 0; k < run.held.num_samples(); ++k) {
    // The last input sample at or before this instant (same-instant events share the time).
    int j = -1;
    while (j + 1 < run.sampled.num_samples() && sample_t[j + 1] <= held_t[k]) ++j;
    const Eigen::Vector2d expected = j < 0 ? initial : Eigen::Vector2d(run.sampled.data().col(j));
    EXPECT_EQ(Eigen::Vector2d(run.held.data().col(k)), expected) << "at t = " << held_t[k];
    if (k > 0 && run.held.data().col(k) != run.held.data().col(k - 1)) {
      ++changes;
      // It changes only at a sample time.
      EXPECT_TRUE(j >= 0 && sample_t[j] == held_t[k]) << "changed between samples at " << held_t[k];
    }
  }
  EXPECT_EQ(changes, run.sampled.num_samples() - (run.sampled.sample_times()[0] == 0 ? 1 : 0));
}

TEST(ZeroOrderHold, HoldsBetweenSamplesAndUpdatesExactlyAtSampleTimes) {
  const HoldRun run = RunHold(0.1, 0.0, 0.01, 1.0);
  EXPECT_EQ(run.sampled.num_samples(), 11);
  EXPECT_EQ(run.held.num_samples(), 101);
  ExpectHeldIsLastSample(run, Eigen::Vector2d(-5.0, -5.0));
}

TEST(ZeroOrderHold, OffsetDelaysTheFirstSampleAndTheInitialValueHoldsUntilThen) {
  const HoldRun run = RunHold(0.1, 0.05, 0.01, 0.5);
  EXPECT_EQ(run.sampled.sample_times()[0], 0.05);
  EXPECT_EQ(run.held.data().col(0), Eigen::Vector2d(-5.0, -5.0));
  EXPECT_EQ(run.held.data().col(4), Eigen::Vector2d(-5.0, -5.0));  // t = 0.04
  ExpectHeldIsLastSample(run, Eigen::Vector2d(-5.0, -5.0));
}

RC_GTEST_PROP(ZeroOrderHold, BreaksAnAlgebraicLoopAsAGeometricSequence, ()) {
  // hold → gain a → hold: x_{k+1} = a x_k, one update per sample in [0, 1].
  const double a = *rc::gen::inRange(-20, 21) / 10.0;
  const double x0 = *rc::gen::inRange(-100, 101) / 10.0;
  DiagramBuilder builder;
  auto* zoh = builder.AddSystem<ZeroOrderHold>(0.1, Eigen::VectorXd::Constant(1, x0));
  auto* gain = builder.AddSystem<Gain>(a, 1);
  builder.Connect(zoh->get_output_port(), gain->get_input_port());
  builder.Connect(gain->get_output_port(), zoh->get_input_port());
  auto diagram = builder.Build();  // no algebraic loop: the hold has no feedthrough
  Simulator simulator(*diagram);
  simulator.AdvanceTo(1.0);
  const double x =
      zoh->get_output_port().Eval(diagram->GetSubsystemContext(*zoh, simulator.get_context()))[0];
  RC_ASSERT(std::abs(x - std::pow(a, 11) * x0) <= 1e-12 * (1 + std::abs(x)));
}

TEST(ZeroOrderHold, SetHeldValueChangesTheOutput) {
  ZeroOrderHold zoh(0.5, 2);
  auto context = zoh.CreateDefaultContext();
  EXPECT_EQ(zoh.get_output_port().Eval(*context), Eigen::Vector2d::Zero());
  zoh.set_held_value(context.get(), Eigen::Vector2d(1, 2));
  EXPECT_EQ(zoh.get_output_port().Eval(*context), Eigen::Vector2d(1, 2));
}

TEST(ZeroOrderHold, RejectsInvalidArgumentsNamingThem) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([] { ZeroOrderHold z(0.0, 1); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'period'.*got 0")));
  EXPECT_THAT([] { ZeroOrderHold z(-0.1, 1); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'period'.*-0.1")));
  EXPECT_THAT([&] { ZeroOrderHold z(nan, 1); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'period'")));
  EXPECT_THAT([] { ZeroOrderHold z(0.1, 1, -1.0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'offset'")));
  EXPECT_THAT([] { ZeroOrderHold z(0.1, 0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'size'")));
  EXPECT_THAT([&] { ZeroOrderHold z(0.1, Eigen::Vector2d(0, nan)); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'initial_value'")));
}

}  // namespace
}  // namespace dac::systems
