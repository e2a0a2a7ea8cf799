#include <gtest/gtest.h>

#include "confgate/core/loader.hpp"
#include "test_support.hpp"

namespace {
confgate::core::PluginPtr<confgate::sdk::HoldPolicy> make(const char* alpha, const char* rho, const char* max_hold) {
  return confgate::test::builtin_loader().create<confgate::sdk::HoldPolicy>(
      "confgate/BoundedBlendHold",
      {{"alpha", {alpha, "test"}}, {"rho", {rho, "test"}}, {"max_hold", {max_hold, "test"}}});
}

TEST(BoundedBlendHold, AlphaUpToMaxHoldThenRho) {
  auto policy = make("0.5", "0.25", "2");
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(10.0, 20.0, 1)), 15.0);  // h=1 <= 2: alpha
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(10.0, 20.0, 2)), 15.0);  // h=2 <= 2: alpha
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(10.0, 20.0, 3)), 12.5);  // h=3 > 2: rho
}

TEST(BoundedBlendHold, BlendsAlongTheShorterArc) {
  auto policy = make("0.5", "0.25", "2");
  // 170 -> -170 is +20 across the seam: halfway is 180, reported as -180.
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(170.0, -170.0, 1)), -180.0);
  // -180 -> -170 is +10; rho = 0.25 -> -177.5
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(-180.0, -170.0, 3)), -177.5);
  // -175 -> 175 is -10 across the seam; alpha 0.5 -> 180 -> -180
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(-175.0, 175.0, 1)), -180.0);
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(-175.0, 176.0, 1)),
                   -179.5);  // -175 + 0.5 * wrap(351) = -175 - 4.5
}

TEST(BoundedBlendHold, DefaultsAreDocumentedValues) {
  auto policy = confgate::test::builtin_loader().create<confgate::sdk::HoldPolicy>("confgate/BoundedBlendHold");
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(0.0, 10.0, 15)), 1.0);  // alpha = 0.1 while h <= 15
  EXPECT_DOUBLE_EQ(policy->issue(confgate::test::hold_context(0.0, 10.0, 16)), 3.0);  // rho = 0.3 afterwards
}

TEST(BoundedBlendHold, IssuesThePredictionOnExecute) {
  auto policy = make("0.5", "0.25", "2");
  EXPECT_EQ(policy->issue(confgate::test::execute_context(10.0, 20.0)), 20.0);
}

TEST(BoundedBlendHold, RejectsFactorsOutsideUnitInterval) {
  EXPECT_THROW(make("1.5", "0.3", "15"), confgate::core::ParameterError);
  EXPECT_THROW(make("0.1", "-0.1", "15"), confgate::core::ParameterError);
  EXPECT_THROW(make("0.1", "0.3", "-1"), confgate::core::ParameterError);
}
}  // namespace
