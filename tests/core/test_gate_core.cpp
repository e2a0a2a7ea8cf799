// GateCore on hand-worked cases: what one stream's gate publishes for each
// sample and idle tick, without any transport.
#include "confgate/core/gate_core.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "confgate/core/gate_builder.hpp"
#include "confgate/core/gate_config.hpp"
#include "confgate/presets/paper_gate.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::presets;
using ::testing::HasSubstr;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

GateConfig area_gate_with(const char* policy) {
  GateConfig c = paper_gate();
  select_gate_variant(c, GateVariant::kArea);
  select_hold_policy(c, policy);
  return c;
}

GateCore core_of(const GateConfig& config, GateCoreOptions options = {},
                 PluginPtr<confgate::sdk::HeadingPredictor> predictor = nullptr) {
  return GateCore(build_engine(confgate::test::builtin_loader(), config), std::move(predictor), options);
}

Sample sample(std::uint64_t sequence, double prediction, double area = 0.1, double stamp = 100.0) {
  Sample s;
  s.sequence = sequence;
  s.stamp = stamp;
  s.cx = 0.5;
  s.cy = 0.5;
  s.area = area;
  s.aspect_ratio = 1.0;
  s.prediction = prediction;
  return s;
}

TEST(GateCore, ExecutesHoldsAndRejectsByHand) {
  GateCoreOptions o;
  o.stale_timeout_s = 0.5;
  GateCore core = core_of(area_gate_with(kBlendHoldClass), o);
  // tau_area = 0.025583 (the paper's default)
  GateOutput a = core.on_sample(sample(1, 10.0), {0.0, 100.0});
  EXPECT_EQ(a.decision.action, Action::kExecute);
  EXPECT_EQ(a.decision.reason, Reason::kExecuted);
  EXPECT_DOUBLE_EQ(a.decision.command, 10.0);
  EXPECT_TRUE(a.judged);
  EXPECT_TRUE(a.new_sample);
  // Small box: HOLD, blend 10 + 0.1 * (30 - 10) = 12.
  GateOutput b = core.on_sample(sample(2, 30.0, 0.01), {0.033, 100.033});
  EXPECT_EQ(b.decision.action, Action::kHold);
  EXPECT_EQ(b.decision.reason, Reason::kProxyFailed);
  EXPECT_EQ(b.decision.failed_mask, 1u);
  EXPECT_DOUBLE_EQ(b.decision.command, 12.0);
  // Repeated sequence number: rejected, the last command repeated, never judged.
  GateOutput c = core.on_sample(sample(2, 50.0), {0.066, 100.066});
  EXPECT_EQ(c.decision.action, Action::kHold);
  EXPECT_EQ(c.decision.reason, Reason::kRejectedInput);
  EXPECT_EQ(c.rejection.reason, SampleRejection::kSequenceOrder);
  EXPECT_DOUBLE_EQ(c.decision.command, 12.0);
  EXPECT_EQ(c.decision.hold_count, 2u);
  EXPECT_EQ(c.decision.failed_mask, 0u);  // failed_mask names proxies only
  EXPECT_FALSE(c.judged);
  EXPECT_FALSE(c.new_sample);
  EXPECT_EQ(c.sequence, 2u);  // the last accepted one
  EXPECT_THAT(core.last_error(), HasSubstr("sequence_number: 2 does not increase (the previous one was 2)"));
  // A huge prediction is not a heading: rejected, not wrapped.
  GateOutput d = core.on_sample(sample(3, 1e308), {0.1, 100.1});
  EXPECT_EQ(d.rejection.reason, SampleRejection::kPredictionRange);
  EXPECT_DOUBLE_EQ(d.decision.command, 12.0);
  // -360 is within the limit: wrapped to 0 before anything uses it.
  GateOutput e = core.on_sample(sample(4, -360.0), {0.13, 100.13});
  EXPECT_EQ(e.decision.action, Action::kExecute);
  EXPECT_DOUBLE_EQ(e.decision.command, 0.0);
  EXPECT_DOUBLE_EQ(e.prediction, 0.0);
  EXPECT_EQ(core.counters().rejected, 2u);
  EXPECT_EQ(core.counters().rejected_by[static_cast<std::size_t>(SampleRejection::kSequenceOrder)], 1u);
  EXPECT_EQ(core.counters().rejected_by[static_cast<std::size_t>(SampleRejection::kPredictionRange)], 1u);
  EXPECT_EQ(core.counters().skipped_sequences, 0u);  // 3 was rejected, so heard: 2 -> 4 skips nothing
}

TEST(GateCore, EveryContentRejectionHasItsReasonAndField) {
  GateCore core = core_of(area_gate_with(kFreezeHoldClass));
  struct Case {
    Sample s;
    SampleRejection reason;
    SampleField field;
  };
  Sample nan_cx = sample(1, 10), big_area = sample(1, 10), flat = sample(1, 10), far = sample(1, 10),
         future = sample(1, 10), score = sample(1, 10), inf_truth = sample(1, 10);
  nan_cx.cx = kNaN;
  big_area.area = 1.5;
  flat.aspect_ratio = 0.0;
  far.cy = -0.7;
  future.stamp = 100.0 + 0.6;  // max_clock_skew_s = 0.5
  score.score = 1.5;
  inf_truth.ground_truth = std::numeric_limits<double>::infinity();
  const Case cases[] = {{nan_cx, SampleRejection::kNonFinite, SampleField::kCx},
                        {big_area, SampleRejection::kArea, SampleField::kArea},
                        {flat, SampleRejection::kAspectRatio, SampleField::kAspectRatio},
                        {far, SampleRejection::kCentre, SampleField::kCy},
                        {future, SampleRejection::kStampFuture, SampleField::kStamp},
                        {score, SampleRejection::kScoreRange, SampleField::kScore},
                        {inf_truth, SampleRejection::kNonFinite, SampleField::kGroundTruth}};
  for (const Case& c : cases) {
    const GateOutput out = core.on_sample(c.s, {0.0, 100.0});
    EXPECT_EQ(out.rejection.reason, c.reason) << sample_rejection_key(c.reason);
    EXPECT_EQ(out.rejection.field, c.field) << sample_rejection_key(c.reason);
    // Nothing valid yet: no heading to apply.
    EXPECT_EQ(out.decision.reason, Reason::kNoCommandYet);
    EXPECT_FALSE(out.decision.has_command);
    EXPECT_TRUE(std::isnan(out.decision.command));
  }
  // No predictor and no prediction: a rejection of its own.
  const GateOutput none = core.on_sample(sample(1, kNaN), {0.0, 100.0});
  EXPECT_EQ(none.rejection.reason, SampleRejection::kNoPrediction);
  // The first valid one initialises the command (u_1 = p_1).
  const GateOutput first = core.on_sample(sample(1, 33.0), {0.0, 100.0});
  EXPECT_EQ(first.decision.action, Action::kExecute);
  EXPECT_DOUBLE_EQ(first.decision.command, 33.0);
}

TEST(GateCore, StaleAfterTheTimeoutThenARestartedSourceResumes) {
  GateCoreOptions o;
  o.stale_timeout_s = 0.5;
  GateCore core = core_of(area_gate_with(kBlendHoldClass), o);
  EXPECT_FALSE(core.on_idle({5.0, 100.0}));  // never seen a sample: nothing to hold
  core.on_sample(sample(40, 20.0), {10.0, 110.0});
  EXPECT_FALSE(core.on_idle({10.4, 110.4}));
  const auto stale = core.on_idle({10.6, 110.6});
  ASSERT_TRUE(stale);
  EXPECT_EQ(stale->decision.action, Action::kHold);
  EXPECT_EQ(stale->decision.reason, Reason::kStale);
  EXPECT_DOUBLE_EQ(stale->decision.command, 20.0);  // frozen: no new prediction to blend towards
  EXPECT_EQ(stale->decision.hold_count, 1u);
  EXPECT_DOUBLE_EQ(stale->condition_since, 10.0);
  EXPECT_EQ(stale->sequence, 40u);
  EXPECT_TRUE(core.marked_stale());
  EXPECT_EQ(core.on_idle({10.8, 110.8})->decision.hold_count, 2u);
  // The camera restarted: it counts from 1 again, with an earlier stamp.
  const GateOutput back = core.on_sample(sample(1, 25.0, 0.1, 50.0), {11.0, 111.0});
  EXPECT_TRUE(back.rejection.ok());
  EXPECT_EQ(back.decision.action, Action::kExecute);
  EXPECT_EQ(core.counters().source_restarts, 1u);
  EXPECT_FALSE(core.marked_stale());
  EXPECT_EQ(core.stale_events().size(), 1u);
  EXPECT_EQ(core.resume_events().size(), 1u);
  // A skipped sequence number is counted, not rejected.
  core.on_sample(sample(4, 25.0, 0.1, 50.1), {11.1, 111.1});
  EXPECT_EQ(core.counters().skipped_sequences, 2u);
  // Frames numbered before the first one heard: 1..39 at start; none when the
  // restart was heard from 1; 1..2 when the next restart is first heard at 3.
  EXPECT_EQ(core.counters().unheard_at_start, 39u);
  ASSERT_TRUE(core.on_idle({12.0, 112.0}));
  core.on_sample(sample(3, 25.0, 0.1, 60.0), {12.1, 112.1});
  EXPECT_EQ(core.counters().source_restarts, 2u);
  EXPECT_EQ(core.counters().unheard_at_start, 41u);
  EXPECT_EQ(core.counters().skipped_sequences, 2u);  // a restart is no gap
}

// A rejected frame was heard: frames before it are the unheard ones, at
// the start and after a restart alike.
TEST(GateCore, ARejectedFirstFrameIsHeardNotUnheard) {
  GateCoreOptions o;
  o.stale_timeout_s = 0.5;
  GateCore core = core_of(area_gate_with(kBlendHoldClass), o);
  EXPECT_FALSE(core.on_sample(sample(9, kNaN), {0.0, 100.0}).rejection.ok());  // no predictor: rejected
  core.on_sample(sample(10, 20.0), {0.033, 100.033});
  EXPECT_EQ(core.counters().first_sequence, 10u);
  EXPECT_EQ(core.counters().unheard_at_start, 8u);  // 1..8; 9 was heard
  // Stale, then the source restarts: 4 rejected, then 3 (late) and 5 accepted.
  ASSERT_TRUE(core.on_idle({1.0, 101.0}));
  EXPECT_FALSE(core.on_sample(sample(4, 20.0, kNaN, 50.0), {1.1, 101.1}).rejection.ok());
  EXPECT_TRUE(core.on_sample(sample(3, 21.0, 0.1, 50.1), {1.2, 101.2}).rejection.ok());
  EXPECT_EQ(core.counters().source_restarts, 1u);
  EXPECT_EQ(core.counters().unheard_at_start, 8u + 2u);  // and 1, 2 of the restarted source
  core.on_sample(sample(5, 22.0, 0.1, 50.2), {1.3, 101.3});
  EXPECT_EQ(core.counters().skipped_sequences, 0u);  // 4 was heard (rejected) before 3 arrived
  // Stale without a restart: the frames the outage lost are skipped ones.
  ASSERT_TRUE(core.on_idle({2.0, 102.0}));
  core.on_sample(sample(9, 22.0, 0.1, 50.3), {2.1, 102.1});
  EXPECT_EQ(core.counters().source_restarts, 1u);
  EXPECT_EQ(core.counters().skipped_sequences, 3u);  // 6, 7, 8
  // received + skipped + unheard = every number up to the last one heard:
  // 6 + 3 + 10 = 19, that is 1..10 and then 1..9 of the restarted source.
  EXPECT_EQ(core.counters().received + core.counters().skipped_sequences + core.counters().unheard_at_start, 10u + 9u);
  // A new stream: the lowest number heard counts, even when it came later.
  core.reset();
  EXPECT_FALSE(core.on_sample(sample(7, 20.0, kNaN), {3.0, 103.0}).rejection.ok());
  EXPECT_FALSE(core.on_sample(sample(6, kNaN), {3.01, 103.01}).rejection.ok());
  core.on_sample(sample(8, 20.0), {3.1, 103.1});
  EXPECT_EQ(core.counters().unheard_at_start, 5u);  // 1..5
  EXPECT_EQ(core.counters().skipped_sequences, 0u);
  // More rejections in a row than the gate keeps numbers of (16): the rest
  // are counted inside the next gap. 9..28 rejected, 29 accepted: no gap;
  // then 30..49 rejected and 60 accepted: 50..59 skipped.
  for (std::uint64_t n = 9; n <= 28; ++n) core.on_sample(sample(n, 20.0, kNaN), {4.0, 104.0});
  core.on_sample(sample(29, 20.0), {4.1, 104.1});
  EXPECT_EQ(core.counters().skipped_sequences, 0u);
  for (std::uint64_t n = 30; n <= 49; ++n) core.on_sample(sample(n, 20.0, kNaN), {4.2, 104.2});
  core.on_sample(sample(60, 20.0), {4.3, 104.3});
  EXPECT_EQ(core.counters().skipped_sequences, 10u);
  EXPECT_EQ(core.counters().rejected, 2u + 40u);
}

// Issue 9, finding 4: reasons travelled as strings in failed_proxy, so a
// proxy named "stale" failing looked like a stale stream.
TEST(GateCore, AProxyNamedStaleIsNotAStaleStream) {
  GateConfig c = area_gate_with(kFreezeHoldClass);
  c.proxies[0].id = "stale";
  GateCoreOptions o;
  o.stale_timeout_s = 0.5;
  GateCore core = core_of(c, o);
  core.on_sample(sample(1, 10.0), {0.0, 100.0});
  const GateOutput failed = core.on_sample(sample(2, 10.0, 0.001), {0.03, 100.03});
  EXPECT_EQ(failed.decision.reason, Reason::kProxyFailed);
  EXPECT_EQ(failed.decision.failed_mask, 1u);
  EXPECT_EQ(core.engine().proxy(0).id, "stale");
  const auto stale = core.on_idle({1.0, 101.0});
  ASSERT_TRUE(stale);
  EXPECT_EQ(stale->decision.reason, Reason::kStale);
  EXPECT_EQ(stale->decision.failed_mask, 0u);  // no proxy is named for a stale hold
}

// A predictor under test control: returns `next` (and `sigma`), or throws;
// remembers what it was given.
class ScriptedPredictor final : public confgate::sdk::HeadingPredictor {
 public:
  void configure(const confgate::sdk::ParameterSet&) override {}
  void reset() noexcept override { ++resets; }
  confgate::sdk::HeadingEstimate predict(const confgate::sdk::PredictionContext& frame) override {
    if (throws) throw std::runtime_error("scripted failure");
    last = frame;
    return {next, sigma};
  }
  double next = 0.0, sigma = kNaN;
  bool throws = false;
  int resets = 0;
  confgate::sdk::PredictionContext last;
};

confgate::sdk::PredictionContext box_context() {
  confgate::sdk::PredictionContext c;
  c.box = {0.5, 0.5, 0.1, 1.0};
  return c;
}

// The evaluation and the closed loop call the predictor through
// guarded_predict without asking why it failed: a throw is NaN, not a crash.
TEST(GateCore, GuardedPredictTurnsAThrowIntoNaNWithOrWithoutAMessage) {
  ScriptedPredictor predictor;
  predictor.throws = true;
  EXPECT_TRUE(std::isnan(guarded_predict(predictor, box_context(), nullptr).heading));
  std::string why;
  EXPECT_TRUE(std::isnan(guarded_predict(predictor, box_context(), &why).heading));
  EXPECT_EQ(why, "predictor threw: scripted failure");
  predictor.throws = false;
  predictor.next = 12.5;
  EXPECT_EQ(guarded_predict(predictor, box_context(), nullptr).heading, 12.5);
}

TEST(GateCore, PredictorFaultsHoldWithTheirOwnReason) {
  ScriptedPredictor predictor;
  // Non-owning: the deleter has no library, so it leaves the object alone.
  PluginPtr<confgate::sdk::HeadingPredictor> handle(&predictor);
  GateCore core = core_of(area_gate_with(kFreezeHoldClass), {}, std::move(handle));
  predictor.next = 15.0;
  EXPECT_DOUBLE_EQ(core.on_sample(sample(1, kNaN), {0.0, 100.0}).decision.command, 15.0);
  for (const double bad : {kInf, 1e308}) {
    predictor.next = bad;
    const GateOutput out = core.on_sample(sample(2 + (bad != kInf), kNaN), {0.1, 100.1});
    EXPECT_EQ(out.decision.reason, Reason::kPluginFault);
    EXPECT_EQ(out.decision.fault, PluginFault::kPredictorFailed);
    EXPECT_DOUBLE_EQ(out.decision.command, 15.0);
    EXPECT_TRUE(out.new_sample);  // the sample itself was fine
    EXPECT_FALSE(out.judged);
  }
  predictor.next = 16.0;
  predictor.sigma = -1.0;  // a negative spread is no spread: a fault too
  EXPECT_EQ(core.on_sample(sample(4, kNaN), {0.15, 100.15}).decision.reason, Reason::kPluginFault);
  predictor.sigma = kNaN;
  predictor.throws = true;
  EXPECT_EQ(core.on_sample(sample(9, kNaN), {0.2, 100.2}).decision.reason, Reason::kPluginFault);
  EXPECT_THAT(core.last_error(), HasSubstr("predictor threw: scripted failure"));
  EXPECT_EQ(core.counters().predictor_faults, 4u);
  // A prediction the detection carries is used as is; the predictor is not asked.
  EXPECT_DOUBLE_EQ(core.on_sample(sample(10, -20.0), {0.3, 100.3}).decision.command, -20.0);
}

// NaN is the predictor's "cannot know" (a standing vehicle): a HOLD of its
// own, repeating the last command, and no fault.
TEST(GateCore, APredictorThatCannotKnowHoldsWithNoHeading) {
  ScriptedPredictor predictor;
  PluginPtr<confgate::sdk::HeadingPredictor> handle(&predictor);
  GateCore core = core_of(area_gate_with(kFreezeHoldClass), {}, std::move(handle));
  predictor.next = kNaN;
  GateOutput out = core.on_sample(sample(1, kNaN), {0.0, 100.0});
  EXPECT_EQ(out.decision.reason, Reason::kNoCommandYet);  // nothing to repeat yet
  EXPECT_FALSE(out.decision.has_command);
  predictor.next = 30.0;
  EXPECT_EQ(core.on_sample(sample(2, kNaN), {0.1, 100.1}).decision.action, Action::kExecute);
  predictor.next = kNaN;
  out = core.on_sample(sample(3, kNaN), {0.2, 100.2});
  EXPECT_EQ(out.decision.action, Action::kHold);
  EXPECT_EQ(out.decision.reason, Reason::kNoHeading);
  EXPECT_DOUBLE_EQ(out.decision.command, 30.0);
  EXPECT_EQ(core.counters().predictor_faults, 0u);
  // A fresh frame: perception is alive, so it keeps the UGV's deadline (as NO_DETECTION does).
  EXPECT_TRUE(built_on_fresh_perception(out.decision.action, out.decision.reason));
}

// The predictor sees the frame's oriented box, its integer stamp and the
// seconds since the stream's previous accepted frame; a new stream resets it.
TEST(GateCore, ThePredictorGetsTheFramesContextAndIsResetWithTheStream) {
  ScriptedPredictor predictor;
  PluginPtr<confgate::sdk::HeadingPredictor> handle(&predictor);
  GateCore core = core_of(area_gate_with(kFreezeHoldClass), {}, std::move(handle));
  predictor.next = 10.0;
  predictor.sigma = 2.5;
  Sample s = sample(1, kNaN, 0.1, 100.0);
  s.stamp_ns = 100'000'000'000;
  s.box_angle = -30.0;
  s.box_elongation = 2.0;
  (void)core.on_sample(s, {0.0, 100.0});
  EXPECT_TRUE(std::isnan(predictor.last.dt));  // the first frame
  EXPECT_EQ(predictor.last.box_angle, -30.0);
  EXPECT_EQ(predictor.last.box_elongation, 2.0);
  EXPECT_EQ(predictor.last.stamp_ns, 100'000'000'000);
  s = sample(2, kNaN, 0.1, 100.04);
  s.stamp_ns = 100'040'000'001;
  (void)core.on_sample(s, {0.04, 100.04});
  EXPECT_DOUBLE_EQ(predictor.last.dt, 0.040000001);  // from the integers, not the doubles
  EXPECT_TRUE(std::isnan(predictor.last.box_angle));
  const int resets = predictor.resets;
  core.reset();
  EXPECT_EQ(predictor.resets, resets + 1);
}

}  // namespace

namespace {
// A detector frame without the tracked object: the last command held with
// its own reason; only the stamp and the sequence are checked.
TEST(GateCore, AFrameWithoutTheObjectHoldsWithNoDetection) {
  GateCoreOptions o;
  o.stale_timeout_s = 0.5;
  GateCore core = core_of(area_gate_with(kFreezeHoldClass), o);
  GateOutput first = core.on_no_detection(1, 100.0, {0.0, 100.0});
  EXPECT_EQ(first.decision.action, Action::kHold);
  EXPECT_EQ(first.decision.reason, Reason::kNoCommandYet);  // nothing to hold yet
  EXPECT_FALSE(first.decision.has_command);
  EXPECT_EQ(core.on_sample(sample(2, 20.0), {0.033, 100.033}).decision.action, Action::kExecute);
  GateOutput held = core.on_no_detection(3, 100.066, {0.066, 100.066});
  EXPECT_EQ(held.decision.action, Action::kHold);
  EXPECT_EQ(held.decision.reason, Reason::kNoDetection);
  EXPECT_DOUBLE_EQ(held.decision.command, 20.0);
  EXPECT_EQ(held.decision.hold_count, 1u);
  EXPECT_FALSE(held.judged);
  EXPECT_TRUE(held.new_sample);
  EXPECT_EQ(held.sequence, 3u);
  EXPECT_TRUE(built_on_fresh_perception(held.decision.action, held.decision.reason));
  // The stream stays alive on empty frames.
  EXPECT_FALSE(core.on_idle({0.4, 100.4}).has_value());
  // A repeated sequence number or a stamp from the future is still a rejection.
  EXPECT_EQ(core.on_no_detection(3, 100.1, {0.1, 100.1}).decision.reason, Reason::kRejectedInput);
  EXPECT_EQ(core.on_no_detection(4, 200.0, {0.13, 100.13}).rejection.reason, SampleRejection::kStampFuture);
  EXPECT_EQ(core.counters().no_detection, 2u);
  EXPECT_EQ(core.counters().rejected, 2u);
}
}  // namespace

namespace {
// Stamps are echoed as the integers they came as: a sample's own answer
// carries its stamp; a rejected, stale or timed-out hold (which carries the
// last accepted sequence number) carries that sample's stamp; before any
// accepted sample, none. 2^31 - 1 s + 999,999,999 ns is the last stamp ROS 2
// can send; as a double of seconds it would read back 128 ns off.
TEST(GateCore, StampsAreEchoedBitForBit) {
  GateCoreOptions o;
  o.stale_timeout_s = 0.5;
  GateCore core = core_of(area_gate_with(kBlendHoldClass), o);
  Sample bad = sample(1, 10.0);
  bad.cx = kNaN;
  bad.stamp_ns = 5;
  EXPECT_EQ(core.on_sample(bad, {0.0, kNaN}).stamp_ns, kNoStamp);  // nothing accepted yet
  const std::int64_t last = stamp_from_ros(2147483647, 999999999);
  EXPECT_EQ(last, 2147483647999999999);
  Sample a = sample(2, 10.0);
  a.stamp_ns = last - 1;
  EXPECT_EQ(core.on_sample(a, {0.0, kNaN}).stamp_ns, last - 1);
  Sample b = sample(3, 11.0);
  b.stamp_ns = last;
  const GateOutput answer = core.on_sample(b, {0.03, kNaN});
  EXPECT_EQ(answer.stamp_ns, last);
  EXPECT_EQ(answer.sequence, 3u);
  Sample rejected = sample(4, 12.0);
  rejected.area = -1.0;
  rejected.stamp_ns = 77;
  const GateOutput held = core.on_sample(rejected, {0.06, kNaN});
  EXPECT_EQ(held.decision.reason, Reason::kRejectedInput);
  EXPECT_EQ(held.sequence, 3u);
  EXPECT_EQ(held.stamp_ns, last);  // the last accepted sample's, like its sequence
  const std::optional<GateOutput> stale = core.on_idle({1.0, kNaN});
  ASSERT_TRUE(stale.has_value());
  EXPECT_EQ(stale->decision.reason, Reason::kStale);
  EXPECT_EQ(stale->stamp_ns, last);
  const GateOutput absent = core.on_no_detection(5, kNaN, {1.1, kNaN}, -1);
  EXPECT_EQ(absent.decision.reason, Reason::kNoDetection);
  EXPECT_EQ(absent.stamp_ns, -1);  // before the epoch: still exact
}
}  // namespace

namespace {
// A forged 2^64-1 between real frames: rejected as a jump, counted, and the
// stream's order is unmoved, so the real frames after it are accepted and no
// counter wraps (it took 127 real frames and 1.8e19 "skipped" before).
TEST(GateCore, AnImplausibleSequenceJumpIsRejectedWithoutMovingTheStream) {
  GateCoreOptions o;
  o.limits.max_sequence_jump = 1000;
  GateCore core = core_of(area_gate_with(kBlendHoldClass), o);
  EXPECT_EQ(core.on_sample(sample(1, 10.0), {0.0, kNaN}).decision.action, Action::kExecute);
  const GateOutput forged = core.on_sample(sample(UINT64_MAX, 170.0), {0.01, kNaN});
  EXPECT_EQ(forged.decision.reason, Reason::kRejectedInput);
  EXPECT_EQ(forged.rejection.reason, SampleRejection::kSequenceJump);
  EXPECT_EQ(forged.sequence, 1u);
  EXPECT_THAT(core.last_error(), HasSubstr("18446744073709551615 is more than 1000 ahead of the previous one (1)"));
  const GateOutput next = core.on_sample(sample(2, 11.0), {0.03, kNaN});
  EXPECT_EQ(next.decision.action, Action::kExecute);
  EXPECT_EQ(next.sequence, 2u);
  // 1001 ahead is a jump, 1000 ahead a gap of 999 skipped frames.
  EXPECT_EQ(core.on_sample(sample(1003, 12.0), {0.06, kNaN}).rejection.reason, SampleRejection::kSequenceJump);
  EXPECT_EQ(core.on_sample(sample(1002, 12.0), {0.09, kNaN}).decision.action, Action::kExecute);
  EXPECT_EQ(core.counters().skipped_sequences, 999u);
  EXPECT_EQ(core.counters().rejected_by[static_cast<std::size_t>(SampleRejection::kSequenceJump)], 2u);
  EXPECT_EQ(core.counters().rejected, 2u);
}

// Good frames, rejections (order, range, non-finite), unknown headings and
// frames with nothing to predict from.
std::vector<Sample> mixed_stream() {
  std::vector<Sample> stream;
  std::uint64_t seq = 1;
  for (int i = 0; i < 700; ++i) {
    Sample s = sample(seq, std::fmod(37.0 * i, 360.0) - 180.0, i % 7 == 3 ? 0.01 : 0.1, 100.0 + i / 30.0);
    if (i % 53 == 5) s.sequence = seq - 1;  // going back: rejected
    if (i % 61 == 7) s.area = 2.0;          // out of range: rejected
    if (i % 67 == 9) s.cx = kInf;           // non-finite: rejected
    if (i % 71 == 11) {                     // the predictor could not know
      s.prediction = kNaN;
      s.heading_unknown = true;
    }
    if (i % 73 == 13) s.prediction = kNaN;  // nothing to predict from (no predictor)
    stream.push_back(s);
    if (s.sequence == seq) ++seq;
  }
  return stream;
}

// on_samples is on_sample frame after frame: the same outputs, verdicts,
// counters and last error, over a stream mixing good frames, rejections
// (order, range, non-finite), unknown headings and frames with nothing to
// predict from, cut into calls of every length.
TEST(GateCore, OnSamplesIsOnSampleFrameAfterFrame) {
  const std::vector<Sample> stream = mixed_stream();
  GateConfig config = paper_gate();
  config.debounce_frames = 2;
  for (std::size_t call : {std::size_t{1}, std::size_t{5}, std::size_t{256}, std::size_t{300}, stream.size()}) {
    GateCore one = core_of(config), many = core_of(config);
    const std::size_t proxies = one.engine().proxy_count();
    std::vector<GateOutput> expected;
    std::vector<confgate::sdk::ProxyVerdict> expected_verdicts(stream.size() * proxies);
    std::vector<std::string> expected_errors;
    for (std::size_t i = 0; i < stream.size(); ++i) {
      expected.push_back(one.on_sample(stream[i], {stream[i].stamp, kNaN}));
      if (expected.back().judged)
        std::copy(one.engine().verdicts().begin(), one.engine().verdicts().end(),
                  expected_verdicts.begin() + static_cast<std::ptrdiff_t>(i * proxies));
      expected_errors.push_back(one.last_error());
    }
    std::vector<GateClock> clocks;
    for (const auto& s : stream) clocks.push_back({s.stamp, kNaN});
    std::vector<GateOutput> got(stream.size());
    std::vector<confgate::sdk::ProxyVerdict> verdicts(stream.size() * proxies);
    std::size_t at = 0, rejections = 0;
    while (at < stream.size()) {
      const std::size_t n = std::min(call, stream.size() - at);
      const std::size_t handled =
          many.on_samples(std::span(stream).subspan(at, n), std::span(clocks).subspan(at, n),
                          std::span(got).subspan(at, n), std::span(verdicts).subspan(at * proxies, n * proxies));
      ASSERT_GE(handled, 1u);
      ASSERT_LE(handled, n);
      if (handled < n || !got[at + handled - 1].rejection.ok()) {
        // It stopped after a rejection: the message is that frame's.
        EXPECT_FALSE(got[at + handled - 1].rejection.ok());
        EXPECT_EQ(many.last_error(), expected_errors[at + handled - 1]);
        ++rejections;
      }
      at += handled;
    }
    EXPECT_GT(rejections, 20u);
    for (std::size_t i = 0; i < stream.size(); ++i) {
      SCOPED_TRACE("frame " + std::to_string(i) + ", calls of " + std::to_string(call));
      EXPECT_EQ(got[i].decision.action, expected[i].decision.action);
      EXPECT_EQ(got[i].decision.reason, expected[i].decision.reason);
      EXPECT_EQ(got[i].decision.hold_count, expected[i].decision.hold_count);
      EXPECT_EQ(got[i].decision.has_command, expected[i].decision.has_command);
      if (expected[i].decision.has_command) {
        EXPECT_EQ(got[i].decision.command, expected[i].decision.command);
      }
      EXPECT_EQ(got[i].decision.failed_mask, expected[i].decision.failed_mask);
      EXPECT_EQ(got[i].judged, expected[i].judged);
      EXPECT_EQ(got[i].new_sample, expected[i].new_sample);
      EXPECT_EQ(got[i].sequence, expected[i].sequence);
      EXPECT_EQ(got[i].stamp_ns, expected[i].stamp_ns);
      EXPECT_EQ(got[i].rejection.reason, expected[i].rejection.reason);
      EXPECT_TRUE(got[i].prediction == expected[i].prediction ||
                  (std::isnan(got[i].prediction) && std::isnan(expected[i].prediction)));
      if (expected[i].judged)
        for (std::size_t p = 0; p < proxies; ++p) {
          const auto& a = verdicts[i * proxies + p];
          const auto& b = expected_verdicts[i * proxies + p];
          EXPECT_EQ(a.ready, b.ready);
          EXPECT_EQ(a.pass, b.pass);
          EXPECT_TRUE(a.value == b.value || (std::isnan(a.value) && std::isnan(b.value)));
        }
    }
    EXPECT_EQ(many.counters().received, one.counters().received);
    EXPECT_EQ(many.counters().accepted, one.counters().accepted);
    EXPECT_EQ(many.counters().rejected, one.counters().rejected);
    EXPECT_EQ(many.counters().skipped_sequences, one.counters().skipped_sequences);
    EXPECT_EQ(many.last_error(), one.last_error());
  }
}

// on_judged_samples with each proxy judged once elsewhere, on the frames a
// gate without proxies judges, decides as on_sample does frame after frame
// with the gate's own proxies (the evaluation's judge-once path).
TEST(GateCore, OnJudgedSamplesWithVerdictsJudgedElsewhereIsOnSample) {
  const std::vector<Sample> stream = mixed_stream();
  GateConfig config = paper_gate();
  config.debounce_frames = 2;
  std::vector<GateClock> clocks;
  for (const auto& s : stream) clocks.push_back({s.stamp, kNaN});
  GateConfig bare = config;
  bare.proxies.clear();
  GateCore admission = core_of(bare);
  std::vector<GateOutput> admitted(stream.size());
  for (std::size_t at = 0; at < stream.size();)
    at += admission.on_samples(std::span(stream).subspan(at), std::span(clocks).subspan(at),
                               std::span(admitted).subspan(at));
  // Each proxy judges the admitted frames once, in order.
  std::vector<confgate::sdk::Observation> judged;
  std::vector<std::size_t> judged_at;
  for (std::size_t i = 0; i < stream.size(); ++i)
    if (admitted[i].judged) {
      confgate::sdk::Observation o;
      o.frame = static_cast<std::int64_t>(stream[i].sequence);
      o.cx = stream[i].cx;
      o.cy = stream[i].cy;
      o.area = stream[i].area;
      o.aspect_ratio = stream[i].aspect_ratio;
      o.theta_hat = stream[i].prediction;
      o.stamp = stream[i].stamp;
      judged.push_back(o);
      judged_at.push_back(i);
    }
  ASSERT_GT(judged.size(), 500u);
  ASSERT_LT(judged.size(), stream.size() - 30);
  std::vector<std::vector<confgate::sdk::ProxyVerdict>> columns(config.proxies.size());
  for (std::size_t p = 0; p < config.proxies.size(); ++p) {
    auto proxy = build_proxy(confgate::test::builtin_loader(), config.proxies[p]);
    std::vector<confgate::sdk::ProxyVerdict> verdicts(judged.size());
    DecisionEngine::judge_batch(*proxy, judged, verdicts);
    columns[p].assign(stream.size(), confgate::sdk::ProxyVerdict{});
    for (std::size_t k = 0; k < judged.size(); ++k) columns[p][judged_at[k]] = verdicts[k];
  }
  GateCore one = core_of(config);
  std::vector<GateOutput> expected;
  for (std::size_t i = 0; i < stream.size(); ++i) expected.push_back(one.on_sample(stream[i], clocks[i]));
  for (std::size_t call : {std::size_t{1}, std::size_t{7}, std::size_t{256}, stream.size()}) {
    GateCore many = core_of(config);
    std::vector<GateOutput> got(stream.size());
    for (std::size_t at = 0; at < stream.size();) {
      const std::size_t n = std::min(call, stream.size() - at);
      std::vector<const confgate::sdk::ProxyVerdict*> rows;
      for (const auto& c : columns) rows.push_back(c.data() + at);
      const std::size_t handled = many.on_judged_samples(
          std::span(stream).subspan(at, n), std::span(clocks).subspan(at, n), rows, std::span(got).subspan(at, n));
      ASSERT_GE(handled, 1u);
      at += handled;
    }
    for (std::size_t i = 0; i < stream.size(); ++i) {
      SCOPED_TRACE("frame " + std::to_string(i) + ", calls of " + std::to_string(call));
      EXPECT_EQ(got[i].decision.action, expected[i].decision.action);
      EXPECT_EQ(got[i].decision.reason, expected[i].decision.reason);
      EXPECT_EQ(got[i].decision.hold_count, expected[i].decision.hold_count);
      EXPECT_EQ(got[i].decision.failed_mask, expected[i].decision.failed_mask);
      EXPECT_EQ(got[i].decision.has_command, expected[i].decision.has_command);
      if (expected[i].decision.has_command) {
        EXPECT_EQ(got[i].decision.command, expected[i].decision.command);
      }
      EXPECT_EQ(got[i].judged, expected[i].judged);
      EXPECT_EQ(got[i].rejection.reason, expected[i].rejection.reason);
    }
    EXPECT_EQ(many.counters().accepted, one.counters().accepted);
    EXPECT_EQ(many.counters().rejected, one.counters().rejected);
  }
  // Without its columns a proxy fails every frame: nothing executes.
  GateCore blind = core_of(config);
  std::vector<GateOutput> got(stream.size());
  for (std::size_t at = 0; at < stream.size();)
    at += blind.on_judged_samples(std::span(stream).subspan(at), std::span(clocks).subspan(at), {},
                                  std::span(got).subspan(at));
  for (const auto& o : got) EXPECT_NE(o.decision.action, Action::kExecute);
}
}  // namespace
