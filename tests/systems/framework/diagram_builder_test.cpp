#include "dac/systems/framework/diagram_builder.h"

#include <gtest/gtest.h>

#include <regex>
#include <type_traits>

#include "test_systems.h"

namespace dac::systems {
namespace {

#define EXPECT_THROW_MATCHING(statement, pattern)                                \
  do {                                                                           \
    try {                                                                        \
      statement;                                                                 \
      ADD_FAILURE() << "no exception from " #statement;                          \
    } catch (const std::exception& e) {                                          \
      EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern))) << e.what(); \
    }                                                                            \
  } while (false)

class TextSource final : public LeafSystem {
 public:
  TextSource() {
    DeclareAbstractOutputPort<std::string>("text", std::string(),
                                           [](const Context&, std::string* s) { *s = "hi"; },
                                           {DependencyTicket::nothing()});
  }
};

class TextSink final : public LeafSystem {
 public:
  TextSink() {
    text = DeclareAbstractInputPort<std::string>("text", std::string()).port().get_index();
    DeclareAbstractInputPort<int>("number", 0);
  }
  int text = -1;
};

TEST(DiagramBuilder, SizeMismatchNamesBothPortsAndSizes) {
  DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<test::Constant>("plant", Eigen::Vector3d::Zero());
  auto* task = builder.AddNamedSystem<test::CountingGain>("posture_task", 7);
  EXPECT_THROW_MATCHING(
      builder.Connect(plant->get_output_port(0), task->get_input_port(0)),
      "^DiagramBuilder::Connect: output 'y' of 'plant' has size 3, input 'u' of 'posture_task' "
      "needs size 7$");
}

TEST(DiagramBuilder, TypeMismatchNamesBothTypes) {
  DiagramBuilder builder;
  auto* source = builder.AddNamedSystem<TextSource>("source");
  auto* sink = builder.AddNamedSystem<TextSink>("sink");
  EXPECT_THROW_MATCHING(builder.Connect(source->get_output_port(0), sink->get_input_port(1)),
                        "output 'text' of 'source' carries std::.*string.*, input 'number' of "
                        "'sink' needs int");
}

TEST(DiagramBuilder, VectorToAbstractIsRejected) {
  DiagramBuilder builder;
  auto* c = builder.AddNamedSystem<test::Constant>("c", Eigen::Vector3d::Zero());
  auto* sink = builder.AddNamedSystem<TextSink>("sink");
  EXPECT_THROW_MATCHING(builder.Connect(c->get_output_port(0), sink->get_input_port(0)),
                        "output 'y' of 'c' is a vector\\[3\\], input 'text' of 'sink' is abstract "
                        "\\(std::.*string.*\\): a vector port connects only to a vector port");
}

TEST(DiagramBuilder, InputConnectedTwiceIsRejected) {
  DiagramBuilder builder;
  auto* c1 = builder.AddNamedSystem<test::Constant>("c1", Eigen::Vector2d::Zero());
  auto* c2 = builder.AddNamedSystem<test::Constant>("c2", Eigen::Vector2d::Zero());
  auto* g = builder.AddNamedSystem<test::CountingGain>("g", 2);
  builder.Connect(c1->get_output_port(0), g->get_input_port(0));
  EXPECT_THROW_MATCHING(builder.Connect(c2->get_output_port(0), g->get_input_port(0)),
                        "input 'u' of 'g' is already connected \\(to output 'y' of 'c1'\\)");
}

TEST(DiagramBuilder, UnconnectedInputAtBuildIsListed) {
  DiagramBuilder builder;
  builder.AddNamedSystem<test::CountingGain>("lonely", 4);
  EXPECT_THROW_MATCHING(builder.Build("d"),
                        "Build\\('d'\\): inputs with no source .*\n  input 'u' of 'lonely' "
                        "\\(vector\\[4\\]\\)");
}

TEST(DiagramBuilder, FixedInputIsNotUnconnected) {
  DiagramBuilder builder;
  auto* g = builder.AddNamedSystem<test::CountingGain>("g", 2, 5.0);
  builder.FixInput(g->get_input_port(0), Eigen::Vector2d(1, 2));
  builder.ExportOutput(g->get_output_port(0), "y");
  auto diagram = builder.Build();
  auto context = diagram->CreateDefaultContext();
  EXPECT_EQ(diagram->get_output_port(0).Eval(*context), Eigen::Vector2d(5, 10));
  DiagramBuilder other;
  auto* h = other.AddNamedSystem<test::CountingGain>("h", 2);
  EXPECT_THROW_MATCHING(other.FixInput(h->get_input_port(0), Eigen::Vector3d::Zero()),
                        "needs size 2, was given size 3");
}

TEST(DiagramBuilder, AnExportedOutputIsFoundByItsNameBeforeBuild) {
  DiagramBuilder builder;
  auto* g = builder.AddNamedSystem<test::CountingGain>("g", 2, 5.0);
  auto* h = builder.AddNamedSystem<test::CountingGain>("h", 2, 1.0);
  builder.FixInput(g->get_input_port(0), Eigen::Vector2d(1, 2));
  builder.Connect(g->get_output_port(0), h->get_input_port(0));
  EXPECT_EQ(builder.FindExportedOutput("y"), nullptr);
  builder.ExportOutput(g->get_output_port(0), "y");
  builder.ExportOutput(h->get_output_port(0), "z");
  EXPECT_EQ(builder.FindExportedOutput("y"), &g->get_output_port(0));
  EXPECT_EQ(builder.FindExportedOutput("z"), &h->get_output_port(0));
  EXPECT_EQ(builder.FindExportedOutput("g_y"), nullptr);
}

TEST(DiagramBuilder, DuplicateNamesAreRejected) {
  DiagramBuilder builder;
  builder.AddNamedSystem<test::CountingGain>("twin", 1);
  EXPECT_THROW_MATCHING(builder.AddNamedSystem<test::CountingGain>("twin", 1),
                        "a system named 'twin' was already added");
}

TEST(DiagramBuilder, SystemFromElsewhereIsRejected) {
  DiagramBuilder builder;
  test::CountingGain outsider(1);
  outsider.set_name("outsider");
  auto* c = builder.AddNamedSystem<test::Constant>("c", Eigen::VectorXd::Zero(1));
  EXPECT_THROW_MATCHING(builder.Connect(c->get_output_port(0), outsider.get_input_port(0)),
                        "belongs to 'outsider', which was not added to this builder");
}

TEST(DiagramBuilder, AlgebraicLoopIsListedHopByHop) {
  DiagramBuilder builder;
  auto* a = builder.AddNamedSystem<test::CountingGain>("a", 1);
  auto* b = builder.AddNamedSystem<test::CountingGain>("b", 1);
  builder.Connect(a->get_output_port(0), b->get_input_port(0));
  builder.Connect(b->get_output_port(0), a->get_input_port(0));
  EXPECT_THROW_MATCHING(
      builder.Build("loop"),
      "algebraic loop .*: (input 'u' of 'a' -> output 'y' of 'a' -> input 'u' of "
      "'b' -> output 'y' of 'b' -> input 'u' of 'a'|output 'y' of 'a' -> input "
      "'u' of 'b' -> output 'y' of 'b' -> input 'u' of 'a' -> output 'y' of 'a')");
}

TEST(DiagramBuilder, LoopThroughStateIsFine) {
  DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<test::FirstOrder>("plant", -1.0, 1.0, 0.0, true);
  auto* gain = builder.AddNamedSystem<test::CountingGain>("gain", 1, -1.0);
  builder.Connect(plant->get_output_port(0), gain->get_input_port(0));
  builder.Connect(gain->get_output_port(0), plant->get_input_port(0));
  EXPECT_NO_THROW(builder.Build("feedback"));
}

// Typed ports: connecting different types does not compile.
template <class B, class O, class I>
concept CanConnect = requires(B& b, const O& o, const I& i) {
  b.Connect(o, i);
};
static_assert(
    CanConnect<DiagramBuilder, OutputPortOf<Eigen::VectorXd>, InputPortOf<Eigen::VectorXd>>);
static_assert(!CanConnect<DiagramBuilder, OutputPortOf<std::string>, InputPortOf<Eigen::VectorXd>>);
static_assert(!CanConnect<DiagramBuilder, OutputPortOf<int>, InputPortOf<double>>);

TEST(DiagramBuilder, TypedConnectCompilesForMatchingTypes) {
  DiagramBuilder builder;
  auto* source = builder.AddNamedSystem<TextSource>("source");
  auto* sink = builder.AddNamedSystem<TextSink>("sink");
  builder.Connect(OutputPortOf<std::string>(source->get_output_port(0)),
                  InputPortOf<std::string>(sink->get_input_port(sink->text)));
  builder.FixInput(sink->get_input_port(1), 3);
  EXPECT_NO_THROW(builder.Build());
}

}  // namespace
}  // namespace dac::systems
