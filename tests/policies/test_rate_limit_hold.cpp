#include <gtest/gtest.h>

#include <limits>

#include "confgate/core/loader.hpp"
#include "test_support.hpp"

namespace {
using confgate::sdk::HoldPolicy;
using confgate::test::execute_context;
using confgate::test::hold_context;
using confgate::test::with_dt;

confgate::core::PluginPtr<HoldPolicy> make(confgate::core::ParameterInputs p = {}) {
  return confgate::test::builtin_loader().create<HoldPolicy>("confgate/RateLimitHold", p);
}

TEST(RateLimitHold, LimitsExecutedCommandsToTheRateTimesDt) {
  auto policy = make();  // 90 deg/s; dt 0.1 s: at most 9 deg per frame
  EXPECT_DOUBLE_EQ(policy->issue(with_dt(execute_context(0.0, 20.0), 0.1)), 9.0);
  EXPECT_DOUBLE_EQ(policy->issue(with_dt(execute_context(9.0, 12.0), 0.1)), 12.0);  // within the limit
  EXPECT_DOUBLE_EQ(policy->issue(with_dt(execute_context(0.0, -20.0), 0.1)), -9.0);
  // 175 -> -175 is +10 across the seam: +9 gives 184 = -176.
  EXPECT_DOUBLE_EQ(policy->issue(with_dt(execute_context(175.0, -175.0), 0.1)), -176.0);
}

TEST(RateLimitHold, FreezesOrBlendsWhileHolding) {
  auto freeze = make();
  EXPECT_DOUBLE_EQ(freeze->issue(with_dt(hold_context(5.0, 30.0, 1), 0.1)), 5.0);
  auto blend = make({{"hold", {"blend", "test"}},
                     {"alpha", {"0.5", "test"}},
                     {"rho", {"0.25", "test"}},
                     {"max_hold", {"2", "test"}}});
  EXPECT_DOUBLE_EQ(blend->issue(with_dt(hold_context(0.0, 40.0, 1), 0.1)), 9.0);  // blend target 20, limited
  EXPECT_DOUBLE_EQ(blend->issue(with_dt(hold_context(0.0, 10.0, 1), 0.1)), 5.0);  // target 5, within
  EXPECT_DOUBLE_EQ(blend->issue(with_dt(hold_context(0.0, 10.0, 3), 0.1)), 2.5);  // h > max_hold: rho
}

TEST(RateLimitHold, UsesTheNominalIntervalWithoutStampsAndIssuesP1First) {
  auto policy = make({{"nominal_dt_s", {"0.05", "test"}}});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DOUBLE_EQ(policy->issue(with_dt(execute_context(0.0, 20.0), nan)), 4.5);  // 90 * 0.05
  EXPECT_DOUBLE_EQ(policy->issue(with_dt(execute_context(0.0, 20.0), 0.0)), 4.5);  // equal stamps
  auto first = execute_context(nan, 33.0);
  first.has_previous = false;
  EXPECT_EQ(policy->issue(first), 33.0);
  EXPECT_THROW(make({{"hold", {"stop", "test"}}}), confgate::core::ParameterError);
}
}  // namespace
