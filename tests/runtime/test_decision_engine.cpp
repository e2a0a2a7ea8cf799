// The decision layer on sequences worked out by hand.
#include "confgate/runtime/decision_engine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "confgate/runtime/gate_builder.hpp"
#include "confgate/runtime/metrics.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::runtime;

struct Frame {
  double area, theta_hat, theta_gt;
};

PluginConfig plugin(const char* id, const char* cls, ParameterInputs params) {
  return PluginConfig{id, cls, std::move(params), "test"};
}

std::vector<Decision> run(DecisionEngine& engine, const std::vector<Frame>& frames, MetricsAccumulator* m = nullptr) {
  std::vector<Decision> out;
  for (const auto& f : frames) {
    confgate::sdk::Observation o;
    o.area = f.area;
    o.theta_hat = f.theta_hat;
    out.push_back(engine.step(o));
    if (m) m->add(f.theta_hat, f.theta_gt, out.back().command, out.back().action == Action::kExecute);
  }
  return out;
}

// 7 frames, full gate (window 2), tau_area 0.025583, tau_sigma 0.256323.
const std::vector<Frame> kSequence = {
    {0.05, 10.0, 10.0}, {0.05, 11.0, 10.0}, {0.05, 10.0, 10.0}, {0.01, 10.1, 10.0},
    {0.05, 10.2, 10.0}, {0.05, 10.1, 10.0}, {0.05, 10.2, 10.0},
};

GateConfig full_gate(PluginConfig policy) {
  GateConfig c;
  c.proxies = {plugin("area", kAreaProxyClass, {}), plugin("stability", kStabilityProxyClass, {{"window", {"2", ""}}})};
  c.hold_policy = std::move(policy);
  return c;
}

TEST(DecisionEngine, FullGateWithBlendByHand) {
  auto engine = build_engine(confgate::test::builtin_loader(), full_gate(plugin("hold_policy", kBlendHoldClass, {})));
  MetricsAccumulator acc;
  const auto d = run(engine, kSequence, &acc);
  // t1 not ready: HOLD, u1 = p1. t2,t3: sigma 0.5 > tau: HOLD, blend alpha 0.1.
  // t4: area 0.01 < tau_area: HOLD. t5..t7: EXECUTE.
  const std::vector<Action> actions = {Action::kHold, Action::kHold, Action::kHold, Action::kHold,
                                       Action::kExecute, Action::kExecute, Action::kExecute};
  const std::vector<std::uint32_t> holds = {1, 2, 3, 4, 0, 0, 0};
  const std::vector<double> u = {10.0, 10.1, 10.09, 10.091, 10.2, 10.1, 10.2};
  const std::vector<std::uint32_t> failed = {0b10, 0b10, 0b10, 0b01, 0, 0, 0};
  for (std::size_t t = 0; t < d.size(); ++t) {
    EXPECT_EQ(d[t].action, actions[t]) << t;
    EXPECT_EQ(d[t].hold_count, holds[t]) << t;
    EXPECT_NEAR(d[t].command, u[t], 1e-12) << t;
    EXPECT_EQ(d[t].failed_mask, failed[t]) << t;
  }
  const Metrics m = acc.result();
  EXPECT_EQ(m.frames, 7u);
  EXPECT_NEAR(*m.exec_frac, 3.0 / 7.0, 1e-15);
  EXPECT_NEAR(*m.mae_exec, 0.5 / 3.0, 1e-12);
  EXPECT_NEAR(*m.mae_issued, 0.781 / 7.0, 1e-12);
  EXPECT_NEAR(*m.mae_pred, 1.6 / 7.0, 1e-12);
  EXPECT_NEAR(*m.rmse_pred, std::sqrt(1.1 / 7.0), 1e-12);
  EXPECT_NEAR(*m.mean_jerk, 0.638 / 5.0, 1e-12);
}

TEST(DecisionEngine, FullGateWithFreezeByHand) {
  auto engine = build_engine(confgate::test::builtin_loader(), full_gate(plugin("hold_policy", kFreezeHoldClass, {})));
  MetricsAccumulator acc;
  const auto d = run(engine, kSequence, &acc);
  const std::vector<double> u = {10.0, 10.0, 10.0, 10.0, 10.2, 10.1, 10.2};
  for (std::size_t t = 0; t < d.size(); ++t) EXPECT_NEAR(d[t].command, u[t], 1e-12) << t;
  const Metrics m = acc.result();
  EXPECT_NEAR(*m.exec_frac, 3.0 / 7.0, 1e-15);  // same gate decisions as blend
  EXPECT_NEAR(*m.mae_exec, 0.5 / 3.0, 1e-12);
  EXPECT_NEAR(*m.mae_issued, 0.5 / 7.0, 1e-12);
  EXPECT_NEAR(*m.mean_jerk, 0.7 / 5.0, 1e-12);
}

// Stability-only, window 2, tau 1.5, blend alpha 0.5, ground truth at the seam.
TEST(DecisionEngine, CrossesTheSeamByHand) {
  GateConfig c;
  c.proxies = {plugin("stability", kStabilityProxyClass, {{"window", {"2", ""}}, {"tau_sigma", {"1.5", ""}}})};
  c.hold_policy = plugin("hold_policy", kBlendHoldClass, {{"alpha", {"0.5", ""}}, {"rho", {"0.5", ""}}});
  auto engine = build_engine(confgate::test::builtin_loader(), c);
  MetricsAccumulator acc;
  const auto d = run(engine, {{1, 178, 180}, {1, 179, 180}, {1, -179, 180}, {1, -170, 180}, {1, -171, 180}}, &acc);
  const std::vector<Action> actions = {Action::kHold, Action::kExecute, Action::kExecute, Action::kHold,
                                       Action::kExecute};
  const std::vector<double> u = {178.0, 179.0, -179.0, -174.5, -171.0};
  for (std::size_t t = 0; t < d.size(); ++t) {
    EXPECT_EQ(d[t].action, actions[t]) << t;
    EXPECT_DOUBLE_EQ(d[t].command, u[t]) << t;
  }
  const Metrics m = acc.result();
  EXPECT_NEAR(*m.mae_pred, 23.0 / 5.0, 1e-12);
  EXPECT_NEAR(*m.mae_issued, 18.5 / 5.0, 1e-12);
  EXPECT_NEAR(*m.mae_exec, 11.0 / 3.0, 1e-12);
  EXPECT_NEAR(*m.mean_jerk, 4.5 / 3.0, 1e-12);
}

TEST(DecisionEngine, AlwaysGateExecutesEveryFrameAndWrapsCommands) {
  GateConfig c;
  c.hold_policy = plugin("hold_policy", kFreezeHoldClass, {});
  auto engine = build_engine(confgate::test::builtin_loader(), c);
  const auto d = run(engine, {{0.001, 190.0, 0}, {0.001, -5.0, 0}});
  EXPECT_EQ(d[0].action, Action::kExecute);
  EXPECT_DOUBLE_EQ(d[0].command, -170.0);
  EXPECT_EQ(d[1].action, Action::kExecute);
  EXPECT_EQ(d[1].hold_count, 0u);
}

TEST(DecisionEngine, HoldCountResetsOnExecute) {
  GateConfig c;
  c.proxies = {plugin("area", kAreaProxyClass, {{"tau_area", {"0.5", ""}}})};
  c.hold_policy = plugin("hold_policy", kFreezeHoldClass, {});
  auto engine = build_engine(confgate::test::builtin_loader(), c);
  const auto d = run(engine, {{0.1, 1, 0}, {0.1, 2, 0}, {0.9, 3, 0}, {0.1, 4, 0}});
  EXPECT_EQ(d[0].hold_count, 1u);
  EXPECT_DOUBLE_EQ(d[0].command, 1.0);  // u1 = p1 even on HOLD
  EXPECT_EQ(d[1].hold_count, 2u);
  EXPECT_DOUBLE_EQ(d[1].command, 1.0);
  EXPECT_EQ(d[2].hold_count, 0u);
  EXPECT_EQ(d[3].hold_count, 1u);
  EXPECT_DOUBLE_EQ(d[3].command, 3.0);
}

TEST(DecisionEngine, NonFinitePredictionIsHeldNeverIssued) {
  auto engine = build_engine(confgate::test::builtin_loader(), default_gate_config());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto d = run(engine, {{0.1, 5.0, 0}, {0.1, nan, 0}, {0.1, std::numeric_limits<double>::infinity(), 0}});
  EXPECT_EQ(d[1].action, Action::kHold);
  EXPECT_DOUBLE_EQ(d[1].command, 5.0);
  EXPECT_EQ(d[2].hold_count, 3u);
  EXPECT_DOUBLE_EQ(d[2].command, 5.0);
}

TEST(DecisionEngine, ResetStartsANewStream) {
  GateConfig c;
  c.proxies = {plugin("stability", kStabilityProxyClass, {{"window", {"2", ""}}, {"tau_sigma", {"10", ""}}})};
  c.hold_policy = plugin("hold_policy", kFreezeHoldClass, {});
  auto engine = build_engine(confgate::test::builtin_loader(), c);
  run(engine, {{1, 1, 0}, {1, 2, 0}});
  engine.reset();
  const auto d = run(engine, {{1, 50, 0}});
  EXPECT_EQ(d[0].action, Action::kHold);  // window empty again
  EXPECT_EQ(d[0].hold_count, 1u);
  EXPECT_DOUBLE_EQ(d[0].command, 50.0);
}
}  // namespace

namespace {
TEST(DecisionEngine, BatchEqualsFrameByFrameIncludingNonFiniteFrames) {
  std::vector<confgate::sdk::Observation> frames(1000);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].area = (i % 17 == 0) ? 0.01 : 0.05;
    frames[i].theta_hat = confgate::sdk::wrap_deg(170.0 + 0.05 * static_cast<double>(i) + ((i % 23 == 0) ? 3.0 : 0.0));
  }
  frames[300].theta_hat = std::numeric_limits<double>::quiet_NaN();  // forces the per-frame fallback in one chunk
  auto single = build_engine(confgate::test::builtin_loader(), default_gate_config());
  auto batch = build_engine(confgate::test::builtin_loader(), default_gate_config());
  std::vector<Decision> out(frames.size());
  std::vector<confgate::sdk::ProxyVerdict> verdicts(frames.size() * 2);
  batch.step_batch(frames, out, verdicts);
  std::size_t holds = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Decision d = single.step(frames[i]);
    ASSERT_EQ(d.action, out[i].action) << i;
    ASSERT_EQ(d.hold_count, out[i].hold_count) << i;
    ASSERT_EQ(d.command, out[i].command) << i;
    ASSERT_EQ(d.failed_mask, out[i].failed_mask) << i;
    for (std::size_t p = 0; p < 2; ++p) {
      const double a = single.verdicts()[p].value, b = verdicts[i * 2 + p].value;
      ASSERT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << i;
    }
    holds += d.action == Action::kHold;
  }
  EXPECT_GT(holds, 50u);  // the sequence exercises both branches
}
}  // namespace
