#include "confgate/evaluation/vehicle_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {
using confgate::evaluation::VehicleModel;
using confgate::evaluation::VehicleParameters;

// Against the analytic step response of a first-order lag: psi(t) = u (1 - e^{-t / tau}).
TEST(VehicleModel, StepResponseIsFirstOrder) {
  const double dt = 1.0 / 30.0, tau = 0.3, u = 10.0;
  VehicleModel v({tau, 1e6}, dt);
  v.reset(0.0, 0.0, 0.0);
  for (int k = 1; k <= 60; ++k) {
    v.step(u, 0.0);
    EXPECT_NEAR(v.yaw_deg(), u * (1.0 - std::exp(-k * dt / tau)), 1e-9) << k;
  }
  // After one time constant: 63.2% of the step.
  VehicleModel w({tau, 1e6}, dt);
  w.reset(0.0, 0.0, 0.0);
  for (int k = 0; k < 9; ++k) w.step(u, 0.0);  // 9 frames = 0.3 s
  EXPECT_NEAR(w.yaw_deg(), u * (1.0 - std::exp(-1.0)), 1e-9);
}

TEST(VehicleModel, TheRateBoundRampsAndTheTurnTakesTheShortWay) {
  const double dt = 0.1;
  VehicleModel v({0.3, 20.0}, dt);  // at most 2 deg per step
  v.reset(0.0, 0.0, 0.0);
  for (int k = 1; k <= 5; ++k) {
    v.step(90.0, 0.0);
    EXPECT_NEAR(v.yaw_deg(), 2.0 * k, 1e-12);
    EXPECT_NEAR(v.yaw_rate_deg_s(), 20.0, 1e-12);
  }
  // 170 -> -170 is a +20 deg turn across the seam, not -340.
  VehicleModel s({0.3, 1e6}, dt);
  s.reset(0.0, 0.0, 170.0);
  s.step(-170.0, 0.0);
  EXPECT_NEAR(s.yaw_deg(), 170.0 + 20.0 * (1.0 - std::exp(-dt / 0.3)), 1e-9);
  // No command yet: the yaw stays.
  VehicleModel n({0.3, 90.0}, dt);
  n.reset(0.0, 0.0, 45.0);
  n.step(std::nan(""), 1.0);
  EXPECT_DOUBLE_EQ(n.yaw_deg(), 45.0);
}

TEST(VehicleModel, DrivesAlongItsYawAtTheGivenSpeed) {
  const double dt = 0.05;
  VehicleModel v({0.3, 90.0}, dt);
  v.reset(1.0, 2.0, 30.0);
  for (int k = 0; k < 40; ++k) v.step(30.0, 0.5);  // 2 s at 0.5 m/s along 30 deg
  EXPECT_NEAR(v.state()(0), 1.0 + std::cos(M_PI / 6.0), 1e-9);
  EXPECT_NEAR(v.state()(1), 2.0 + std::sin(M_PI / 6.0), 1e-9);
  EXPECT_DOUBLE_EQ(v.yaw_deg(), 30.0);
}
}  // namespace
