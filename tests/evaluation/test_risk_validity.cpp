#include "confgate/evaluation/risk_validity.hpp"

#include <gtest/gtest.h>

#include <limits>

using confgate::evaluation::OracleTour;
using confgate::evaluation::population_oracle;

namespace {
const double kNotReady = std::numeric_limits<double>::quiet_NaN();
}

// Worked by hand. Axes (2 points): area {1, 2}, stability {0.1, 0.5}.
//   (1, 0.1): tour A 2 of 4 frames, 0 misses; B 2 of 4, 0 misses  -> exec 0.5,   no tour exceeds
//   (1, 0.5): A 4 of 4, 1 miss (0.25); B 3 of 4 (one not ready), 1 miss (0.33) -> exec 0.875, B exceeds 0.3
//   (2, 0.1): A 1, B 1, no miss                                     -> exec 0.25
//   (2, 0.5): A 2, 0 misses; B 2, 1 miss (0.5)                      -> exec 0.5,   B exceeds
TEST(PopulationOracle, TakesTheMostExecutingThresholdsWhoseShareOfExceedingToursIsWithinDelta) {
  const std::vector<OracleTour> tours = {
      {{1, 1, 2, 2}, {0.1, 0.5, 0.1, 0.5}, {false, true, false, false}},
      {{1, 2, 2, 2}, {0.1, 0.1, 0.5, kNotReady}, {false, false, true, false}},
  };
  const auto half = population_oracle(tours, 0.3, 0.5, 2);
  ASSERT_TRUE(half.found);
  EXPECT_DOUBLE_EQ(half.tau_area, 1);
  EXPECT_DOUBLE_EQ(half.tau_sigma, 0.5);
  EXPECT_DOUBLE_EQ(half.mean_exec, 0.875);
  EXPECT_DOUBLE_EQ(half.exceed_frac, 0.5);
  const auto strict = population_oracle(tours, 0.3, 0.4, 2);
  ASSERT_TRUE(strict.found);
  EXPECT_DOUBLE_EQ(strict.tau_sigma, 0.1);
  EXPECT_DOUBLE_EQ(strict.mean_exec, 0.5);
  EXPECT_DOUBLE_EQ(strict.exceed_frac, 0.0);
  EXPECT_DOUBLE_EQ(strict.least_exceed_frac, 0.0);
}

TEST(PopulationOracle, SaysSoWhenEveryThresholdExceedsOnTooManyTours) {
  const std::vector<OracleTour> always_wrong = {{{1, 2}, {0.1, 0.2}, {true, true}}};
  const auto r = population_oracle(always_wrong, 0.1, 0.1, 4);
  EXPECT_FALSE(r.found);
  EXPECT_DOUBLE_EQ(r.least_exceed_frac, 1.0);
  EXPECT_FALSE(population_oracle({}, 0.1, 0.1, 16).found);
}
