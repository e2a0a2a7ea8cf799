#include <gtest/gtest.h>

#include <limits>

#include "confgate/core/loader.hpp"
#include "test_support.hpp"

namespace {
using confgate::sdk::Observation;
using confgate::sdk::ReliabilityProxy;

confgate::core::PluginPtr<ReliabilityProxy> make(confgate::core::ParameterInputs params) {
  return confgate::test::builtin_loader().create<ReliabilityProxy>("confgate/ScoreProxy", params);
}

Observation scored(double score) {
  Observation o;
  o.score = score;
  return o;
}

TEST(ScoreProxy, PassesAtOrAboveMinScore) {
  auto proxy = make({{"min_score", {"0.6", "test"}}});
  const auto low = proxy->evaluate(scored(0.59));
  EXPECT_TRUE(low.ready);
  EXPECT_FALSE(low.pass);
  EXPECT_EQ(low.value, 0.59);
  EXPECT_TRUE(proxy->evaluate(scored(0.6)).pass);  // inclusive
  EXPECT_TRUE(proxy->evaluate(scored(0.95)).pass);
}

TEST(ScoreProxy, UnknownScoreIsTheConfiguredStandIn) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto strict = make({});  // unknown_score 0: a missing score fails
  const auto v = strict->evaluate(scored(nan));
  EXPECT_TRUE(v.ready);
  EXPECT_FALSE(v.pass);
  EXPECT_EQ(v.value, 0.0);  // finite: never a non-finite ready verdict
  EXPECT_FALSE(strict->evaluate(scored(std::numeric_limits<double>::infinity())).pass);
  auto lenient = make({{"unknown_score", {"1", "test"}}});
  EXPECT_TRUE(lenient->evaluate(scored(nan)).pass);
  EXPECT_EQ(lenient->evaluate(scored(nan)).value, 1.0);
}

TEST(ScoreProxy, DeclaresMinScoreAsItsThreshold) {
  const auto d = confgate::test::builtin_loader().describe("confgate/ScoreProxy");
  ASSERT_EQ(d.parameters.size(), 2u);
  EXPECT_STREQ(d.parameters[0].name, "min_score");
  EXPECT_EQ(d.parameters[0].role, CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_ABOVE);
  EXPECT_EQ(d.parameters[1].role, CONFGATE_ROLE_PLAIN);
  EXPECT_THROW(make({{"min_score", {"1.5", "test"}}}), confgate::core::ParameterError);
}
}  // namespace
