#include <gtest/gtest.h>

#include "confgate/core/loader.hpp"
#include "test_support.hpp"

namespace {
using confgate::sdk::Observation;
using confgate::sdk::ReliabilityProxy;

Observation with_area(double area) {
  Observation o;
  o.area = area;
  o.theta_hat = 0.0;
  return o;
}

TEST(AreaProxy, PassesIffAreaAtLeastThreshold) {
  auto proxy = confgate::test::builtin_loader().create<ReliabilityProxy>("confgate/AreaProxy",
                                                                         {{"tau_area", {"0.025583", "test"}}});
  const auto at = proxy->evaluate(with_area(0.025583));
  EXPECT_TRUE(at.ready);
  EXPECT_TRUE(at.pass);  // >= : the threshold itself passes
  EXPECT_DOUBLE_EQ(at.value, 0.025583);
  EXPECT_FALSE(proxy->evaluate(with_area(0.0255829)).pass);
  EXPECT_TRUE(proxy->evaluate(with_area(0.5)).pass);
}

TEST(AreaProxy, DefaultIsThePapersThreshold) {
  auto proxy = confgate::test::builtin_loader().create<ReliabilityProxy>("confgate/AreaProxy");
  EXPECT_TRUE(proxy->evaluate(with_area(0.025583)).pass);
  EXPECT_FALSE(proxy->evaluate(with_area(0.025582)).pass);
}

TEST(AreaProxy, NaNAreaFails) {
  auto proxy = confgate::test::builtin_loader().create<ReliabilityProxy>("confgate/AreaProxy");
  EXPECT_FALSE(proxy->evaluate(with_area(std::nan(""))).pass);
}
}  // namespace
