#include "dac/systems/primitives/abstract_pass_through.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/constant_value_source.h"

namespace dac::systems {
namespace {

RC_GTEST_PROP(AbstractPassThrough, OutputEqualsInput, (std::vector<std::string> value)) {
  AbstractPassThrough<std::vector<std::string>> pass;
  auto context = pass.CreateDefaultContext();
  pass.get_input_port().FixValue(context.get(), value);
  RC_ASSERT(pass.get_output_port().Eval(*context) == value);
}

TEST(AbstractPassThrough, CarriesItsTypeAndHasDirectFeedthrough) {
  AbstractPassThrough<std::string> pass("model");
  EXPECT_TRUE(pass.HasDirectFeedthrough(0, 0));
  EXPECT_EQ(pass.get_input_port()->get_data_type(), PortDataType::kAbstract);
  EXPECT_TRUE(pass.get_output_port()->model_value().is_a<std::string>());
}

TEST(AbstractPassThrough, ForwardsASourceInADiagram) {
  DiagramBuilder builder;
  auto* source = builder.AddSystem<ConstantValueSource<std::string>>("hello");
  auto* pass = builder.AddSystem<AbstractPassThrough<std::string>>();
  builder.Connect(source->get_output_port(), pass->get_input_port());
  builder.ExportOutput(pass->get_output_port(), "y");
  auto diagram = builder.Build();
  auto context = diagram->CreateDefaultContext();
  EXPECT_EQ(diagram->get_output_port(0).Eval<std::string>(*context), "hello");
}

}  // namespace
}  // namespace dac::systems
