#include "confgate/core/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {
using confgate::core::MetricsAccumulator;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Metrics, EmptyIsAllNull) {
  const auto m = MetricsAccumulator().result();
  EXPECT_EQ(m.frames, 0u);
  EXPECT_FALSE(m.exec_frac);
  EXPECT_FALSE(m.mae_exec);
  EXPECT_FALSE(m.mean_jerk);
}

TEST(Metrics, MaeExecNullWhenNothingExecuted) {
  MetricsAccumulator a;
  a.add(1.0, 0.0, 1.0, false);
  a.add(2.0, 0.0, 1.0, false);
  const auto m = a.result();
  EXPECT_DOUBLE_EQ(*m.exec_frac, 0.0);
  EXPECT_FALSE(m.mae_exec);
  EXPECT_DOUBLE_EQ(*m.mae_issued, 1.0);
  EXPECT_FALSE(m.mean_jerk);  // T = 2 < 3
}

TEST(Metrics, JerkUsesWrappedDifferences) {
  // u = 179, -179, -177: steps +2, +2 -> jerk 0 (unwrapped it would be 358)
  MetricsAccumulator a;
  a.add(0, kNaN, 179.0, true);
  a.add(0, kNaN, -179.0, true);
  a.add(0, kNaN, -177.0, true);
  a.add(0, kNaN, -177.0, true);  // step 0 after +2: jerk 2
  const auto m = a.result();
  EXPECT_DOUBLE_EQ(*m.mean_jerk, 1.0);
  EXPECT_FALSE(m.mae_pred);  // no ground truth
  EXPECT_DOUBLE_EQ(*m.exec_frac, 1.0);
}

// A missed detection has no prediction, and no command exists before the
// first: neither adds an error (nor NaN) of its kind; both count as frames.
TEST(Metrics, FramesWithoutAPredictionOrACommandAddNoError) {
  MetricsAccumulator a;
  a.add(kNaN, 10.0, kNaN, false);  // nothing yet
  a.add(12.0, 10.0, 12.0, true);   // err 2
  a.add(kNaN, 10.0, 12.0, false);  // dropped: the command held
  a.add(16.0, 10.0, 16.0, true);   // err 6
  const auto m = a.result();
  EXPECT_EQ(m.frames, 4u);
  EXPECT_DOUBLE_EQ(*m.exec_frac, 0.5);
  EXPECT_DOUBLE_EQ(*m.mae_pred, 4.0);  // (2 + 6) / 2 predicted frames
  EXPECT_DOUBLE_EQ(*m.mae_exec, 4.0);
  EXPECT_DOUBLE_EQ(*m.mae_issued, (2.0 + 2.0 + 6.0) / 3);  // 3 frames with a command
  EXPECT_DOUBLE_EQ(*m.mean_jerk, 4.0);                     // u = 12, 12, 16: |4 - 0|
}

TEST(Metrics, MergePoolsStreamsWithoutCrossStreamJerk) {
  MetricsAccumulator s1, s2;
  for (double u : {0.0, 1.0, 3.0}) s1.add(u, u, u, true);  // jerk |2-1| = 1
  for (double u : {100.0, 100.0}) s2.add(u, 90.0, u, false);
  s1.merge(s2);
  const auto m = s1.result();
  EXPECT_EQ(m.frames, 5u);
  EXPECT_DOUBLE_EQ(*m.exec_frac, 0.6);
  EXPECT_DOUBLE_EQ(*m.mean_jerk, 1.0);  // only stream 1 has t >= 3
  EXPECT_DOUBLE_EQ(*m.mae_pred, 20.0 / 5.0);
  EXPECT_DOUBLE_EQ(*m.mae_exec, 0.0);
  EXPECT_DOUBLE_EQ(*m.rmse_pred, std::sqrt(200.0 / 5.0));
}
}  // namespace
