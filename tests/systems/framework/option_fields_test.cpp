// Option fields: one declaration of an options struct's fields (VisitFields) checked by
// CheckOptionFields — every range and rule named with its path and value, sections nested,
// config-key quoting, enums outside their table, vector sizes and entries; Limits as a predicate.
#include "dac/systems/framework/option_fields.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace dac::systems {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

enum class Flavour { kPlain, kSpicy };
inline constexpr std::array<std::pair<Flavour, std::string_view>, 2> kFlavourNames{
    {{Flavour::kPlain, "plain"}, {Flavour::kSpicy, "spicy"}}};

struct Inner {
  double gain = 1.0;
};
template <class V>
void VisitFields(V& v, Inner& i) {
  v.Number("gain", i.gain, Limits::NonNegative());
}

struct Example {
  double rate = 10.0;
  double horizon = std::numeric_limits<double>::infinity();
  int harmonics = 2;
  Flavour flavour = Flavour::kPlain;
  Eigen::VectorXd weights = Eigen::Vector2d(0.5, 0.5);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double lo = 0.0, hi = 1.0;
  Inner inner;
};
template <class V>
void VisitFields(V& v, Example& e) {
  v.Number("rate", e.rate, Limits::Positive());
  v.Number("horizon", e.horizon, Limits::PositiveOrInfinite());
  v.Integer("harmonics", e.harmonics, Limits::Closed(1, 4));
  v.Choice("flavour", e.flavour, kFlavourNames);
  v.Vector("weights", e.weights, 2, Limits::Closed(0.0, 1.0));
  v.Vector3("centre", e.centre);
  v.Number("lo", e.lo);
  v.Number("hi", e.hi);
  v.Check(e.hi > e.lo, "hi", "must be greater than lo");
  v.Section("inner", [&](V& s) { VisitFields(s, e.inner); });
}

template <class Change>
std::string Rejection(Change change) {
  Example e;
  change(e);
  try {
    CheckOptionFields("Block", e);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(OptionFields, TheDefaultsPassAndEachRangeAndRuleIsNamedWithItsValue) {
  EXPECT_NO_THROW(CheckOptionFields("Block", Example{}));
  EXPECT_EQ(Rejection([](Example& e) { e.rate = 0.0; }),
            "Block: options.rate = 0 must be finite and > 0");
  EXPECT_EQ(Rejection([](Example& e) { e.rate = std::nan(""); }),
            "Block: options.rate = nan must be finite and > 0");
  EXPECT_EQ(Rejection([](Example& e) { e.horizon = 0.0; }),
            "Block: options.horizon = 0 must be > 0 (inf allowed)");
  EXPECT_EQ(Rejection([](Example& e) { e.harmonics = 5; }),
            "Block: options.harmonics = 5 must be in [1, 4]");
  EXPECT_EQ(Rejection([](Example& e) { e.flavour = static_cast<Flavour>(7); }),
            "Block: options.flavour = 7 is not one of its 2 named values");
  EXPECT_EQ(Rejection([](Example& e) { e.weights = Eigen::Vector3d::Zero(); }),
            "Block: options.weights has 3 entries, needs 2");
  EXPECT_EQ(Rejection([](Example& e) { e.weights[1] = 1.5; }),
            "Block: options.weights[1] = 1.5 must be finite and in [0, 1]");
  EXPECT_EQ(Rejection([](Example& e) { e.centre.y() = std::numeric_limits<double>::infinity(); }),
            "Block: options.centre[1] = inf must be finite");
  EXPECT_EQ(Rejection([](Example& e) { e.hi = e.lo; }),
            "Block: options.hi must be greater than lo");
  EXPECT_EQ(Rejection([](Example& e) { e.inner.gain = -1.0; }),
            "Block: options.inner.gain = -1 must be finite and >= 0");
}

TEST(OptionFields, AConfigKeyCheckerQuotesThePath) {
  OptionChecker checker("scenario", "plant.", true);
  Example e;
  e.inner.gain = -2.0;
  EXPECT_THAT([&] { VisitFields(checker, e); },
              ThrowsMessage<std::invalid_argument>(
                  "scenario: 'plant.inner.gain' = -2 must be finite and >= 0"));
}

RC_GTEST_PROP(OptionFields, LimitsContainExactlyTheirInterval, ()) {
  const double lo = *rc::gen::inRange(-100, 100) / 4.0;
  const double hi = lo + *rc::gen::inRange(0, 100) / 4.0;
  const bool lo_open = *rc::gen::arbitrary<bool>(), hi_open = *rc::gen::arbitrary<bool>();
  const Limits limits{lo, hi, lo_open, hi_open};
  const double x = *rc::gen::inRange(-500, 500) / 4.0;
  const bool inside = (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  RC_ASSERT(limits.Contains(x) == inside);
  RC_ASSERT(!limits.Contains(std::nan("")));
  RC_ASSERT(!limits.Contains(std::numeric_limits<double>::infinity()));
}

}  // namespace
}  // namespace dac::systems
