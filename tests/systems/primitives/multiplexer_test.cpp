#include "dac/systems/primitives/multiplexer.h"

#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

namespace dac::systems {
namespace {

using testing::ContainsRegex;
using testing::ThrowsMessage;

RC_GTEST_PROP(Multiplexer, OutputIsTheInputsStackedInOrder, ()) {
  // 1 to 6 ports of 1 to 4 elements, drawn by count (a filter on the size discarded most draws
  // at large rapidcheck sizes and made the property give up).
  const auto count = static_cast<std::size_t>(*rc::gen::inRange(1, 7));
  const auto sizes = *rc::gen::container<std::vector<int>>(count, rc::gen::inRange(1, 5));
  Multiplexer mux(sizes);
  auto context = mux.CreateDefaultContext();
  std::vector<double> expected;
  for (size_t i = 0; i < sizes.size(); ++i) {
    const auto v = *rc::gen::container<std::vector<int>>(static_cast<size_t>(sizes[i]),
                                                         rc::gen::inRange(-1000, 1001));
    Eigen::VectorXd u(sizes[i]);
    for (int e = 0; e < sizes[i]; ++e) {
      u[e] = v[static_cast<size_t>(e)] * 0.5;
      expected.push_back(u[e]);
    }
    mux.get_input_port(static_cast<int>(i)).FixValue(context.get(), u);
  }
  const Eigen::VectorXd& y = mux.get_output_port().Eval(*context);
  RC_ASSERT(y.size() == static_cast<Eigen::Index>(expected.size()));
  for (size_t k = 0; k < expected.size(); ++k)
    RC_ASSERT(y[static_cast<Eigen::Index>(k)] == expected[k]);
}

TEST(Multiplexer, ScalarInputsPortsOffsetsAndFeedthrough) {
  Multiplexer mux(3);
  EXPECT_EQ(mux.num_input_ports(), 3);
  EXPECT_EQ(mux.get_output_port().size(), 3);
  EXPECT_EQ(mux.GetInputPort("u1").size(), 1);
  EXPECT_EQ(mux.input_offset(2), 2);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(mux.HasDirectFeedthrough(i, 0));
  Multiplexer sized(std::vector<int>{2, 3});
  EXPECT_EQ(sized.input_offset(1), 2);
  EXPECT_EQ(sized.GetOutputPort("y").size(), 5);
}

TEST(Multiplexer, RejectsInvalidArgumentsNamingThem) {
  EXPECT_THAT(
      [] { Multiplexer m(std::vector<int>{}); },
      ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'input_sizes' is empty")));
  EXPECT_THAT(
      [] {
        Multiplexer m(std::vector<int>{2, 0});
      },
      ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'input_sizes\\[1\\]'")));
  EXPECT_THAT([] { Multiplexer m(0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'num_scalar_inputs'")));
}

}  // namespace
}  // namespace dac::systems
