#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "confgate/core/loader.hpp"
#include "test_support.hpp"

namespace {
using confgate::sdk::HoldPolicy;
using confgate::test::execute_context;
using confgate::test::hold_context;
using confgate::test::with_dt;

confgate::core::PluginPtr<HoldPolicy> make(confgate::core::ParameterInputs p = {}) {
  return confgate::test::builtin_loader().create<HoldPolicy>("confgate/LowPassHold", p);
}

TEST(LowPassHold, FiltersEveryFrameWithBetaFromDt) {
  auto policy = make({{"time_constant_s", {"0.1", "test"}}});
  const double beta = 1.0 - std::exp(-1.0);  // dt = tau
  EXPECT_NEAR(policy->issue(with_dt(execute_context(0.0, 10.0), 0.1)), 10.0 * beta, 1e-12);
  EXPECT_NEAR(policy->issue(with_dt(hold_context(0.0, 10.0, 4), 0.1)), 10.0 * beta, 1e-12);  // the gate is ignored
  // Shorter arc across the seam: 170 -> -170 is +20.
  EXPECT_NEAR(policy->issue(with_dt(execute_context(170.0, -170.0), 0.1)), 170.0 + 20.0 * beta - 360.0, 1e-12);
  // dt = 0.2 = 2 tau: beta = 1 - e^-2
  EXPECT_NEAR(policy->issue(with_dt(execute_context(0.0, 10.0), 0.2)), 10.0 * (1.0 - std::exp(-2.0)), 1e-12);
}

TEST(LowPassHold, FreezeOnHoldAndNoFilterAtZeroTau) {
  auto freeze = make({{"on_hold", {"freeze", "test"}}});
  EXPECT_EQ(freeze->issue(with_dt(hold_context(3.0, 10.0, 1), 0.1)), 3.0);
  auto none = make({{"time_constant_s", {"0", "test"}}});
  EXPECT_EQ(none->issue(with_dt(execute_context(3.0, 10.0), 0.1)), 10.0);
  auto nominal = make({{"time_constant_s", {"0.1", "test"}}, {"nominal_dt_s", {"0.1", "test"}}});
  EXPECT_NEAR(nominal->issue(with_dt(execute_context(0.0, 10.0), std::numeric_limits<double>::quiet_NaN())),
              10.0 * (1.0 - std::exp(-1.0)), 1e-12);
  EXPECT_THROW(make({{"on_hold", {"blend", "test"}}}), confgate::core::ParameterError);
}
}  // namespace
