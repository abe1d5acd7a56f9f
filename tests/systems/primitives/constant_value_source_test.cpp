#include "dac/systems/primitives/constant_value_source.h"

#include <map>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

namespace dac::systems {
namespace {

using Map = std::map<std::string, int>;

RC_GTEST_PROP(ConstantValueSource, OutputIsTheValueAtAnyTime, (Map value, unsigned time_ms)) {
  ConstantValueSource<Map> source(value);
  auto context = source.CreateDefaultContext();
  context->SetTime(time_ms * 1e-3);
  RC_ASSERT(source.get_output_port().Eval(*context) == value);
}

TEST(ConstantValueSource, IsComputedOnceAndDependsOnNoTime) {
  ConstantValueSource<std::string> source("constant");
  auto context = source.CreateDefaultContext();
  EXPECT_EQ(source.get_output_port().Eval(*context), "constant");
  context->SetTime(5.0);
  // Depends on nothing: a new time leaves the cached value valid.
  EXPECT_TRUE(context->is_cache_entry_valid(source.get_output_port()->cache_index()));
  EXPECT_EQ(source.value(), "constant");
}

}  // namespace
}  // namespace dac::systems
