#include "confgate/evaluation/following_uav.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "confgate/sdk/angles.hpp"

namespace {
using confgate::evaluation::FollowingUav;
using confgate::evaluation::PathSettings;
using confgate::sdk::wrap_deg;
using Eigen::Vector2d;

double bearing(const Vector2d& from, const Vector2d& to) {
  return std::atan2(to.y() - from.y(), to.x() - from.x()) * 180.0 / M_PI;
}

TEST(FollowingUav, StraightHovers) {
  PathSettings s;
  s.kind = "straight";
  FollowingUav uav(s, 0.1, 7);
  uav.reset({1.0, 2.0}, {1.0, 5.0}, 90.0);
  for (int k = 0; k < 500; ++k) uav.step({1.0 + 0.01 * k, 5.0 + 0.02 * k});
  EXPECT_EQ(uav.position(), Vector2d(1.0, 2.0));
  EXPECT_NEAR(uav.target_bearing_deg(), 90.0, 1e-12);
}

// A UGV that stands still: the target bearing holds, then slews at the turn
// rate to a new offset on the other side of the camera's axis, within
// max_offset of it; the UAV settles where the UGV is seen at the target
// bearing and the starting distance.
TEST(FollowingUav, TurnsAlternateWithinTheOffsetAtTheSlewRate) {
  PathSettings s;  // turns every 5 s, offsets up to 20 deg, 15 deg/s, UAV lag 1 s
  const double dt = 0.05;
  FollowingUav uav(s, dt, 42);
  const Vector2d ugv(0.0, 3.0);
  uav.reset({0.0, 0.0}, ugv, 90.0);
  EXPECT_NEAR(uav.target_bearing_deg(), 90.0, 1e-12);
  double last = 90.0, last_side = 0.0;
  int turns = 0;
  for (int k = 1; k <= 1100; ++k) {  // 55 s: 10 turns
    uav.step(ugv);
    const double b = uav.target_bearing_deg();
    EXPECT_LE(std::fabs(wrap_deg(b - last)), s.turn_rate_deg_s * dt + 1e-9) << k;
    EXPECT_LE(std::fabs(b - 90.0), s.max_offset_deg + 1e-9) << k;
    if (k < 100) {
      EXPECT_NEAR(b, 90.0, 1e-12) << "no turn before the first 5 s";
    }
    last = b;
    if (k % 100 == 99 && k > 100) {  // 4.95 s after a turn: it has finished (40 deg at most at 15 deg/s = 2.7 s)
      const double side = b > 90.0 ? 1.0 : -1.0;
      EXPECT_GE(std::fabs(b - 90.0), 0.25 * s.max_offset_deg - 1e-9) << k;
      if (last_side != 0.0) {
        EXPECT_EQ(side, -last_side) << "turns alternate sides, " << k;
      }
      last_side = side;
      ++turns;
      // 2.2 s after the slew ends the UAV has closed the gap to e^(-2.2) of it or better.
      EXPECT_NEAR(bearing(uav.position(), ugv), b, 0.15 * 40.0) << k;
    }
  }
  EXPECT_EQ(turns, 10);
  // Held for long, the UGV is seen at the target bearing and the starting distance.
  PathSettings hold = s;
  hold.turn_every_s = 1000.0;
  FollowingUav still(hold, dt, 1);
  still.reset({0.5, 0.0}, ugv, 90.0);
  for (int k = 0; k < 400; ++k) still.step(ugv);
  const double start = bearing({0.5, 0.0}, ugv);
  EXPECT_NEAR(still.target_bearing_deg(), start, 1e-12);
  EXPECT_NEAR(bearing(still.position(), ugv), start, 1e-6);
  EXPECT_NEAR((ugv - still.position()).norm(), std::hypot(0.5, 3.0), 1e-6);
}

// The UAV follows a moving UGV with its first-order lag: for a UGV driving
// at constant velocity v, the camera trails its set point by v * tau.
TEST(FollowingUav, TrailsAMovingUgvByItsLag) {
  PathSettings s;
  s.turn_every_s = 1000.0;
  s.follow_time_constant_s = 0.5;
  const double dt = 0.01;
  FollowingUav uav(s, dt, 3);
  uav.reset({0.0, 0.0}, {0.0, 2.0}, 90.0);
  Vector2d ugv(0.0, 2.0);
  const Vector2d v(0.2, 0.0);
  for (int k = 0; k < 2000; ++k) {
    ugv += v * dt;
    uav.step(ugv);
  }
  const Vector2d set_point = ugv - Vector2d(0.0, 2.0);
  // Discrete lag: the steady trail is v dt / (1 - e^{-dt/tau}) - v dt, close to v tau.
  const double gain = -std::expm1(-dt / 0.5);
  EXPECT_NEAR((set_point - uav.position()).x(), 0.2 * dt * (1.0 - gain) / gain, 1e-9);
  EXPECT_NEAR((set_point - uav.position()).y(), 0.0, 1e-9);
}

TEST(FollowingUav, TheSeedSetsTheTurns) {
  const auto path = [](std::uint64_t seed) {
    FollowingUav uav(PathSettings{}, 1.0 / 30.0, seed);
    uav.reset({0.0, 0.0}, {0.0, 3.0}, 90.0);
    std::vector<double> b;
    for (int k = 0; k < 30 * 30; ++k) {
      uav.step({0.0, 3.0});
      b.push_back(uav.target_bearing_deg());
    }
    return b;
  };
  EXPECT_EQ(path(5), path(5));
  EXPECT_NE(path(5), path(6));
}

}  // namespace
