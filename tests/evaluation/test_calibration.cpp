#include "confgate/evaluation/calibration.hpp"

#include <gtest/gtest.h>

namespace {
using namespace confgate::core;
using namespace confgate::evaluation;

GridPoint pt(double a, double s, double exec, double mae, double jerk) { return {{a, s}, exec, mae, jerk, false}; }

// Hand-made grid: B dominates D (more exec, less mae, less jerk); E executes nothing.
std::vector<GridPoint> grid() {
  return {pt(0, 0, 1.00, 0.50, 0.20),                         // A: always-like
          pt(1, 0, 0.90, 0.40, 0.15),                         // B
          pt(2, 0, 0.70, 0.30, 0.10),                         // C
          pt(3, 0, 0.80, 0.45, 0.18),                         // D: dominated by B
          {{4, 0}, 0.0, std::nullopt, std::nullopt, false}};  // E
}

TEST(Calibration, ParetoFrontByHand) {
  auto g = grid();
  mark_pareto_front(g);
  EXPECT_TRUE(g[0].pareto);
  EXPECT_TRUE(g[1].pareto);
  EXPECT_TRUE(g[2].pareto);
  EXPECT_FALSE(g[3].pareto);
  EXPECT_FALSE(g[4].pareto);
}

TEST(Calibration, MaxExecUnderTheBound) {
  auto g = grid();
  std::string how;
  CalibrationSettings s;
  s.mae_ratio = 0.9;  // bound 0.45 with always at 0.5: A is out, B is the most executing
  EXPECT_EQ(select_thresholds(g, s, 0.5, how).thresholds[0], 1);
  s.mae_ratio = 0.7;  // bound 0.35: only C
  EXPECT_EQ(select_thresholds(g, s, 0.5, how).thresholds[0], 2);
  s.mae_ratio = 0.1;  // nothing qualifies: lowest mae on the front
  EXPECT_EQ(select_thresholds(g, s, 0.5, how).thresholds[0], 2);
  EXPECT_NE(how.find("no Pareto point"), std::string::npos);
}

TEST(Calibration, KneeIsFarthestFromTheChord) {
  // Front A(1.0, 0.5), B(0.9, 0.4), C(0.7, 0.3): chord A-C; distance of B is the largest.
  auto g = grid();
  std::string how;
  CalibrationSettings s;
  s.rule = "knee";
  EXPECT_EQ(select_thresholds(g, s, 0.5, how).thresholds[0], 1);
}

TEST(Calibration, NothingExecutedIsAnError) {
  std::vector<GridPoint> g{{{0, 0}, 0.0, std::nullopt, std::nullopt, false}};
  std::string how;
  EXPECT_THROW(select_thresholds(g, CalibrationSettings{}, 0.5, how), std::invalid_argument);
}
}  // namespace

namespace {
using confgate::evaluation::binomial_cdf;
using confgate::evaluation::GridPoint;
using confgate::evaluation::risk_upper_bound;
using confgate::evaluation::select_risk_certified;

// Values from the binomial sums written out (Python's math.comb, exact).
TEST(RiskCalibration, BinomialTailsAndTheClopperPearsonBoundByHand) {
  EXPECT_NEAR(binomial_cdf(0, 10, 0.1), 0.3486784401, 1e-12);  // 0.9^10
  EXPECT_NEAR(binomial_cdf(2, 50, 0.1), 0.11172875634634728, 1e-12);
  EXPECT_NEAR(binomial_cdf(10, 200, 0.1), 0.008071249955102727, 1e-12);
  EXPECT_NEAR(binomial_cdf(32, 300, 0.1), 0.6917136153997885, 1e-10);
  EXPECT_EQ(binomial_cdf(5, 5, 0.3), 1.0);
  // 2 errors in 100: the risk is below 5.23% with probability 0.9.
  EXPECT_NEAR(risk_upper_bound(2, 100, 0.1), 0.05234529018038809, 1e-9);
  EXPECT_EQ(risk_upper_bound(0, 0, 0.1), 1.0);
}

GridPoint point(double exec_frac, std::size_t blocks, std::size_t errors) {
  GridPoint p;
  p.exec_frac = exec_frac;
  p.risk_blocks = blocks;
  p.risk_errors = errors;
  return p;
}

// Strict to loose along the path: 2/100 (p 0.0019) and 10/200 (p 0.0081)
// pass at delta 0.1, 32/300 (p 0.69) stops the sequence, so 10/400 after
// it is never certified, however good it looks.
TEST(RiskCalibration, FixedSequenceTestingStopsAtTheFirstFailure) {
  // The two strictest test too few blocks to be certified at all (5 < log 0.1 / log 0.9 = 21.9): left out.
  std::vector<GridPoint> grid{point(0.9, 400, 10), point(0.5, 200, 10), point(0.8, 300, 32),
                              point(0.2, 100, 2),  point(0.1, 0, 0),    point(0.15, 5, 3)};
  std::string how;
  const std::vector<std::size_t> strict_to_loose{4, 5, 3, 1, 2, 0};
  const GridPoint* chosen = select_risk_certified(grid, strict_to_loose, 0.1, 0.1, how);
  ASSERT_NE(chosen, nullptr);
  EXPECT_EQ(chosen->exec_frac, 0.5);
  EXPECT_TRUE(grid[3].certified);
  EXPECT_TRUE(grid[1].certified);
  EXPECT_FALSE(grid[2].certified);
  EXPECT_FALSE(grid[0].certified);  // after the failure
  EXPECT_FALSE(grid[4].certified);  // executes nothing: untested
  EXPECT_FALSE(grid[5].certified);  // too few blocks: untested, and not the end of the sequence
  EXPECT_NE(how.find("certified"), std::string::npos) << how;
  // The strictest already fails: nothing certified, and the caller holds every frame.
  std::vector<GridPoint> bad{point(0.3, 50, 9), point(0.6, 100, 1)};
  EXPECT_EQ(select_risk_certified(bad, {0, 1}, 0.1, 0.1, how), nullptr);
  EXPECT_NE(how.find("nothing certified"), std::string::npos) << how;
}
}  // namespace
