#include "confgate/sdk/angles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using confgate::sdk::angular_error_deg;
using confgate::sdk::wrap_deg;

TEST(WrapDeg, KeepsValuesInRangeExactly) {
  EXPECT_EQ(wrap_deg(0.0), 0.0);
  EXPECT_EQ(wrap_deg(1e-20), 1e-20);  // the literal formula would round this to 0
  EXPECT_EQ(wrap_deg(-180.0), -180.0);
  EXPECT_EQ(wrap_deg(179.5), 179.5);
}

TEST(WrapDeg, MapsOntoHalfOpenInterval) {
  EXPECT_EQ(wrap_deg(180.0), -180.0);
  EXPECT_EQ(wrap_deg(190.0), -170.0);
  EXPECT_EQ(wrap_deg(-190.0), 170.0);
  EXPECT_EQ(wrap_deg(360.0), 0.0);
  EXPECT_EQ(wrap_deg(-360.0), 0.0);
  EXPECT_EQ(wrap_deg(540.0), -180.0);
  EXPECT_EQ(wrap_deg(-540.0), -180.0);
  EXPECT_DOUBLE_EQ(wrap_deg(725.0), 5.0);
  EXPECT_DOUBLE_EQ(wrap_deg(-725.0), -5.0);
  EXPECT_DOUBLE_EQ(wrap_deg(3600.0 + 179.0), 179.0);
}

TEST(WrapDeg, AgreesWithFlooredModFormula) {
  for (double x = -2000.0; x <= 2000.0; x += 0.37) {
    const double reference = std::fmod(std::fmod(x + 180.0, 360.0) + 360.0, 360.0) - 180.0;
    const double w = wrap_deg(x);
    EXPECT_GE(w, -180.0);
    EXPECT_LT(w, 180.0);
    EXPECT_NEAR(w, reference, 1e-9) << x;
  }
}

TEST(WrapDeg, NeverReturnsPlus180ForValuesJustBelowMinus180) {
  const double x = std::nextafter(-900.0, -1000.0);  // goes through the fmod branch
  EXPECT_LT(wrap_deg(x), 180.0);
  EXPECT_GE(wrap_deg(x), -180.0);
}

TEST(WrapDeg, PropagatesNaN) {
  EXPECT_TRUE(std::isnan(wrap_deg(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(wrap_deg(std::numeric_limits<double>::infinity())));
}

TEST(AngularError, TakesTheShorterArc) {
  EXPECT_DOUBLE_EQ(angular_error_deg(179.0, -179.0), 2.0);
  EXPECT_DOUBLE_EQ(angular_error_deg(-179.0, 179.0), 2.0);
  EXPECT_DOUBLE_EQ(angular_error_deg(10.0, 30.0), 20.0);
  EXPECT_DOUBLE_EQ(angular_error_deg(0.0, 180.0), 180.0);
}
