#include <gtest/gtest.h>

#include "confgate/runtime/loader.hpp"
#include "test_support.hpp"

TEST(FreezeHold, RepeatsThePreviousCommand) {
  auto policy = confgate::test::builtin_loader().create<confgate::sdk::HoldPolicy>("confgate/FreezeHold");
  EXPECT_EQ(policy->hold(12.5, 90.0, 1), 12.5);
  EXPECT_EQ(policy->hold(-179.0, 179.0, 1000), -179.0);
}

TEST(FreezeHold, HasNoParameters) {
  EXPECT_THROW(confgate::test::builtin_loader().create<confgate::sdk::HoldPolicy>("confgate/FreezeHold",
                                                                                 {{"alpha", {"0.1", "test"}}}),
               confgate::runtime::ParameterError);
}
