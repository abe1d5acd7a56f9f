#include "dac/systems/framework/input_port.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <string>
#include <vector>

#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"
#include "test_systems.h"

namespace dac::systems {
namespace {

TEST(InputPort, DescribesItselfWithTypeAndOwner) {
  test::CountingGain gain(7);
  gain.set_name("posture_task");
  const InputPort& port = gain.get_input_port(0);
  EXPECT_EQ(port.description(), "input 'u' of 'posture_task'");
  EXPECT_EQ(port.type_description(), "vector[7]");
  EXPECT_EQ(port.size(), 7);
  EXPECT_EQ(&gain.GetInputPort("u"), &port);
  EXPECT_THROW(gain.GetInputPort("q"), std::out_of_range);
}

TEST(InputPort, RejectsTheContextOfAnotherSystem) {
  DiagramBuilder builder;
  auto* gain = builder.AddNamedSystem<test::CountingGain>("gain", 1);
  builder.ExportInput(gain->get_input_port(0), "u");
  auto diagram = builder.Build("d");
  auto context = diagram->CreateDefaultContext();
  try {
    gain->get_input_port(0).Eval(*context);
    FAIL();
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("was given the context of 'd'"), std::string::npos);
  }
}

/// One abstract input and one abstract output, both of type std::string.
class Labels final : public LeafSystem {
 public:
  Labels()
      : label_(DeclareAbstractInputPort<std::string>("label", "")),
        echo_(DeclareAbstractOutputPort<std::string>(
            "echo", "", [this](const Context& c, std::string* out) { *out = label_.Eval(c); },
            {DependencyTicket::input(label_)})) {}
  const InputPortOf<std::string>& label() const { return label_; }
  const OutputPortOf<std::string>& echo() const { return echo_; }

 private:
  InputPortOf<std::string> label_;
  OutputPortOf<std::string> echo_;
};

TEST(InputPort, AnAbstractPortReadAsAVectorIsAClearErrorNotACast) {
  Labels labels;
  labels.set_name("labels");
  auto context = labels.CreateDefaultContext();
  labels.label().FixValue(context.get(), std::string("hello"));
  EXPECT_EQ(labels.echo().Eval(*context), "hello");
  EXPECT_EQ(labels.label().get_index(), 0);
  EXPECT_EQ(labels.label()->description(), "input 'label' of 'labels'");
  try {
    labels.label().port().Eval(*context);
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("input 'label' of 'labels' carries std::"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(labels.echo().port().Eval(*context), std::logic_error);
  EXPECT_THROW(labels.label().port().Eval<int>(*context), std::logic_error);
}

TEST(InputPort, AHandleOfTheWrongTypeIsRefusedWhenMade) {
  Labels labels;
  labels.set_name("labels");
  try {
    InputPortOf<Eigen::VectorXd> wrong(labels.get_input_port(0));
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("input 'label' of 'labels' carries std::"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(OutputPortOf<double>{labels.get_output_port(0)}, std::logic_error);
}

TEST(InputPort, FixedValueIsSeenAndReplaced) {
  test::CountingGain gain(2);
  auto context = gain.CreateDefaultContext();
  EXPECT_FALSE(gain.get_input_port(0).HasValue(*context));
  gain.get_input_port(0).FixValue(context.get(), Eigen::Vector2d(1, 2));
  EXPECT_TRUE(gain.get_input_port(0).HasValue(*context));
  EXPECT_EQ(gain.get_input_port(0).Eval(*context), Eigen::Vector2d(1, 2));
  gain.get_input_port(0).FixValue(context.get(), Eigen::Vector2d(3, 4));
  EXPECT_EQ(gain.get_output_port(0).Eval(*context), Eigen::Vector2d(6, 8));
}

// y = u, read through EvalVectorInput (the direct path a calc takes to its own vector inputs).
class VectorEcho final : public LeafSystem {
 public:
  explicit VectorEcho(int size) {
    DeclareVectorInputPort("u", size);
    DeclareVectorOutputPort("y", size, &VectorEcho::CalcEcho, {DependencyTicket::input(0)});
  }

 private:
  void CalcEcho(const Context& context, Eigen::VectorXd* y) const {
    *y = EvalVectorInput(context, 0);
  }
};

// Fixing the diagram's input, the leaf's own input (directly in its subcontext, as a vector or
// as an AbstractValue) in any order: the block's calc always reads the value fixed last.
RC_GTEST_PROP(InputPort, ACalcReadsTheValueFixedLastAtAnyLevel, ()) {
  DiagramBuilder builder;
  auto* echo = builder.AddNamedSystem<VectorEcho>("echo", 3);
  builder.ExportInput(echo->get_input_port(0), "u");
  builder.ExportOutput(echo->get_output_port(0), "y");
  auto diagram = builder.Build("d");
  auto context = diagram->CreateDefaultContext();
  Context& leaf = echo->GetMyMutableContextFromRoot(context.get());
  const auto moves = *rc::gen::container<std::vector<int>>(rc::gen::inRange(0, 4));
  bool fixed = false;
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  for (const int move : moves) {
    const Eigen::Vector3d v = Eigen::Vector3d::Random();
    switch (move) {
      case 0:
        diagram->get_input_port(0).FixValue(context.get(), v);
        break;
      case 1:
        echo->get_input_port(0).FixValue(&leaf, v);
        break;
      case 2:
        diagram->get_input_port(0).FixValue(context.get(), Value<Eigen::VectorXd>(v));
        break;
      default:
        echo->get_input_port(0).FixValue(&leaf, Value<Eigen::VectorXd>(v));
        break;
    }
    fixed = true;
    last = v;
    RC_ASSERT(diagram->get_output_port(0).Eval(*context) == Eigen::VectorXd(last));
  }
  if (!fixed) RC_ASSERT_THROWS(diagram->get_output_port(0).Eval(*context));
}

}  // namespace
}  // namespace dac::systems
