// MakeDesign: grid size and levels, Latin hypercube strata, ranges respected, determinism.
#include "dac/diagrams/campaign/design.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <set>

namespace dac::campaign {
namespace {

Parameter Range(const std::string& key, double lo, double hi, int levels = 0) {
  Parameter p;
  p.key = key;
  p.is_range = true;
  p.lower = lo;
  p.upper = hi;
  p.levels = levels;
  return p;
}

Parameter List(const std::string& key, std::vector<nlohmann::json> values) {
  Parameter p;
  p.key = key;
  p.values = std::move(values);
  return p;
}

TEST(CampaignDesign, GridIsTheProductOfTheLevelsLastParameterFastest) {
  CampaignSpec s;
  s.design = {.type = DesignType::kGrid, .levels = 3};
  s.parameters = {Range("a", 0.0, 1.0), Range("b", 10.0, 20.0, 5), List("c", {"x", "y"})};
  const Design d = MakeDesign(s);
  ASSERT_EQ(d.size(), 3u * 5u * 2u);
  EXPECT_EQ(d.points[0][0].get<double>(), 0.0);
  EXPECT_EQ(d.points[0][1].get<double>(), 10.0);
  EXPECT_EQ(d.points[0][2], "x");
  EXPECT_EQ(d.points[1][2], "y");
  EXPECT_EQ(d.points[2][1].get<double>(), 12.5);
  EXPECT_EQ(d.points.back()[0].get<double>(), 1.0);
  EXPECT_EQ(d.points.back()[1].get<double>(), 20.0);
  std::set<std::string> distinct;
  for (const auto& p : d.points) distinct.insert(nlohmann::json(p).dump());
  EXPECT_EQ(distinct.size(), d.size());
}

TEST(CampaignDesign, OneLevelGridIsTheMidpoint) {
  CampaignSpec s;
  s.design = {.type = DesignType::kGrid, .levels = 1};
  s.parameters = {Range("a", 2.0, 4.0)};
  const Design d = MakeDesign(s);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d.points[0][0].get<double>(), 3.0);
}

RC_GTEST_PROP(CampaignDesign, LatinHypercubeHitsEveryStratumOnceWithinTheRange, ()) {
  const int n = *rc::gen::inRange(1, 60);
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  const double lo = *rc::gen::inRange(-100, 100) * 0.1;
  const double width = *rc::gen::inRange(1, 1000) * 0.01;
  CampaignSpec s;
  s.seed = seed;
  s.design = {.type = DesignType::kLatinHypercube, .points = n};
  s.parameters = {Range("a", lo, lo + width), Range("b", 0.0, 1.0), List("c", {1, 2, 3})};
  const Design d = MakeDesign(s);
  RC_ASSERT(d.size() == static_cast<std::size_t>(n));
  for (int p = 0; p < 2; ++p) {
    const Parameter& par = s.parameters[static_cast<std::size_t>(p)];
    std::set<long> strata;
    for (const auto& point : d.points) {
      const double x = point[static_cast<std::size_t>(p)].get<double>();
      RC_ASSERT(x >= par.lower);
      RC_ASSERT(x <= par.upper);
      const double u = (x - par.lower) / (par.upper - par.lower);
      strata.insert(std::min<long>(n - 1, static_cast<long>(std::floor(u * n))));
    }
    RC_ASSERT(strata.size() == static_cast<std::size_t>(n));  // each stratum exactly once
  }
  // The list is balanced: each value floor(n/3) or ceil(n/3) times.
  std::map<int, int> counts;
  for (const auto& point : d.points) ++counts[point[2].get<int>()];
  for (const auto& [v, k] : counts) RC_ASSERT(k == n / 3 || k == (n + 2) / 3);
  // Deterministic: the same spec gives the same design.
  RC_ASSERT(MakeDesign(s).points == d.points);
}

TEST(CampaignDesign, RandomIsWithinRangeDeterministicAndSeedDependent) {
  CampaignSpec s;
  s.seed = 3;
  s.design = {.type = DesignType::kRandom, .points = 200};
  s.parameters = {Range("a", 1.0, 2.0), List("b", {true, false})};
  const Design d = MakeDesign(s);
  for (const auto& p : d.points) {
    EXPECT_GE(p[0].get<double>(), 1.0);
    EXPECT_LT(p[0].get<double>(), 2.0);
  }
  EXPECT_EQ(MakeDesign(s).points, d.points);
  s.seed = 4;
  EXPECT_NE(MakeDesign(s).points, d.points);
}

TEST(CampaignDesign, IntegerKeysGetIntegers) {
  CampaignSpec s;
  s.design = {.type = DesignType::kLatinHypercube, .points = 10};
  Parameter p = Range("k", 1.0, 5.0);
  p.integer = true;
  s.parameters = {p};
  for (const auto& point : MakeDesign(s).points) {
    EXPECT_TRUE(point[0].is_number_integer()) << point[0];
    EXPECT_GE(point[0].get<int>(), 1);
    EXPECT_LE(point[0].get<int>(), 5);
  }
}

TEST(CampaignDesign, RunSeedsDependOnlyOnSeedPointAndReplicate) {
  EXPECT_EQ(RunSeed(1, 2, 0), RunSeed(1, 2, 0));
  std::set<std::uint64_t> seeds;
  for (std::size_t point = 0; point < 50; ++point) {
    for (int r = 0; r < 4; ++r) {
      const std::uint64_t s = RunSeed(1, point, r);
      EXPECT_LT(s, std::uint64_t{1} << 53);
      seeds.insert(s);
    }
  }
  EXPECT_EQ(seeds.size(), 200u);
  EXPECT_NE(RunSeed(1, 0, 0), RunSeed(2, 0, 0));
}

}  // namespace
}  // namespace dac::campaign
