#include "dac/systems/primitives/demultiplexer.h"

#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/multiplexer.h"
#include "dac/systems/primitives/pass_through.h"

namespace dac::systems {
namespace {

using testing::ContainsRegex;
using testing::ThrowsMessage;

RC_GTEST_PROP(Demultiplexer, OutputsAreConsecutiveSlicesOfTheInput, ()) {
  // 1 to 6 ports of 1 to 4 elements, drawn by count (a filter on the size discarded most draws
  // at large rapidcheck sizes and made the property give up).
  const auto count = static_cast<std::size_t>(*rc::gen::inRange(1, 7));
  const auto sizes = *rc::gen::container<std::vector<int>>(count, rc::gen::inRange(1, 5));
  Demultiplexer demux(sizes);
  int total = 0;
  for (int s : sizes) total += s;
  RC_ASSERT(demux.get_input_port().size() == total);
  const auto v = *rc::gen::container<std::vector<int>>(static_cast<size_t>(total),
                                                       rc::gen::inRange(-1000, 1001));
  Eigen::VectorXd u(total);
  for (int k = 0; k < total; ++k) u[k] = v[static_cast<size_t>(k)] * 0.25;
  auto context = demux.CreateDefaultContext();
  demux.get_input_port().FixValue(context.get(), u);
  int offset = 0;
  for (size_t i = 0; i < sizes.size(); ++i) {
    const Eigen::VectorXd& y = demux.get_output_port(static_cast<int>(i)).Eval(*context);
    RC_ASSERT(y.size() == sizes[i]);
    for (int e = 0; e < sizes[i]; ++e) RC_ASSERT(y[e] == u[offset + e]);
    offset += sizes[i];
  }
}

// Mux(demux(u)) = u, wired in a diagram.
TEST(Demultiplexer, MultiplexerUndoesItInADiagram) {
  DiagramBuilder builder;
  const std::vector<int> sizes{1, 3, 2};
  auto* in = builder.AddSystem<PassThrough>(6);
  auto* demux = builder.AddSystem<Demultiplexer>(sizes);
  auto* mux = builder.AddSystem<Multiplexer>(sizes);
  builder.Connect(in->get_output_port(), demux->get_input_port());
  for (int i = 0; i < 3; ++i) builder.Connect(demux->get_output_port(i), mux->get_input_port(i));
  builder.ExportInput(in->get_input_port(), "u");
  builder.ExportOutput(mux->get_output_port(), "y");
  auto diagram = builder.Build();
  auto context = diagram->CreateDefaultContext();
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(6, -2.5, 3.0);
  diagram->get_input_port(0).FixValue(context.get(), u);
  EXPECT_EQ(diagram->get_output_port(0).Eval(*context), u);
}

TEST(Demultiplexer, EvenSplitPortsAndFeedthrough) {
  Demultiplexer demux(6, 2);
  EXPECT_EQ(demux.num_output_ports(), 3);
  EXPECT_EQ(demux.GetOutputPort("y2").size(), 2);
  EXPECT_EQ(demux.output_offset(2), 4);
  for (int o = 0; o < 3; ++o) EXPECT_TRUE(demux.HasDirectFeedthrough(0, o));
}

TEST(Demultiplexer, RejectsInvalidArgumentsNamingThem) {
  EXPECT_THAT(
      [] { Demultiplexer d(std::vector<int>{}); },
      ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'output_sizes' is empty")));
  EXPECT_THAT(
      [] {
        Demultiplexer d(std::vector<int>{3, -1});
      },
      ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'output_sizes\\[1\\]'")));
  EXPECT_THAT([] { Demultiplexer d(5, 2); }, ThrowsMessage<std::invalid_argument>(ContainsRegex(
                                                 "argument 'output_size'.*does not divide")));
}

}  // namespace
}  // namespace dac::systems
