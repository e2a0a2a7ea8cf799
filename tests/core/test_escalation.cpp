// The escalation rule on hand-worked timelines.
#include "confgate/core/escalation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {
using namespace confgate::core;

GateOutput output(Action action, Reason reason, double command, std::uint32_t hold_count = 0) {
  GateOutput o;
  o.decision.action = action;
  o.decision.reason = reason;
  o.decision.command = command;
  o.decision.has_command = true;
  o.decision.hold_count = hold_count;
  o.new_sample = true;
  return o;
}
GateOutput execute(double command) { return output(Action::kExecute, Reason::kExecuted, command); }
GateOutput hold(double command, std::uint32_t h) { return output(Action::kHold, Reason::kProxyFailed, command, h); }

TEST(Escalator, AHoldPeriodLongerThanAfterSBecomesSafeAndNeedsResumeFramesToEnd) {
  Escalator e({1.0, true, 3});
  GateOutput o = execute(10);
  e.apply(o, 0.0);
  EXPECT_EQ(o.decision.action, Action::kExecute);
  // HOLDs from t = 0.1: not yet at 1.0 s, still at exactly 1.0 s later (the rule is "longer than").
  o = hold(11, 1);
  e.apply(o, 0.1);
  EXPECT_EQ(o.decision.action, Action::kHold);
  o = hold(12, 2);
  e.apply(o, 1.1);
  EXPECT_EQ(o.decision.action, Action::kHold);
  EXPECT_FALSE(e.safe());
  o = hold(13, 3);
  e.apply(o, 1.2);
  EXPECT_EQ(o.decision.action, Action::kSafe);
  EXPECT_EQ(o.decision.reason, Reason::kEscalated);
  // The heading frozen at entry: the last one published before SAFE.
  EXPECT_DOUBLE_EQ(o.decision.command, 12.0);
  EXPECT_EQ(e.escalations(), 1u);
  // Two EXECUTEs are not enough (resume_frames 3): SAFE, RECOVERING.
  for (int i = 0; i < 2; ++i) {
    o = execute(20 + i);
    e.apply(o, 1.3 + 0.1 * i);
    EXPECT_EQ(o.decision.action, Action::kSafe);
    EXPECT_EQ(o.decision.reason, Reason::kRecovering);
    EXPECT_DOUBLE_EQ(o.decision.command, 12.0);
  }
  // A HOLD in between starts the count again.
  o = hold(21, 1);
  e.apply(o, 1.5);
  EXPECT_EQ(o.decision.reason, Reason::kEscalated);
  for (int i = 0; i < 2; ++i) {
    o = execute(30);
    e.apply(o, 1.6 + 0.1 * i);
    EXPECT_EQ(o.decision.action, Action::kSafe);
  }
  o = execute(31);
  e.apply(o, 1.8);
  EXPECT_EQ(o.decision.action, Action::kExecute);
  EXPECT_DOUBLE_EQ(o.decision.command, 31.0);
  EXPECT_FALSE(e.safe());
  EXPECT_EQ(e.recoveries(), 1u);
  ASSERT_EQ(e.escalation_times().size(), 1u);
  EXPECT_DOUBLE_EQ(e.escalation_times()[0], 1.2);
  EXPECT_DOUBLE_EQ(e.recovery_times()[0], 1.8);
}

TEST(Escalator, AStalePeriodCountsFromTheLastSample) {
  Escalator e({1.0, true, 1});
  GateOutput o = execute(5);
  e.apply(o, 10.0);
  // The first STALE hold is published 0.5 s after the last sample; its
  // condition began at that sample, so SAFE comes 1.0 s after it, not 1.5 s.
  GateOutput stale = output(Action::kHold, Reason::kStale, 5, 1);
  stale.condition_since = 10.0;
  e.apply(stale, 10.6);
  EXPECT_EQ(stale.decision.action, Action::kHold);
  stale.decision.hold_count = 2;
  e.apply(stale, 11.01);
  EXPECT_EQ(stale.decision.action, Action::kSafe);
  EXPECT_DOUBLE_EQ(stale.decision.command, 5.0);
}

TEST(Escalator, WarnOnlyCountsButPublishesNoSafe) {
  Escalator e({0.5, false, 1});
  GateOutput o = hold(1, 1);
  e.apply(o, 0.0);
  o = hold(1, 2);
  e.apply(o, 0.6);
  EXPECT_EQ(o.decision.action, Action::kHold);
  EXPECT_TRUE(e.escalated());
  EXPECT_FALSE(e.safe());
  EXPECT_EQ(e.escalations(), 1u);
  o = hold(1, 3);
  e.apply(o, 0.9);
  EXPECT_EQ(e.escalations(), 1u);  // once per period
  o = execute(2);
  e.apply(o, 1.0);
  EXPECT_FALSE(e.escalated());
}

TEST(Escalator, OffWithInfiniteAfterAndWithoutClock) {
  Escalator off({std::numeric_limits<double>::infinity(), true, 1});
  GateOutput o = hold(1, 1);
  off.apply(o, 0.0);
  o = hold(1, 2);
  off.apply(o, 1e9);
  EXPECT_EQ(o.decision.action, Action::kHold);
  Escalator no_clock({1.0, true, 1});  // replay without stamps: NaN times never escalate
  o = hold(1, 1);
  no_clock.apply(o, std::numeric_limits<double>::quiet_NaN());
  no_clock.apply(o, std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(no_clock.safe());
}

TEST(Escalator, TimeoutHoldRepeatsTheLastPublishedCommandAsOneUnit) {
  Escalator e({1.0, true, 1});
  EXPECT_FALSE(e.timeout_hold(0.0));  // nothing published: nothing to repeat
  GateOutput o = hold(42, 4);
  o.sequence = 17;
  e.apply(o, 0.0);
  auto t = e.timeout_hold(0.05);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->decision.action, Action::kHold);
  EXPECT_EQ(t->decision.reason, Reason::kPluginTimeout);
  EXPECT_DOUBLE_EQ(t->decision.command, 42.0);
  EXPECT_EQ(t->decision.hold_count, 5u);
  EXPECT_EQ(t->sequence, 17u);
  EXPECT_FALSE(t->new_sample);
  EXPECT_TRUE(std::isnan(t->prediction));
  // A hang that outlasts after_s escalates through apply() like any HOLD.
  e.apply(*t, 0.2);
  auto later = e.timeout_hold(0.05);
  e.apply(*later, 1.3);
  EXPECT_EQ(later->decision.action, Action::kSafe);
  EXPECT_EQ(e.last_published()->decision.action, Action::kSafe);
}

}  // namespace
