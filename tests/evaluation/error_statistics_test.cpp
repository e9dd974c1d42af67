#include "evaluation/error_statistics.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace metroloc::evaluation {
namespace {

TEST(ErrorStatistics, OfAnEvenCount) {
  const ErrorStatistics s = computeStatistics({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.pairs, 4u);
  EXPECT_DOUBLE_EQ(s.sse, 30.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);            // mean of the two middle values
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));   // population, not sample (which would be sqrt(5/3))
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
}

TEST(ErrorStatistics, OfAnOddCountAndOfOne) {
  const ErrorStatistics s = computeStatistics({0.5, 10.0, 0.1});
  EXPECT_DOUBLE_EQ(s.median, 0.5);
  EXPECT_DOUBLE_EQ(s.min, 0.1);
  const ErrorStatistics one = computeStatistics({2.0});
  EXPECT_DOUBLE_EQ(one.rmse, 2.0);
  EXPECT_DOUBLE_EQ(one.std, 0.0);
  EXPECT_EQ(one.pairs, 1u);
}

TEST(ErrorStatistics, EmptyIsAnError) { EXPECT_THROW(computeStatistics({}), std::invalid_argument); }

}  // namespace
}  // namespace metroloc::evaluation
