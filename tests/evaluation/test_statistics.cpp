#include "confgate/evaluation/statistics.hpp"

#include <gtest/gtest.h>

namespace {
using confgate::evaluation::summarize;

TEST(Statistics, MeanAndStudentIntervalByHand) {
  // 1..5: mean 3, sd sqrt(2.5); t(0.975, 4) = 2.776445 -> half width 1.963243.
  const auto s = summarize({1.0, 2.0, 3.0, 4.0, 5.0});
  EXPECT_DOUBLE_EQ(*s.mean, 3.0);
  EXPECT_NEAR(*s.ci_hi - 3.0, 1.963243, 0.01 * 1.963243);  // series approximation, 1% at 4 dof
  EXPECT_NEAR(3.0 - *s.ci_lo, *s.ci_hi - 3.0, 1e-12);
  EXPECT_EQ(s.defined, 5);
}

TEST(Statistics, FiftyTrialsUsesTheExactT) {
  // 50 values alternating 0 and 2: mean 1, sd = sqrt(50/49); t(0.975, 49) = 2.009575.
  std::vector<std::optional<double>> v;
  for (int i = 0; i < 50; ++i) v.push_back(i % 2 ? 2.0 : 0.0);
  const auto s = summarize(v);
  EXPECT_NEAR(*s.ci_hi - 1.0, 2.009575 * std::sqrt(50.0 / 49.0) / std::sqrt(50.0), 1e-5);
}

TEST(Statistics, UndefinedTrialsAreSkipped) {
  const auto s = summarize({std::nullopt, 4.0, std::nullopt});
  EXPECT_EQ(s.defined, 1);
  EXPECT_DOUBLE_EQ(*s.mean, 4.0);
  EXPECT_DOUBLE_EQ(*s.ci_lo, 4.0);
  EXPECT_FALSE(summarize({std::nullopt}).mean);
}
}  // namespace
