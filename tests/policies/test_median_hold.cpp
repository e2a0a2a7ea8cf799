#include <gtest/gtest.h>

#include "confgate/core/loader.hpp"
#include "test_support.hpp"

namespace {
using confgate::sdk::HoldPolicy;
using confgate::test::execute_context;
using confgate::test::hold_context;

confgate::core::PluginPtr<HoldPolicy> make(confgate::core::ParameterInputs p = {}) {
  return confgate::test::builtin_loader().create<HoldPolicy>("confgate/MedianHold", p);
}

TEST(MedianHold, MedianOfTheLastWindowPredictions) {
  auto policy = make({{"window", {"3", "test"}}});
  // Worked by hand: 10 | 10,20 -> 15 | 10,20,100 -> 20 | 20,100,30 -> 30 | 100,30,40 -> 40.
  const double predictions[] = {10, 20, 100, 30, 40}, expected[] = {10, 15, 20, 30, 40};
  double u = 0.0;
  for (int i = 0; i < 5; ++i) {
    u = policy->issue(i == 0 ? execute_context(0.0, predictions[i]) : hold_context(u, predictions[i], 1));
    EXPECT_DOUBLE_EQ(u, expected[i]) << i;  // on_hold: filter ignores the gate
  }
  // Across the seam: 170, -170, 175 are 175-5, 175+15, 175+0: the median is 175.
  policy->reset();
  policy->issue(execute_context(0.0, 170.0));
  policy->issue(execute_context(170.0, -170.0));
  EXPECT_NEAR(policy->issue(execute_context(180.0, 175.0)), 175.0, 1e-12);
}

TEST(MedianHold, FreezeOnHoldAndLimits) {
  auto freeze = make({{"window", {"3", "test"}}, {"on_hold", {"freeze", "test"}}});
  freeze->issue(execute_context(0.0, 10.0));
  EXPECT_EQ(freeze->issue(hold_context(10.0, 50.0, 1)), 10.0);
  EXPECT_THROW(make({{"window", {"0", "test"}}}), confgate::core::ParameterError);
  EXPECT_THROW(make({{"window", {"102", "test"}}}), confgate::core::ParameterError);
  EXPECT_THROW(make({{"on_hold", {"blend", "test"}}}), confgate::core::ParameterError);
}
}  // namespace
