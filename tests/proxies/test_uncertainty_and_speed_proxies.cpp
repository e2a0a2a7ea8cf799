// The proxies on the predictor's confidence, against hand-worked numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "confgate/core/loader.hpp"
#include "test_support.hpp"

namespace {
using confgate::core::ParameterInputs;
using confgate::sdk::Observation;
using confgate::sdk::ReliabilityProxy;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

auto make(const char* cls, ParameterInputs p) {
  return confgate::test::builtin_loader().create<ReliabilityProxy>(cls, p);
}

TEST(UncertaintyProxy, PassesAtOrBelowTheThresholdAndIsNotReadyWithoutASigma) {
  auto proxy = make("confgate/UncertaintyProxy", {{"max_sigma", {"3", "test"}}});
  Observation o;
  o.heading_sigma = kNaN;
  EXPECT_FALSE(proxy->evaluate(o).ready);
  EXPECT_FALSE(proxy->evaluate(o).pass);
  o.heading_sigma = 3.0;
  EXPECT_TRUE(proxy->evaluate(o).pass);  // at the threshold passes
  EXPECT_EQ(proxy->evaluate(o).value, 3.0);
  o.heading_sigma = 3.0000001;
  EXPECT_FALSE(proxy->evaluate(o).pass);
  const auto d = confgate::test::builtin_loader().describe("confgate/UncertaintyProxy");
  ASSERT_EQ(d.parameters.size(), 1u);
  EXPECT_EQ(d.parameters[0].role, CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_BELOW);  // calibration sweeps it
}

TEST(SpeedProxy, TheDistanceOverTheWindowByTheStampsInTheHomographysUnit) {
  // 0.01 image units a frame, 0.1 s a frame, window 4: 0.04 / 0.4 = 0.1 units/s;
  // through a homography scaling by 20 and an image 2 wide: 0.01 * 2 * 20 / 0.1 = 4 units/s.
  auto proxy = make("confgate/SpeedProxy", {{"window", {"4", "test"}},
                                            {"min_speed", {"3.5", "test"}},
                                            {"image_width", {"2", "test"}},
                                            {"homography", {"20 0 0 0 20 0 0 0 1", "test"}}});
  Observation o;
  o.cy = 0.5;
  for (int i = 0; i < 4; ++i) {
    o.cx = 0.1 + 0.01 * i;
    o.stamp = 0.1 * i;
    EXPECT_FALSE(proxy->evaluate(o).ready) << i;  // the window is not full
  }
  o.cx = 0.14;
  o.stamp = 0.4;
  auto v = proxy->evaluate(o);
  ASSERT_TRUE(v.ready);
  EXPECT_NEAR(v.value, 4.0, 1e-9);
  EXPECT_TRUE(v.pass);
  // Standing from now on: after the window has moved past the motion, 0 fails.
  for (int i = 0; i < 4; ++i) {
    o.stamp += 0.1;
    v = proxy->evaluate(o);
  }
  EXPECT_NEAR(v.value, 0.0, 1e-12);
  EXPECT_FALSE(v.pass);
  // A gap longer than max_gap (1 s) starts the window again.
  o.stamp += 5.0;
  EXPECT_FALSE(proxy->evaluate(o).ready);
}

}  // namespace
