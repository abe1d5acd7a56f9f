#include "dac/systems/primitives/abstract_zero_order_hold.h"

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"

namespace dac::systems {
namespace {

using testing::ContainsRegex;
using testing::ThrowsMessage;
using Samples = std::vector<double>;

// A test source (not a mock): outputs {t} as an abstract value.
class TimeSource final : public LeafSystem {
 public:
  TimeSource()
      : t_(DeclareAbstractOutputPort<Samples>(
            "t", Samples{}, [](const Context& c, Samples* out) { *out = Samples{c.get_time()}; },
            {DependencyTicket::time()})) {}
  const OutputPortOf<Samples>& get_output_port() const { return t_; }

 private:
  OutputPortOf<Samples> t_;
};

TEST(AbstractZeroOrderHold, HasNoDirectFeedthroughAndCarriesItsType) {
  AbstractZeroOrderHold<std::string> zoh(0.1, "initial");
  EXPECT_FALSE(zoh.HasDirectFeedthrough(0, 0));
  EXPECT_TRUE(zoh.get_input_port()->model_value().is_a<std::string>());
  auto context = zoh.CreateDefaultContext();
  EXPECT_EQ(zoh.get_output_port().Eval(*context), "initial");
  zoh.set_held_value(context.get(), "set");
  EXPECT_EQ(zoh.get_output_port().Eval(*context), "set");
}

RC_GTEST_PROP(AbstractZeroOrderHold, HoldsTheValueOfTheLastSampleTime, ()) {
  // period p = 0.1, offset o ∈ {0, 0.05}; at t the output is the source's value at the last
  // sample time o + k p ≤ t (or the initial value before the first).
  const double offset = *rc::gen::element(0.0, 0.05);
  const int k_end = *rc::gen::inRange(0, 30);
  const double t_end = 0.013 + k_end * 0.1 * 0.5;
  DiagramBuilder builder;
  auto* source = builder.AddSystem<TimeSource>();
  auto* zoh = builder.AddSystem<AbstractZeroOrderHold<Samples>>(0.1, Samples{-1.0}, offset);
  builder.Connect(source->get_output_port(), zoh->get_input_port());
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(t_end);
  const Samples& held =
      zoh->get_output_port().Eval(diagram->GetSubsystemContext(*zoh, simulator.get_context()));
  RC_ASSERT(held.size() == 1u);
  if (t_end < offset) {
    RC_ASSERT(held[0] == -1.0);
  } else {
    const double k = std::floor((t_end - offset) / 0.1 + 1e-9);
    RC_ASSERT(std::abs(held[0] - (offset + k * 0.1)) <= 1e-12);
  }
}

TEST(AbstractZeroOrderHold, RejectsInvalidArgumentsNamingThem) {
  EXPECT_THAT([] { AbstractZeroOrderHold<int> z(0.0, 1); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'period'")));
  EXPECT_THAT([] { AbstractZeroOrderHold<int> z(0.1, 1, -0.5); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'offset'")));
}

}  // namespace
}  // namespace dac::systems
