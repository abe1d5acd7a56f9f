// Quantile (type 7), Ranks (mean ranks for ties), Spearman.
#include "dac/systems/analysis/campaign/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dac::campaign {
namespace {

TEST(CampaignStatistics, QuantileInterpolatesOrderStatistics) {
  const std::vector<double> x = {4, 1, 3, 2};
  EXPECT_EQ(Quantile(x, 0.0), 1.0);
  EXPECT_EQ(Quantile(x, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.25), 1.75);  // numpy.quantile([1,2,3,4], 0.25)
  EXPECT_THROW(Quantile({}, 0.5), std::invalid_argument);
  EXPECT_THROW(Quantile(x, 1.5), std::invalid_argument);
}

TEST(CampaignStatistics, TiesGetTheMeanRank) {
  EXPECT_EQ(Ranks({10, 20, 20, 5}), (std::vector<double>{2, 3.5, 3.5, 1}));
}

TEST(CampaignStatistics, SpearmanIsOneForAnyMonotoneRelationAndSignedOtherwise) {
  std::vector<double> x, up, down;
  for (int i = 0; i < 20; ++i) {
    x.push_back(i);
    up.push_back(std::exp(0.3 * i));
    down.push_back(-i * i * i);
  }
  EXPECT_DOUBLE_EQ(Spearman(x, up), 1.0);
  EXPECT_DOUBLE_EQ(Spearman(x, down), -1.0);
  // 1 − 6 Σd²/(n(n²−1)) without ties: d = (0, 0, 1, −1), n = 4 → 1 − 12/60 = 0.8
  EXPECT_DOUBLE_EQ(Spearman({1, 2, 3, 4}, {1, 2, 4, 3}), 0.8);
  EXPECT_TRUE(std::isnan(Spearman({1, 2, 3}, {5, 5, 5})));
  EXPECT_TRUE(std::isnan(Spearman({1, 2}, {1, 2})));
  EXPECT_THROW(Spearman({1, 2, 3}, {1, 2}), std::invalid_argument);
}

}  // namespace
}  // namespace dac::campaign
