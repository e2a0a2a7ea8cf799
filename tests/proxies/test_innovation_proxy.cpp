// The constant-turn-rate Kalman filter against an independent scalar
// implementation (numbers below; derivation of the first step by hand).
#include <gtest/gtest.h>

#include <limits>
#include <optional>

#include "confgate/core/loader.hpp"
#include "test_support.hpp"

namespace {
using confgate::sdk::Observation;
using confgate::sdk::ReliabilityProxy;

// r = 1 deg, q = 1 deg/s^2, initial rate std 1 deg/s, warm-up 2: unit
// variances so the first step can be checked by hand.
confgate::core::PluginPtr<ReliabilityProxy> make(confgate::core::ParameterInputs extra = {}) {
  confgate::core::ParameterInputs p{{"measurement_std_deg", {"1", "test"}},
                                    {"turn_accel_std_deg_s2", {"1", "test"}},
                                    {"initial_rate_std_deg_s", {"1", "test"}},
                                    {"warmup_frames", {"2", "test"}}};
  for (auto& [k, v] : extra) p[k] = v;
  return confgate::test::builtin_loader().create<ReliabilityProxy>("confgate/InnovationProxy", p);
}

confgate::sdk::ProxyVerdict at(ReliabilityProxy& proxy, double stamp, double theta) {
  Observation o;
  o.stamp = stamp;
  o.theta_hat = theta;
  return proxy.evaluate(o);
}

TEST(InnovationProxy, KalmanStepsByHandThenAnOutlierFailsWithoutMovingTheTrack) {
  auto proxy = make();
  // t=0: the track starts at 0 deg, rate 0, P = diag(1, 1): not ready.
  const auto v0 = at(*proxy, 0.0, 0.0);
  EXPECT_FALSE(v0.ready);
  // t=1 (dt 1): P_pred = F P F' + q^2 G G' = [[2, 1], [1, 1]] + [[0.25, 0.5], [0.5, 1]],
  // S = 2.25 + 1 = 3.25, innovation 1: NIS = 1 / 3.25. Second fused frame: still warming up.
  const auto v1 = at(*proxy, 1.0, 1.0);
  EXPECT_FALSE(v1.ready);
  EXPECT_NEAR(v1.value, 1.0 / 3.25, 1e-12);
  const auto v2 = at(*proxy, 2.0, 2.0);
  EXPECT_TRUE(v2.ready);
  EXPECT_TRUE(v2.pass);
  EXPECT_NEAR(v2.value, 0.171570365118761, 1e-9);
  // 60 deg is far outside the track: fails, and is not fused ...
  const auto v3 = at(*proxy, 3.0, 60.0);
  EXPECT_TRUE(v3.ready);
  EXPECT_FALSE(v3.pass);
  EXPECT_NEAR(v3.value, 786.5276414973075, 1e-6);
  // ... so the next prediction on the old track is judged against it.
  const auto v4 = at(*proxy, 4.0, 3.0);
  EXPECT_TRUE(v4.pass);
  EXPECT_NEAR(v4.value, 0.038237864015224, 1e-9);
}

TEST(InnovationProxy, CrossesTheSeamLikeAnyHeading) {
  auto proxy = make();
  at(*proxy, 0.0, 178.0);
  EXPECT_NEAR(at(*proxy, 1.0, 179.5).value, 0.692307692307692, 1e-9);
  const auto v = at(*proxy, 2.0, -179.0);  // +1.5 deg past the seam, not -358.5
  EXPECT_TRUE(v.pass);
  EXPECT_NEAR(v.value, 0.386033321517195, 1e-9);
  EXPECT_NEAR(at(*proxy, 3.0, -177.5).value, 0.042620046655646, 1e-9);
}

TEST(InnovationProxy, AGapRestartsTheTrackAndMissingStampsUseTheNominalInterval) {
  auto proxy = make({{"max_gap_s", {"1.5", "test"}}});
  at(*proxy, 0.0, 0.0);
  at(*proxy, 1.0, 1.0);
  EXPECT_TRUE(at(*proxy, 2.0, 2.0).ready);
  EXPECT_FALSE(at(*proxy, 5.0, 90.0).ready);  // 3 s gap: a new track at 90 deg
  EXPECT_FALSE(at(*proxy, 6.0, 90.5).ready);  // warming up again
  EXPECT_TRUE(at(*proxy, 7.0, 91.0).pass);
  // Without stamps, dt = nominal_dt_s; a long run of them never trips the gap.
  auto unstamped = make({{"nominal_dt_s", {"1", "test"}}});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  at(*unstamped, nan, 0.0);
  EXPECT_NEAR(at(*unstamped, nan, 1.0).value, 1.0 / 3.25, 1e-12);  // the same numbers as dt = 1
  EXPECT_NEAR(at(*unstamped, nan, 2.0).value, 0.171570365118761, 1e-9);
}

TEST(InnovationProxy, RestartsAfterMaxRejectionsSoARealManoeuvreIsAccepted) {
  auto proxy = make({{"max_rejections", {"3", "test"}}});
  at(*proxy, 0.0, 0.0);
  at(*proxy, 1.0, 0.0);
  at(*proxy, 2.0, 0.0);
  EXPECT_FALSE(at(*proxy, 3.0, 90.0).pass);
  EXPECT_FALSE(at(*proxy, 4.0, 90.0).pass);
  EXPECT_FALSE(at(*proxy, 5.0, 90.0).pass);   // third rejection: the track restarts at 90
  EXPECT_FALSE(at(*proxy, 6.0, 90.0).ready);  // warming up on the new track
  EXPECT_TRUE(at(*proxy, 7.0, 90.0).pass);
  proxy->reset();
  EXPECT_FALSE(at(*proxy, 8.0, 0.0).ready);
}

// A run of predictions opposite the track (within flip_window_deg of 180 deg
// away) is a box's ambiguity: an established track (fused at least
// max_flip_rejections times) holds for max_flip_rejections, then restarts; a
// younger track, or a run with one prediction off the opposite, restarts
// after max_rejections.
TEST(InnovationProxy, AFlippedRunRestartsAnEstablishedTrackOnlyAfterMaxFlipRejections) {
  const confgate::core::ParameterInputs limits{{"max_rejections", {"3", "test"}},
                                               {"max_flip_rejections", {"6", "test"}}};
  auto proxy = make(limits);
  for (int t = 0; t < 6; ++t) at(*proxy, t, 10.0);  // fused 6 times: established
  for (int t = 6; t < 11; ++t) EXPECT_FALSE(at(*proxy, t, t % 2 ? -165.0 : 175.0).pass) << t;  // 5 flips: 175, 185 off
  EXPECT_TRUE(at(*proxy, 11.0, 10.0).pass) << "the track held through the flips";
  for (int t = 12; t < 18; ++t) EXPECT_FALSE(at(*proxy, t, -170.0).pass) << t;  // the sixth restarts it at -170
  EXPECT_FALSE(at(*proxy, 18.0, -170.0).ready);
  EXPECT_TRUE(at(*proxy, 19.0, -170.0).pass);
  // The new track (fused 3 times) is young: the true heading, opposite it, takes it back after 3.
  for (int t = 20; t < 23; ++t) EXPECT_FALSE(at(*proxy, t, 10.0).pass) << t;
  EXPECT_FALSE(at(*proxy, 23.0, 10.0).ready);
  EXPECT_TRUE(at(*proxy, 24.0, 10.0).pass);
  // 140 deg off is outside the 30 deg window: an ordinary run, restarted after 3.
  auto mixed = make(limits);
  for (int t = 0; t < 6; ++t) at(*mixed, t, 0.0);
  EXPECT_FALSE(at(*mixed, 6.0, 180.0).pass);
  EXPECT_FALSE(at(*mixed, 7.0, 140.0).pass);
  EXPECT_FALSE(at(*mixed, 8.0, 180.0).pass);  // third rejection, one not a flip: restart at 180
  EXPECT_FALSE(at(*mixed, 9.0, 180.0).ready);
  // flip_window_deg 0: no prediction is a flip.
  auto off = make(
      {{"max_rejections", {"3", "test"}}, {"max_flip_rejections", {"6", "test"}}, {"flip_window_deg", {"0", "test"}}});
  for (int t = 0; t < 6; ++t) at(*off, t, 0.0);
  for (int t = 6; t < 9; ++t) at(*off, t, 180.0);
  EXPECT_FALSE(at(*off, 9.0, 180.0).ready);
}

TEST(InnovationProxy, DeclaresMaxNisAsItsThreshold) {
  const auto d = confgate::test::builtin_loader().describe("confgate/InnovationProxy");
  EXPECT_STREQ(d.parameters[0].name, "max_nis");
  EXPECT_EQ(d.parameters[0].role, CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_BELOW);
  EXPECT_STREQ(d.parameters[0].default_value, "6.635");  // chi-square(1) at 99%
}
}  // namespace
