// tools/statistics: Student t quantiles and intervals, and Wilson intervals, against tables.

#include "tools/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

namespace pursuit::tools {
namespace {

TEST(StatisticsTest, StudentQuantileMatchesTables) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.7062047, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.3026527, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.7764451, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 9), 2.2621572, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 30), 2.0422725, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), 1.9599640, 1e-5);
  EXPECT_NEAR(student_t_quantile(0.995, 4), 4.6040949, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.025, 4), -2.7764451, 1e-6);
  EXPECT_DOUBLE_EQ(student_t_quantile(0.5, 3), 0.0);
  EXPECT_TRUE(std::isnan(student_t_quantile(1.0, 3)));
  EXPECT_TRUE(std::isnan(student_t_quantile(0.9, 0)));
}

TEST(StatisticsTest, TIntervalOfFiveSeeds) {
  const Interval i = t_interval({0.9, 0.8, 1.0, 0.95, 0.85});
  EXPECT_EQ(i.n, 5u);
  EXPECT_NEAR(i.mean, 0.9, 1e-12);
  // s = sqrt(0.025 / 4), half = t(0.975, 4) * s / sqrt(5)
  EXPECT_NEAR(i.lo, 0.9 - 2.7764451 * std::sqrt(0.00125), 1e-6);
  EXPECT_NEAR(i.hi, 0.9 + 2.7764451 * std::sqrt(0.00125), 1e-6);
}

TEST(StatisticsTest, TIntervalClipsToUnitAndNeedsTwoValues) {
  const Interval clipped = t_interval({1.0, 0.5});
  EXPECT_DOUBLE_EQ(clipped.hi, 1.0);
  EXPECT_DOUBLE_EQ(clipped.lo, 0.0);
  const Interval raw = t_interval({1.0, 0.5}, 0.95, false);
  EXPECT_NEAR(raw.hi, 0.75 + 12.7062047 * 0.25, 1e-6);
  const Interval one = t_interval({0.4});
  EXPECT_DOUBLE_EQ(one.mean, 0.4);
  EXPECT_TRUE(std::isnan(one.lo));
  EXPECT_TRUE(std::isnan(one.hi));
  const Interval same = t_interval({0.3, 0.3, 0.3});
  EXPECT_DOUBLE_EQ(same.lo, 0.3);
  EXPECT_DOUBLE_EQ(same.hi, 0.3);
  EXPECT_TRUE(std::isnan(t_interval({}).mean));
}

TEST(StatisticsTest, MedianOfOddEvenAndNoValues) {
  EXPECT_DOUBLE_EQ(median({0.91, 0.83, 0.86}), 0.86) << "unsorted input";
  EXPECT_DOUBLE_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5) << "even count: the mean of the middle two";
  EXPECT_DOUBLE_EQ(median({7.0}), 7.0);
  EXPECT_DOUBLE_EQ(median({}), 0.0);
}

TEST(StatisticsTest, WilsonMatchesKnownIntervals) {
  auto [lo, hi] = wilson_interval(5, 10);
  EXPECT_NEAR(lo, 0.2365931, 1e-6);
  EXPECT_NEAR(hi, 0.7634069, 1e-6);
  std::tie(lo, hi) = wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_NEAR(hi, 0.2775328, 1e-6);
  std::tie(lo, hi) = wilson_interval(100, 100);
  EXPECT_NEAR(lo, 0.9630065, 1e-6);
  EXPECT_DOUBLE_EQ(hi, 1.0);
  std::tie(lo, hi) = wilson_interval(0, 0);
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_DOUBLE_EQ(hi, 1.0);
}

TEST(StatisticsTest, StudentCdfIsSymmetricAndMatchesTables) {
  EXPECT_DOUBLE_EQ(student_t_cdf(0.0, 5), 0.5);
  EXPECT_NEAR(student_t_cdf(2.7764451, 4), 0.975, 1e-7);
  EXPECT_NEAR(student_t_cdf(-2.7764451, 4), 0.025, 1e-7);
  EXPECT_NEAR(student_t_cdf(1.5, 3) + student_t_cdf(-1.5, 3), 1.0, 1e-12);
}

}  // namespace
}  // namespace pursuit::tools
