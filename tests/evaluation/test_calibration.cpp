#include "confgate/evaluation/calibration.hpp"

#include <gtest/gtest.h>

namespace {
using namespace confgate::runtime;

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
