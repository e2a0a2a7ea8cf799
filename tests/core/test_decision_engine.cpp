// The decision layer on sequences worked out by hand.
#include "confgate/core/decision_engine.hpp"
#include "confgate/presets/paper_gate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "confgate/core/gate_builder.hpp"
#include "confgate/core/metrics.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::presets;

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

// Every field of two decisions (batch against step and the like).
::testing::AssertionResult same_decision(const Decision& got, const Decision& want) {
  const bool same_command = got.command == want.command || (std::isnan(got.command) && std::isnan(want.command));
  if (got.action == want.action && got.reason == want.reason && got.fault == want.fault &&
      got.hold_count == want.hold_count && got.has_command == want.has_command && got.failed_mask == want.failed_mask &&
      same_command)
    return ::testing::AssertionSuccess();
  const auto text = [](const Decision& d) {
    std::ostringstream out;
    out.precision(17);  // commands that differ in the last bit must print differently
    out << confgate::sdk::reason_name(d.reason) << " action " << static_cast<int>(d.action) << " fault "
        << plugin_fault_name(d.fault) << " hold " << d.hold_count << " mask " << d.failed_mask << " command "
        << d.command << (d.has_command ? "" : " (none)");
    return out.str();
  };
  return ::testing::AssertionFailure() << "got " << text(got) << ", want " << text(want);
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
  const std::vector<Action> actions = {Action::kHold,    Action::kHold,    Action::kHold,   Action::kHold,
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
  auto engine = build_engine(confgate::test::builtin_loader(), paper_gate());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto d = run(engine, {{0.1, 5.0, 0}, {0.1, nan, 0}, {0.1, std::numeric_limits<double>::infinity(), 0}});
  EXPECT_EQ(d[1].action, Action::kHold);
  EXPECT_DOUBLE_EQ(d[1].command, 5.0);
  EXPECT_EQ(d[2].hold_count, 3u);
  EXPECT_DOUBLE_EQ(d[2].command, 5.0);
  EXPECT_EQ(d[1].reason, Reason::kRejectedInput);
  EXPECT_EQ(d[1].failed_mask, 0u);  // no proxy judged it: no bit set, no sentinel
  for (const auto& v : engine.verdicts()) EXPECT_FALSE(v.ready);
}

TEST(DecisionEngine, BeforeAnyValidPredictionThereIsNoCommand) {
  auto engine = build_engine(confgate::test::builtin_loader(), paper_gate());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto d = run(engine, {{0.1, nan, 0}, {0.1, 7.0, 0}});
  EXPECT_EQ(d[0].reason, Reason::kNoCommandYet);
  EXPECT_FALSE(d[0].has_command);
  EXPECT_TRUE(std::isnan(d[0].command));
  EXPECT_EQ(d[0].hold_count, 1u);
  EXPECT_TRUE(d[1].has_command);
  EXPECT_DOUBLE_EQ(d[1].command, 7.0);        // u_1 = p_1 for the first valid prediction
  EXPECT_EQ(d[1].reason, Reason::kNotReady);  // the stability window is not full yet
}

// Issue 9, finding 1 at the engine: 1e308 and -1e308 are wrapped before any
// difference, so the stability proxy's value stays finite and the frame is
// judged on a real spread instead of NaN read as "perfectly stable".
TEST(DecisionEngine, HugePredictionsAreWrappedNeverOverflowIntoAPass) {
  GateConfig c;
  c.proxies = {plugin("stability", kStabilityProxyClass, {})};  // window 5, tau_sigma 0.256323
  c.hold_policy = plugin("hold_policy", kFreezeHoldClass, {});
  auto engine = build_engine(confgate::test::builtin_loader(), c);
  const auto d = run(
      engine,
      {{0.1, 10, 0}, {0.1, 10, 0}, {0.1, 10, 0}, {0.1, 1e308, 0}, {0.1, -1e308, 0}, {0.1, 1e308, 0}, {0.1, -1e308, 0}});
  for (std::size_t t = 0; t < d.size(); ++t) {
    EXPECT_EQ(d[t].action, Action::kHold) << t;
    EXPECT_GE(d[t].command, -180.0) << t;
    EXPECT_LT(d[t].command, 180.0) << t;
  }
  for (std::size_t t = 4; t < d.size(); ++t) EXPECT_EQ(d[t].reason, Reason::kProxyFailed) << t;
  EXPECT_TRUE(std::isfinite(engine.verdicts()[0].value));
  EXPECT_GT(engine.verdicts()[0].value, 1.0);  // a wide spread, honestly measured
}

TEST(DecisionEngine, ReasonsTellNotReadyFromFailed) {
  auto engine = build_engine(confgate::test::builtin_loader(), full_gate(plugin("hold_policy", kFreezeHoldClass, {})));
  // window 2: frame 1 is not ready (NOT_READY); frame 2 has a small box and
  // a ready stability (PROXY_FAILED, mask area only); frame 3 passes.
  const auto d = run(engine, {{0.05, 10.0, 0}, {0.01, 10.0, 0}, {0.05, 10.0, 0}});
  EXPECT_EQ(d[0].reason, Reason::kNotReady);
  EXPECT_EQ(d[0].failed_mask, 2u);
  EXPECT_EQ(d[1].reason, Reason::kProxyFailed);
  EXPECT_EQ(d[1].failed_mask, 1u);
  EXPECT_EQ(d[2].reason, Reason::kExecuted);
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
  auto single = build_engine(confgate::test::builtin_loader(), paper_gate());
  auto batch = build_engine(confgate::test::builtin_loader(), paper_gate());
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

// ---------------------------------------------------------------- isolation
namespace isolation {

PluginLoader& loader_with_misbehaving() {
  static PluginLoader loader({confgate::test::builtin_plugin_dir(), confgate::test::fixture_dir("misbehaving")});
  return loader;
}

GateConfig gate_with_proxy(ParameterInputs misbehaving, PluginConfig policy) {
  GateConfig c;
  c.proxies = {plugin("area", kAreaProxyClass, {}), plugin("bad", "fixture/MisbehavingProxy", std::move(misbehaving))};
  c.hold_policy = std::move(policy);
  return c;
}

std::vector<Frame> steady(int n) { return std::vector<Frame>(static_cast<std::size_t>(n), Frame{0.05, 20.0, 20.0}); }

TEST(DecisionEngineIsolation, ProxyThatThrowsFailsTheFrameAndIsCounted) {
  // Throws on frames 3, 6, 9: those HOLD (freeze repeats 20), the rest EXECUTE.
  auto engine = build_engine(loader_with_misbehaving(),
                             gate_with_proxy({{"mode", {"throw", ""}}, {"first", {"3", ""}}, {"every", {"3", ""}}},
                                             plugin("hold_policy", kFreezeHoldClass, {})));
  const auto d = run(engine, steady(9));
  for (std::size_t t = 0; t < d.size(); ++t) {
    const bool threw = (t + 1) % 3 == 0;
    EXPECT_EQ(d[t].action, threw ? Action::kHold : Action::kExecute) << t;
    EXPECT_EQ(d[t].failed_mask, threw ? 0b10u : 0u) << t;
    EXPECT_EQ(d[t].fault, threw ? PluginFault::kProxyThrew : PluginFault::kNone) << t;
    EXPECT_DOUBLE_EQ(d[t].command, 20.0);
  }
  EXPECT_EQ(engine.faults().proxy_threw, 3u);
  EXPECT_EQ(engine.faults().total(), 3u);
  EXPECT_EQ(engine.last_fault(), "proxy 'bad' (fixture/MisbehavingProxy) threw: the frame failed it and it was reset");
}

TEST(DecisionEngineIsolation, NonFiniteProxyValueFailsTheFrame) {
  auto engine = build_engine(loader_with_misbehaving(),
                             gate_with_proxy({{"mode", {"nan", ""}}, {"first", {"2", ""}}, {"every", {"100", ""}}},
                                             plugin("hold_policy", kFreezeHoldClass, {})));
  const auto d = run(engine, steady(3));
  EXPECT_EQ(d[1].action, Action::kHold);  // the proxy said "pass" with value NaN: not believed
  EXPECT_EQ(d[1].fault, PluginFault::kProxyNonFinite);
  EXPECT_EQ(d[1].reason, Reason::kPluginFault);
  EXPECT_EQ(d[2].action, Action::kExecute);
  EXPECT_EQ(engine.faults().proxy_non_finite, 1u);
}

TEST(DecisionEngineIsolation, BatchPathIsolatesLikeStep) {
  // The batch path cannot tell which frame of a chunk threw: the chunk fails
  // the proxy. Here every frame throws, so both paths agree frame by frame.
  const ParameterInputs always{{"mode", {"throw", ""}}, {"first", {"1", ""}}, {"every", {"1", ""}}};
  auto a =
      build_engine(loader_with_misbehaving(), gate_with_proxy(always, plugin("hold_policy", kFreezeHoldClass, {})));
  auto b =
      build_engine(loader_with_misbehaving(), gate_with_proxy(always, plugin("hold_policy", kFreezeHoldClass, {})));
  std::vector<confgate::sdk::Observation> in(600);
  for (std::size_t i = 0; i < in.size(); ++i) {
    in[i].area = 0.05;
    in[i].theta_hat = 30.0 + static_cast<double>(i % 7);
  }
  std::vector<Decision> out(in.size());
  b.step_batch(in, out);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Decision d = a.step(in[i]);
    EXPECT_EQ(out[i].action, Action::kHold);
    EXPECT_EQ(out[i].action, d.action);
    EXPECT_DOUBLE_EQ(out[i].command, d.command);
    EXPECT_EQ(out[i].hold_count, d.hold_count);
    EXPECT_EQ(out[i].fault, PluginFault::kProxyThrew);
  }
  EXPECT_EQ(a.faults().proxy_threw, 600u);
  EXPECT_EQ(b.faults().proxy_threw, 3u);       // one per chunk of 256: 256 + 256 + 88
  EXPECT_DOUBLE_EQ(out.back().command, 30.0);  // u1 = p1 = 30, frozen since
}

TEST(DecisionEngineIsolation, PolicyThatThrowsOrReturnsNaNFreezes) {
  for (const char* mode : {"throw", "nan"}) {
    GateConfig c;
    c.proxies = {plugin("area", kAreaProxyClass, {})};
    c.hold_policy = plugin("hold_policy", "fixture/MisbehavingPolicy", {{"mode", {mode, ""}}, {"every", {"1", ""}}});
    auto engine = build_engine(loader_with_misbehaving(), c);
    // EXECUTE 20, then two small-box frames HOLD: the policy fails each time.
    const auto d = run(engine, {{0.05, 20.0, 20.0}, {0.001, 50.0, 20.0}, {0.001, 60.0, 20.0}});
    EXPECT_EQ(d[1].action, Action::kHold);
    EXPECT_DOUBLE_EQ(d[1].command, 20.0) << mode;
    EXPECT_DOUBLE_EQ(d[2].command, 20.0) << mode;
    EXPECT_EQ(d[2].hold_count, 2u);
    const auto expected = std::string(mode) == "throw" ? PluginFault::kPolicyThrew : PluginFault::kPolicyNonFinite;
    EXPECT_EQ(d[1].fault, expected) << mode;
    EXPECT_EQ(engine.faults().total(), 2u) << mode;
  }
}

TEST(DecisionEngineIsolation, BatchPathIsolatesPolicyFaultsLikeStep) {
  // Policy faults on some hold frames, for both scopes (a kHoldFramesOnly
  // policy is asked on hold frames only): every field of every decision agrees.
  for (const char* mode : {"throw", "nan"})
    for (const char* hold_frames_only : {"0", "1"}) {
      GateConfig c;
      c.proxies = {plugin("area", kAreaProxyClass, {}),
                   plugin("stability", kStabilityProxyClass, {{"window", {"3", ""}}})};
      c.hold_policy =
          plugin("hold_policy", "fixture/MisbehavingPolicy",
                 {{"mode", {mode, ""}}, {"every", {"3", ""}}, {"hold_frames_only", {hold_frames_only, ""}}});
      auto a = build_engine(loader_with_misbehaving(), c);
      auto b = build_engine(loader_with_misbehaving(), c);
      std::vector<confgate::sdk::Observation> in(700);
      for (std::size_t i = 0; i < in.size(); ++i) {
        in[i].area = (i * 7) % 11 < 3 ? 0.001 : 0.05;  // irregular small-box holds
        in[i].theta_hat = 30.0 + static_cast<double>((i * 5) % 9) * 0.05;
        in[i].stamp = 0.1 * static_cast<double>(i);
      }
      std::vector<Decision> out(in.size());
      b.step_batch(in, out);
      std::size_t policy_faults = 0;
      for (std::size_t i = 0; i < in.size(); ++i) {
        const Decision d = a.step(in[i]);
        SCOPED_TRACE(std::string(mode) + " hold_frames_only=" + hold_frames_only + " frame " + std::to_string(i));
        ASSERT_TRUE(same_decision(out[i], d));
        policy_faults += d.fault != PluginFault::kNone;
      }
      EXPECT_GT(policy_faults, 50u);  // every third policy call on about 280 held frames
      EXPECT_EQ(a.faults().total(), b.faults().total());
      EXPECT_EQ(a.faults().total(), policy_faults);
    }
}

}  // namespace isolation

namespace {
// Debounce on kSequence (window 2, freeze): t1-t4 HOLD as before; after the
// HOLD at t4, t5 is the first passing frame in a row (DEBOUNCING, frozen),
// t6 the second: EXECUTE resumes there.
TEST(DecisionEngine, DebounceHoldsUntilEnoughPassingFramesInARow) {
  GateConfig config = full_gate(plugin("hold_policy", kFreezeHoldClass, {}));
  config.debounce_frames = 2;
  auto engine = build_engine(confgate::test::builtin_loader(), config);
  const auto d = run(engine, kSequence);
  const std::vector<Action> actions = {Action::kHold, Action::kHold,    Action::kHold,   Action::kHold,
                                       Action::kHold, Action::kExecute, Action::kExecute};
  const std::vector<Reason> reasons = {Reason::kNotReady,    Reason::kProxyFailed, Reason::kProxyFailed,
                                       Reason::kProxyFailed, Reason::kDebouncing,  Reason::kExecuted,
                                       Reason::kExecuted};
  const std::vector<std::uint32_t> holds = {1, 2, 3, 4, 5, 0, 0};
  const std::vector<double> u = {10.0, 10.0, 10.0, 10.0, 10.0, 10.1, 10.2};
  for (std::size_t t = 0; t < d.size(); ++t) {
    EXPECT_EQ(d[t].action, actions[t]) << t;
    EXPECT_EQ(d[t].reason, reasons[t]) << t;
    EXPECT_EQ(d[t].hold_count, holds[t]) << t;
    EXPECT_EQ(d[t].command, u[t]) << t;
    EXPECT_EQ(d[t].failed_mask, t == 4 ? 0u : d[t].failed_mask) << t;  // a debounce hold fails no proxy
  }
  // A failure inside the debounce starts the count again; a rejected sample too.
  engine.reset();
  std::vector<Frame> seq(kSequence.begin(), kSequence.end());
  seq.push_back({0.01, 10.2, 10.0});  // t8 fails area
  seq.push_back({0.05, 10.2, 10.0});  // t9: first passing again
  seq.push_back({0.05, 10.2, 10.0});  // t10: EXECUTE
  const auto e = run(engine, seq);
  EXPECT_EQ(e[7].reason, Reason::kProxyFailed);
  EXPECT_EQ(e[8].reason, Reason::kDebouncing);
  EXPECT_EQ(e[9].action, Action::kExecute);
  EXPECT_EQ(engine.hold_without_prediction(Reason::kRejectedInput).hold_count, 1u);
  confgate::sdk::Observation o;
  o.area = 0.05;
  o.theta_hat = 10.2;
  EXPECT_EQ(engine.step(o).reason, Reason::kDebouncing);  // the rejected sample broke the run
  EXPECT_EQ(engine.step(o).action, Action::kExecute);
}

TEST(DecisionEngine, DebounceOneIsThePaperAndBatchEqualsStep) {
  for (std::uint32_t debounce : {1u, 3u}) {
    GateConfig config = full_gate(plugin("hold_policy", kBlendHoldClass, {}));
    config.debounce_frames = debounce;
    auto a = build_engine(confgate::test::builtin_loader(), config);
    auto b = build_engine(confgate::test::builtin_loader(), config);
    std::vector<confgate::sdk::Observation> in;
    for (int i = 0; i < 700; ++i) {  // spans chunks; every 7th frame fails area
      confgate::sdk::Observation o;
      o.frame = i;
      o.area = i % 7 == 3 ? 0.01 : 0.05;
      o.theta_hat = 10.0 + 0.01 * (i % 5);
      in.push_back(o);
    }
    std::vector<Decision> batch(in.size());
    b.step_batch(in, batch);
    std::size_t debouncing = 0;
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Decision d = a.step(in[i]);
      EXPECT_EQ(d.action, batch[i].action) << i;
      EXPECT_EQ(d.reason, batch[i].reason) << i;
      EXPECT_EQ(d.command, batch[i].command) << i;
      debouncing += d.reason == Reason::kDebouncing;
    }
    EXPECT_EQ(debouncing > 0, debounce > 1);
  }
  GateConfig zero = full_gate(plugin("hold_policy", kFreezeHoldClass, {}));
  zero.debounce_frames = 0;
  EXPECT_THROW(build_engine(confgate::test::builtin_loader(), zero), GateConfigError);
}

/// Records what the engine hands a policy; returns NaN on one chosen call.
class RecordingPolicy final : public confgate::sdk::HoldPolicy {
 public:
  struct Seen {
    double dt, prediction, previous;
    bool has_previous;
    Action action;
    Reason reason;
    std::uint32_t hold_count;
    std::vector<std::string> ids;
    std::vector<double> values;
    std::int64_t frame;
  };
  std::vector<Seen> seen;
  std::size_t fail_on_call = 0;  // 1-based; 0: never
  void configure(const confgate::sdk::ParameterSet&) override {}
  double issue(const confgate::sdk::PolicyContext& c) override {
    Seen s{c.dt, c.prediction, c.previous_command,  c.has_previous, c.action, c.reason, c.hold_count,
           {},   {},           c.observation->frame};
    for (const auto& v : c.verdicts) {
      s.ids.emplace_back(v.id);
      s.values.push_back(v.value);
    }
    seen.push_back(s);
    if (seen.size() == fail_on_call) return std::numeric_limits<double>::quiet_NaN();
    return confgate::sdk::issues_prediction(c) ? c.prediction : c.previous_command;
  }
};

DecisionEngine engine_with(RecordingPolicy& policy) {
  std::vector<ProxySlot> slots;
  slots.push_back({"area", kAreaProxyClass,
                   confgate::test::builtin_loader().create<confgate::sdk::ReliabilityProxy>(kAreaProxyClass)});
  // Not owned: the deleter has no library and no destroy function.
  return DecisionEngine(std::move(slots), PluginPtr<confgate::sdk::HoldPolicy>(&policy), "test/Recording");
}

TEST(DecisionEngine, PolicySeesEveryFrameWithItsContext) {
  RecordingPolicy policy;
  auto engine = engine_with(policy);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double stamps[] = {0.0, 0.1, 0.25, nan, 0.5, 0.6};
  const double areas[] = {0.05, 0.01, 0.05, 0.05, 0.05, 0.05};
  const double theta[] = {1.0, 2.0, 370.0, 4.0, nan, 6.0};  // 370 wraps to 10; NaN is rejected
  for (int i = 0; i < 6; ++i) {
    confgate::sdk::Observation o;
    o.frame = i;
    o.stamp = stamps[i];
    o.area = areas[i];
    o.theta_hat = theta[i];
    engine.step(o);
  }
  ASSERT_EQ(policy.seen.size(), 5u);  // not on the rejected frame 4
  const auto& s = policy.seen;
  EXPECT_TRUE(std::isnan(s[0].dt));
  EXPECT_FALSE(s[0].has_previous);
  EXPECT_EQ(s[0].action, Action::kExecute);
  EXPECT_NEAR(s[1].dt, 0.1, 1e-15);
  EXPECT_EQ(s[1].action, Action::kHold);
  EXPECT_EQ(s[1].reason, Reason::kProxyFailed);
  EXPECT_EQ(s[1].hold_count, 1u);
  EXPECT_EQ(s[1].previous, 1.0);
  EXPECT_EQ(s[1].ids, (std::vector<std::string>{"area"}));
  EXPECT_EQ(s[1].values, (std::vector<double>{0.01}));
  EXPECT_NEAR(s[2].dt, 0.15, 1e-15);
  EXPECT_EQ(s[2].prediction, 10.0);  // wrapped before the policy sees it
  EXPECT_EQ(s[2].hold_count, 0u);
  EXPECT_TRUE(std::isnan(s[3].dt));  // frame 3 has no stamp
  EXPECT_TRUE(std::isnan(s[4].dt));  // frame 5 follows an unstamped frame
  EXPECT_EQ(s[4].frame, 5);
}

TEST(DecisionEngine, PolicyFaultOnAnExecuteFrameHoldsThePreviousCommand) {
  RecordingPolicy policy;
  policy.fail_on_call = 2;
  auto engine = engine_with(policy);
  confgate::sdk::Observation o;
  o.area = 0.05;
  o.theta_hat = 5.0;
  EXPECT_EQ(engine.step(o).command, 5.0);
  o.theta_hat = 6.0;
  const Decision d = engine.step(o);  // every proxy passed, but the policy returned NaN
  EXPECT_EQ(d.action, Action::kHold);
  EXPECT_EQ(d.reason, Reason::kPluginFault);
  EXPECT_EQ(d.fault, PluginFault::kPolicyNonFinite);
  EXPECT_EQ(d.command, 5.0);
  EXPECT_EQ(d.hold_count, 1u);
  EXPECT_EQ(engine.faults().policy_non_finite, 1u);
  EXPECT_EQ(engine.step(o).action, Action::kExecute);
  // Before any command: nothing to hold, no NaN issued as a heading.
  RecordingPolicy first;
  first.fail_on_call = 1;
  auto fresh = engine_with(first);
  const Decision none = fresh.step(o);
  EXPECT_FALSE(none.has_command);
  EXPECT_TRUE(std::isnan(none.command));
  EXPECT_EQ(none.reason, Reason::kNoCommandYet);
  EXPECT_EQ(none.fault, PluginFault::kPolicyNonFinite);
}
}  // namespace

namespace {
// A verdict column nobody filled (a short or null columns input) is a
// failing, not-ready proxy: the frame HOLDs, it never EXECUTEs.
TEST(DecisionEngine, DecideBatchWithAMissingVerdictColumnNeverExecutes) {
  auto& loader = confgate::test::builtin_loader();
  auto engine = build_engine(loader, full_gate(plugin("hold_policy", kFreezeHoldClass, {})));
  std::vector<confgate::sdk::Observation> in(20);
  for (int i = 0; i < 20; ++i) {
    in[i].frame = i;
    in[i].area = 0.05;
    in[i].theta_hat = 10.0;
  }
  const std::vector<confgate::sdk::ProxyVerdict> passing(in.size(), confgate::sdk::ProxyVerdict{0.05, true, true});
  std::vector<Decision> out(in.size());
  const confgate::sdk::ProxyVerdict* one[] = {passing.data()};  // two proxies, one column
  engine.decide_batch(in, one, out);
  for (const auto& d : out) {
    EXPECT_NE(d.action, Action::kExecute);
    EXPECT_EQ(d.failed_mask & 2u, 2u);  // the stability proxy, never judged
  }
  const confgate::sdk::ProxyVerdict* null_column[] = {passing.data(), nullptr};
  engine.reset();
  engine.decide_batch(in, null_column, out);
  for (const auto& d : out) EXPECT_NE(d.action, Action::kExecute);
  const confgate::sdk::ProxyVerdict* both[] = {passing.data(), passing.data()};
  engine.reset();
  engine.decide_batch(in, both, out);
  EXPECT_EQ(out.back().action, Action::kExecute);  // with both columns it does
}

// The evaluation's fast path against step_batch: proxies judged once, then
// decided by the engine; wrapping, NaN frames and debounce included.
TEST(DecisionEngine, DecideBatchOnSharedVerdictsEqualsStepBatch) {
  auto& loader = confgate::test::builtin_loader();
  GateConfig config = full_gate(plugin("hold_policy", kBlendHoldClass, {}));
  config.debounce_frames = 2;
  auto reference = build_engine(loader, config);
  auto fast = build_engine(loader, config);
  std::vector<confgate::sdk::Observation> in;
  for (int i = 0; i < 600; ++i) {
    confgate::sdk::Observation o;
    o.frame = i;
    o.area = i % 11 == 5 ? 0.01 : 0.05;
    o.theta_hat = i % 97 == 50 ? std::numeric_limits<double>::quiet_NaN() : i % 89 == 7 ? 370.0 : 10.0 + 0.05 * (i % 4);
    in.push_back(o);
  }
  std::vector<Decision> expected(in.size()), got(in.size());
  reference.step_batch(in, expected);
  std::vector<std::vector<confgate::sdk::ProxyVerdict>> columns(2, std::vector<confgate::sdk::ProxyVerdict>(in.size()));
  auto area = loader.create<confgate::sdk::ReliabilityProxy>(kAreaProxyClass);
  auto stability = loader.create<confgate::sdk::ReliabilityProxy>(kStabilityProxyClass, {{"window", {"2", ""}}});
  EXPECT_EQ(DecisionEngine::judge_batch(*area, in, columns[0]), 0u);
  EXPECT_EQ(DecisionEngine::judge_batch(*stability, in, columns[1]), 0u);
  const confgate::sdk::ProxyVerdict* pointers[] = {columns[0].data(), columns[1].data()};
  fast.decide_batch(in, pointers, got);
  std::size_t rejected = 0, debouncing = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(got[i].action, expected[i].action) << i;
    EXPECT_EQ(got[i].reason, expected[i].reason) << i;
    EXPECT_EQ(got[i].failed_mask, expected[i].failed_mask) << i;
    EXPECT_EQ(got[i].hold_count, expected[i].hold_count) << i;
    EXPECT_TRUE(got[i].command == expected[i].command ||
                (std::isnan(got[i].command) && std::isnan(expected[i].command)))
        << i;
    rejected += got[i].reason == Reason::kRejectedInput;
    debouncing += got[i].reason == Reason::kDebouncing;
  }
  EXPECT_EQ(rejected, 6u);  // i = 50, 147, ..., 535
  EXPECT_GT(debouncing, 0u);
}
}  // namespace

namespace {
// A stream fed as uneven batches, single steps and stale-stream holds in
// between carries its state (debounce run, hold count, last command, the
// policy's dt) across every boundary exactly as step() on each frame does.
TEST(DecisionEngine, BatchesOfAnySizeMixedWithStepsContinueOneStream) {
  const auto frame_at = [](int i) {
    confgate::sdk::Observation o;
    o.frame = i;
    o.stamp = 0.05 * i;
    o.area = i % 13 == 4 || i % 29 == 0 ? 0.01 : 0.05;
    o.theta_hat = i == 300 ? std::numeric_limits<double>::quiet_NaN() : i % 41 == 9 ? 200.0 : 10.0 + 0.04 * (i % 6);
    return o;
  };
  GateConfig config = full_gate(plugin("hold_policy", kBlendHoldClass, {}));
  config.debounce_frames = 2;
  auto reference = build_engine(confgate::test::builtin_loader(), config);
  auto mixed = build_engine(confgate::test::builtin_loader(), config);
  const std::size_t pieces[] = {1, 7, 255, 256, 257, 0, 3, 40};  // 0: one step(), then a stale hold
  int next_frame = 0;
  std::size_t executes = 0, debouncing = 0;
  for (int round = 0; round < 3; ++round)
    for (const std::size_t piece : pieces) {
      std::vector<confgate::sdk::Observation> in;
      for (std::size_t k = 0; k < std::max<std::size_t>(piece, 1); ++k) in.push_back(frame_at(next_frame++));
      std::vector<Decision> got(in.size());
      if (piece == 0)
        got[0] = mixed.step(in[0]);
      else
        mixed.step_batch(in, got);
      for (std::size_t k = 0; k < in.size(); ++k) {
        const Decision want = reference.step(in[k]);
        SCOPED_TRACE("frame " + std::to_string(in[k].frame));
        ASSERT_TRUE(same_decision(got[k], want));
        executes += want.action == Action::kExecute;
        debouncing += want.reason == Reason::kDebouncing;
      }
      if (piece == 0) {  // the stream goes stale once: both hold without a prediction
        ASSERT_TRUE(same_decision(mixed.hold_without_prediction(Reason::kStale),
                                  reference.hold_without_prediction(Reason::kStale)));
      }
    }
  EXPECT_GT(executes, 500u);  // of 3 x 820 frames: both branches and the debounce run
  EXPECT_GT(debouncing, 20u);

  // The policy's context, dt included, is the same across the boundaries.
  RecordingPolicy seen_by_step, seen_by_batch;
  auto by_step = engine_with(seen_by_step);
  auto by_batch = engine_with(seen_by_batch);
  std::vector<confgate::sdk::Observation> in;
  for (int i = 0; i < 600; ++i) in.push_back(frame_at(i));
  for (const auto& o : in) by_step.step(o);
  std::vector<Decision> out(in.size());
  for (std::size_t start = 0; start < in.size(); start += 97) {
    const std::size_t count = std::min<std::size_t>(97, in.size() - start);
    by_batch.step_batch(std::span(in).subspan(start, count), std::span(out).subspan(start, count));
  }
  ASSERT_EQ(seen_by_batch.seen.size(), seen_by_step.seen.size());
  for (std::size_t k = 0; k < seen_by_step.seen.size(); ++k) {
    const auto& a = seen_by_step.seen[k];
    const auto& b = seen_by_batch.seen[k];
    SCOPED_TRACE("call " + std::to_string(k));
    ASSERT_EQ(a.frame, b.frame);
    ASSERT_TRUE(a.dt == b.dt || (std::isnan(a.dt) && std::isnan(b.dt)));
    ASSERT_EQ(a.hold_count, b.hold_count);
    ASSERT_EQ(a.has_previous, b.has_previous);
    ASSERT_TRUE(a.previous == b.previous || (std::isnan(a.previous) && std::isnan(b.previous)));
    ASSERT_EQ(a.values, b.values);
  }
  EXPECT_EQ(seen_by_step.seen.size(), 599u);  // every frame but the rejected NaN
}
}  // namespace
