// The motion, oriented-box and fusion predictors against numbers worked out
// by hand and against an independent scalar Kalman filter (per axis: the
// constant-velocity model decouples into two 2-state filters when the
// noise is isotropic).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "confgate/core/loader.hpp"
#include "confgate/predictors/track_headings.hpp"
#include "confgate/sdk/heading_predictor.hpp"
#include "test_support.hpp"

namespace {
using confgate::core::ParameterInputs;
using confgate::core::PluginPtr;
using confgate::sdk::HeadingEstimate;
using confgate::sdk::HeadingPredictor;
using confgate::sdk::PredictionContext;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

PluginPtr<HeadingPredictor> make(const std::string& cls, ParameterInputs p = {}) {
  ParameterInputs base{{"accel_std", {"0.1", "test"}},
                       {"measurement_std", {"0.001", "test"}},
                       {"initial_speed_std", {"1", "test"}},
                       {"min_speed", {"0.05", "test"}}};
  for (auto& [k, v] : p) base[k] = v;
  return confgate::test::builtin_loader().create<HeadingPredictor>(cls, base);
}

PredictionContext at(double cx, double cy, double dt, double box_angle = kNaN, double elongation = kNaN) {
  PredictionContext c;
  c.box = {cx, cy, 0.01, 1.0};
  c.dt = dt;
  c.box_angle = box_angle;
  c.box_elongation = elongation;
  return c;
}

// One axis of the constant-velocity filter, written out in scalars.
struct ScalarAxis {
  double x, v, pxx, pxv, pvv;
  void step(double z, double dt, double q, double r) {
    x += v * dt;
    const double a = pxx + 2 * dt * pxv + dt * dt * pvv + q * dt * dt * dt / 3;
    const double b = pxv + dt * pvv + q * dt * dt / 2;
    const double c = pvv + q * dt;
    const double s = a + r, k0 = a / s, k1 = b / s, y = z - x;
    x += k0 * y;
    v += k1 * y;
    pxx = (1 - k0) * a;
    pxv = (1 - k0) * b;
    pvv = c - k1 * b;
  }
};

TEST(MotionHeadingPredictor, StraightRunsGiveTheirDirectionExactlyAndTheSpreadOfTheScalarFilter) {
  auto p = make("confgate/MotionHeadingPredictor");
  // Straight down the image (y grows): heading +90 in image axes.
  EXPECT_TRUE(std::isnan(p->predict(at(0.5, 0.1, kNaN)).heading));  // one point has no motion
  ScalarAxis x{0.5, 0, 1e-6, 0, 1}, y{0.1, 0, 1e-6, 0, 1};
  HeadingEstimate e;
  for (int i = 1; i <= 20; ++i) {
    const double cy = 0.1 + 0.01 * i;  // 0.1 units/s at dt 0.1 s
    e = p->predict(at(0.5, cy, 0.1));
    x.step(0.5, 0.1, 0.01, 1e-6);
    y.step(cy, 0.1, 0.01, 1e-6);
  }
  EXPECT_DOUBLE_EQ(e.heading, 90.0);  // the x velocity stays exactly 0
  // sigma of atan2(vy, vx) at vx = 0: sqrt(P_vx) / |vy| [rad].
  EXPECT_NEAR(e.sigma, std::sqrt(x.pvv) / std::fabs(y.v) * 180.0 / M_PI, 1e-9);
  // Leftwards: +-180.
  p->reset();
  for (int i = 0; i <= 20; ++i) e = p->predict(at(0.9 - 0.01 * i, 0.5, 0.1));
  EXPECT_DOUBLE_EQ(std::fabs(e.heading), 180.0);
}

TEST(MotionHeadingPredictor, AStandingVehicleHasNoHeadingAndTheHomographySetsTheUnit) {
  auto standing = make("confgate/MotionHeadingPredictor");
  for (int i = 0; i < 30; ++i) EXPECT_TRUE(std::isnan(standing->predict(at(0.5, 0.5, 0.1)).heading));
  // 0.01 image units a frame at 10 Hz = 0.1 units/s; with min_speed 0.5 that is
  // standing in image units, and moving once the homography scales by 10.
  const ParameterInputs slow{{"min_speed", {"0.5", "test"}}};
  ParameterInputs scaled = slow;
  scaled["homography"] = {"10 0 0 0 10 0 0 0 1", "test"};
  auto image_units = make("confgate/MotionHeadingPredictor", slow);
  auto ground_units = make("confgate/MotionHeadingPredictor", scaled);
  HeadingEstimate a, b;
  for (int i = 0; i <= 40; ++i) {
    a = image_units->predict(at(0.1 + 0.01 * i, 0.5, 0.1));
    b = ground_units->predict(at(0.1 + 0.01 * i, 0.5, 0.1));
  }
  EXPECT_TRUE(std::isnan(a.heading));
  EXPECT_DOUBLE_EQ(b.heading, 0.0);
}

TEST(MotionHeadingPredictor, ARefusedHomographyNamesWhatIsWrong) {
  const auto msg = confgate::test::message_of<confgate::core::PluginError>([] {
    make("confgate/MotionHeadingPredictor", {{"homography", {"1 0 0 0 1 0", "test"}}});
  });
  EXPECT_NE(msg.find("homography must be 9 numbers"), std::string::npos) << msg;
  const auto singular = confgate::test::message_of<confgate::core::PluginError>([] {
    make("confgate/MotionHeadingPredictor", {{"homography", {"1 2 0 2 4 0 0 0 1", "test"}}});
  });
  EXPECT_NE(singular.find("singular"), std::string::npos) << singular;
}

TEST(OrientedBoxPredictor, TheMotionPicksTheFrontAndContinuityKeepsItWhileStanding) {
  auto p = make("confgate/OrientedBoxPredictor", {{"angle_std", {"1.5", "test"}}});
  // Axis at 30 deg, the vehicle driving up-left along it (towards -150 deg).
  const double dx = -0.01 * std::cos(M_PI / 6), dy = -0.01 * std::sin(M_PI / 6);
  EXPECT_TRUE(std::isnan(p->predict(at(0.5, 0.5, kNaN, 30.0, 2.0)).heading));  // front unknown yet
  HeadingEstimate e;
  for (int i = 1; i <= 10; ++i) e = p->predict(at(0.5 + dx * i, 0.5 + dy * i, 0.1, 30.0, 2.0));
  EXPECT_DOUBLE_EQ(e.heading, -150.0);
  EXPECT_DOUBLE_EQ(e.sigma, 1.5 * 2.0 / (2.0 - 1.0));  // angle_std e / (e - 1)
  // It stops; the box's axis jitters to 33 deg: still the same end, by continuity.
  const double sx = 0.5 + dx * 10, sy = 0.5 + dy * 10;
  for (int i = 0; i < 60; ++i) e = p->predict(at(sx, sy, 0.1, 33.0, 4.0));
  EXPECT_DOUBLE_EQ(e.heading, -147.0);
  EXPECT_DOUBLE_EQ(e.sigma, 1.5 * 4.0 / 3.0);
  // Nearly square, or no oriented box at all: no usable axis.
  EXPECT_TRUE(std::isnan(p->predict(at(sx, sy, 0.1, 33.0, 1.01)).heading));
  EXPECT_TRUE(std::isnan(p->predict(at(sx, sy, 0.1)).heading));
  p->reset();  // a new track: the front is unknown again
  EXPECT_TRUE(std::isnan(p->predict(at(sx, sy, kNaN, 33.0, 4.0)).heading));
}

TEST(FusionHeadingPredictor, WeightsBySigmaOnTheCircle) {
  // Driving straight right (motion: 0 deg, sigma from the filter) along a box
  // axis at 2 deg (sigma 1 * 2 / (2 - 1) = 2): the fusion lies between, nearer
  // the surer source, and its sigma is below both.
  auto fusion = make("confgate/FusionHeadingPredictor", {{"sources", {"motion,oriented", "test"}}});
  auto motion = make("confgate/MotionHeadingPredictor");
  HeadingEstimate f, m;
  for (int i = 0; i <= 30; ++i) {
    f = fusion->predict(at(0.1 + 0.01 * i, 0.5, 0.1, 2.0, 2.0));
    m = motion->predict(at(0.1 + 0.01 * i, 0.5, 0.1));
  }
  const double wm = 1 / (m.sigma * m.sigma), wo = 1 / 4.0;
  const double expected =
      std::atan2(wo * std::sin(2.0 * M_PI / 180), wm + wo * std::cos(2.0 * M_PI / 180)) * 180 / M_PI;
  EXPECT_NEAR(f.heading, expected, 1e-9);
  EXPECT_NEAR(f.sigma, 1 / std::sqrt(wm + wo), 1e-12);
  EXPECT_LT(f.sigma, std::min(m.sigma, 2.0));
}

TEST(FusionHeadingPredictor, HeadingsEitherSideOfTheWrapAverageToTheWrapNotToZero) {
  const HeadingEstimate across[] = {{170.0, 1.0}, {-170.0, 1.0}, {kNaN, 1.0}};
  const HeadingEstimate fused = confgate::predictors::fuse_on_circle(across, 3);
  EXPECT_NEAR(std::fabs(fused.heading), 180.0, 1e-9);  // not 0, as an arithmetic mean would be
  EXPECT_NEAR(fused.sigma, 1 / std::sqrt(2.0), 1e-12);
  const HeadingEstimate none[] = {{kNaN, 1.0}, {10.0, kNaN}};
  EXPECT_TRUE(std::isnan(confgate::predictors::fuse_on_circle(none, 2).heading));
  // Oriented only: the oriented heading itself (axis -10 deg, driving left: 170).
  auto oriented_only = make("confgate/FusionHeadingPredictor", {{"sources", {"oriented", "test"}}});
  HeadingEstimate e;
  for (int i = 0; i <= 10; ++i) e = oriented_only->predict(at(0.9 - 0.01 * i, 0.5, 0.1, -10.0, 3.0));
  EXPECT_DOUBLE_EQ(e.heading, 170.0);
  const auto msg = confgate::test::message_of<confgate::core::PluginError>([] {
    make("confgate/FusionHeadingPredictor", {{"sources", {"motion,radar", "test"}}});
  });
  EXPECT_NE(msg.find("unknown source 'radar'"), std::string::npos) << msg;
}

}  // namespace
