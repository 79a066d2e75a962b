#include "eval/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace swarmfuse::eval {
namespace {

TEST(StatisticsTest, QuantilesInterpolateBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({10, 0}, 0.95), 9.5);
  EXPECT_DOUBLE_EQ(Quantile({1, 2, 3, 4, 5}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile({1, 2, 3, 4, 5}, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(Quantile({7}, 0.9), 7.0);
}

TEST(StatisticsTest, NothingIsNaNAndABadQuantileThrows) {
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_THROW(Quantile({1.0}, 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse::eval
