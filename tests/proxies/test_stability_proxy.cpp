#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "confgate/core/loader.hpp"
#include "confgate/sdk/angles.hpp"
#include "test_support.hpp"

namespace {
using confgate::sdk::Observation;
using confgate::sdk::ProxyVerdict;
using confgate::sdk::ReliabilityProxy;

confgate::core::PluginPtr<ReliabilityProxy> make(int window, double tau) {
  return confgate::test::builtin_loader().create<ReliabilityProxy>(
      "confgate/StabilityProxy",
      {{"window", {std::to_string(window), "test"}}, {"tau_sigma", {std::to_string(tau), "test"}}});
}

std::vector<ProxyVerdict> feed(ReliabilityProxy& proxy, const std::vector<double>& predictions) {
  std::vector<ProxyVerdict> out;
  for (double p : predictions) {
    Observation o;
    o.area = 0.1;
    o.theta_hat = p;
    out.push_back(proxy.evaluate(o));
  }
  return out;
}

// k = 3: windows {10,12,14} -> sqrt(8/3); {12,14,14} -> sqrt(8/9); {14,14,14} -> 0.
TEST(StabilityProxy, HandWorkedWindow) {
  auto proxy = make(3, 1.0);
  const auto v = feed(*proxy, {10, 12, 14, 14, 14});
  EXPECT_FALSE(v[0].ready);
  EXPECT_FALSE(v[0].pass);
  EXPECT_TRUE(std::isnan(v[0].value));
  EXPECT_FALSE(v[1].ready);
  EXPECT_FALSE(v[1].pass);
  ASSERT_TRUE(v[2].ready);
  EXPECT_NEAR(v[2].value, std::sqrt(8.0 / 3.0), 1e-12);
  EXPECT_FALSE(v[2].pass);
  EXPECT_NEAR(v[3].value, std::sqrt(8.0 / 9.0), 1e-12);
  EXPECT_TRUE(v[3].pass);
  EXPECT_NEAR(v[4].value, 0.0, 1e-12);
  EXPECT_TRUE(v[4].pass);
}

// Across the seam {179, -179, 177} is {179, 181, 177}: deviations from 177
// are {2, 4, 0}, std sqrt(8/3). Without the wrap it would be ~167 deg.
TEST(StabilityProxy, ContinuousAcrossTheSeam) {
  auto proxy = make(3, 2.0);
  const auto v = feed(*proxy, {179.0, -179.0, 177.0, -178.0});
  EXPECT_NEAR(v[2].value, std::sqrt(8.0 / 3.0), 1e-12);
  EXPECT_TRUE(v[2].pass);
  // {-179, 177, -178} = {181, 177, 182}: mean 180, deviations {1,-3,2}: sqrt(14/3)
  EXPECT_NEAR(v[3].value, std::sqrt(14.0 / 3.0), 1e-12);
  EXPECT_FALSE(v[3].pass);
}

TEST(StabilityProxy, ThresholdIsInclusive) {
  auto proxy = make(2, 0.5);
  const auto v = feed(*proxy, {10.0, 11.0});  // pop std of {10, 11} = 0.5
  EXPECT_DOUBLE_EQ(v[1].value, 0.5);
  EXPECT_TRUE(v[1].pass);
}

TEST(StabilityProxy, ResetForgetsTheWindow) {
  auto proxy = make(2, 10.0);
  feed(*proxy, {1.0, 2.0});
  proxy->reset();
  const auto v = feed(*proxy, {5.0});
  EXPECT_FALSE(v[0].ready);
}

TEST(StabilityProxy, MatchesPlainRollingStdOnLongSequence) {
  // Away from the seam the proxy equals the paper's rolling population std.
  auto proxy = make(5, 1.0);
  std::vector<double> p;
  for (int i = 0; i < 200; ++i) p.push_back(20.0 + 3.0 * std::sin(i * 0.7) + 0.01 * i);
  const auto v = feed(*proxy, p);
  for (std::size_t t = 4; t < p.size(); ++t) {
    double mean = 0.0;
    for (std::size_t j = 0; j < 5; ++j) mean += p[t - j] / 5.0;
    double var = 0.0;
    for (std::size_t j = 0; j < 5; ++j) var += (p[t - j] - mean) * (p[t - j] - mean) / 5.0;
    EXPECT_NEAR(v[t].value, std::sqrt(var), 1e-11) << t;
  }
}

// evaluate_batch() runs blocks of frames through a vector kernel (on CPUs
// with AVX2): its verdicts must be the frame-by-frame ones to the last bit,
// for any window, any split into batches, across the seam, after a reset,
// and around predictions the kernel does not take (out of range, NaN).
TEST(StabilityProxy, BatchesAreBitIdenticalToFrameByFrame) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Observation> frames(3000);
  double heading = 170.0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    heading = confgate::sdk::wrap_deg(heading + 0.05);  // crosses the seam near frame 200
    frames[i].theta_hat = confgate::sdk::wrap_deg(heading + noise(rng) * (u(rng) < 0.05 ? 20.0 : 1.0));
  }
  frames[1500].theta_hat = 200.0;  // not wrapped: evaluate() wraps it, the kernel must not see it
  frames[2100].theta_hat = std::numeric_limits<double>::quiet_NaN();
  frames[2101].theta_hat = -180.0;  // the range's closed end
  const std::size_t splits[] = {1, 3, 255, 256, 257, 1000};
  for (int window : {2, 3, 5, 7, 16, 64, 65}) {
    auto reference = make(window, 0.3);
    auto batched = make(window, 0.3);
    std::vector<ProxyVerdict> expected(frames.size()), got(frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (i == 2500) reference->reset();
      expected[i] = reference->evaluate(frames[i]);
    }
    std::size_t start = 0, turn = 0;
    while (start < frames.size()) {
      std::size_t count = std::min(splits[turn++ % std::size(splits)], frames.size() - start);
      if (start < 2500 && start + count > 2500) count = 2500 - start;  // the reset falls between batches
      if (start == 2500) batched->reset();
      if (turn % 5 == 0) {
        got[start] = batched->evaluate(frames[start]);  // frame-by-frame calls in between
        count = 1;
      } else {
        batched->evaluate_batch(std::span(frames).subspan(start, count), std::span(got).subspan(start, count));
      }
      start += count;
    }
    for (std::size_t i = 0; i < frames.size(); ++i) {
      ASSERT_EQ(expected[i].ready, got[i].ready) << "window " << window << ", frame " << i;
      ASSERT_EQ(expected[i].pass, got[i].pass) << "window " << window << ", frame " << i;
      ASSERT_EQ(std::memcmp(&expected[i].value, &got[i].value, sizeof(double)), 0)
          << "window " << window << ", frame " << i << ": " << expected[i].value << " vs " << got[i].value;
    }
  }
}

TEST(StabilityProxy, RejectsWindowBelowTwo) { EXPECT_THROW(make(1, 1.0), confgate::core::ParameterError); }
}  // namespace
