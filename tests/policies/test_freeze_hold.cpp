#include <gtest/gtest.h>

#include <limits>

#include "confgate/core/loader.hpp"
#include "test_support.hpp"

TEST(FreezeHold, RepeatsThePreviousCommand) {
  auto policy = confgate::test::builtin_loader().create<confgate::sdk::HoldPolicy>("confgate/FreezeHold");
  EXPECT_EQ(policy->issue(confgate::test::hold_context(12.5, 90.0, 1)), 12.5);
  EXPECT_EQ(policy->issue(confgate::test::hold_context(-179.0, 179.0, 1000)), -179.0);
}

TEST(FreezeHold, IssuesThePredictionOnExecuteAndOnTheFirstFrame) {
  auto policy = confgate::test::builtin_loader().create<confgate::sdk::HoldPolicy>("confgate/FreezeHold");
  EXPECT_EQ(policy->issue(confgate::test::execute_context(12.5, 90.0)), 90.0);
  auto first = confgate::test::hold_context(std::numeric_limits<double>::quiet_NaN(), -30.0, 1);
  first.has_previous = false;
  EXPECT_EQ(policy->issue(first), -30.0);  // u_1 = p_1
}

TEST(FreezeHold, HasNoParameters) {
  EXPECT_THROW(confgate::test::builtin_loader().create<confgate::sdk::HoldPolicy>("confgate/FreezeHold",
                                                                                  {{"alpha", {"0.1", "test"}}}),
               confgate::core::ParameterError);
}
