#include "confgate/presets/paper_gate.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace {
using namespace confgate::core;
using namespace confgate::presets;

// The shipped preset is the paper's composition, with the plugins' defaults.
TEST(PaperGate, IsTheFullGateWithBoundedBlend) {
  const GateConfig c = paper_gate();
  ASSERT_EQ(c.proxies.size(), 2u);
  EXPECT_EQ(c.proxies[0].id, "area");
  EXPECT_EQ(c.proxies[0].class_name, kAreaProxyClass);
  EXPECT_EQ(c.proxies[1].id, "stability");
  EXPECT_EQ(c.proxies[1].class_name, kStabilityProxyClass);
  EXPECT_TRUE(c.proxies[0].parameters.empty());  // the plugin's own defaults: the paper's thresholds
  EXPECT_TRUE(c.proxies[1].parameters.empty());
  EXPECT_EQ(c.hold_policy.class_name, kBlendHoldClass);
  EXPECT_EQ(c.debounce_frames, 1u);
  EXPECT_NE(c.proxies[0].where.find("presets/paper_gate.yaml"), std::string::npos);
}

TEST(PaperGate, SigmaColumnIsTheFirstStabilityProxy) {
  EXPECT_EQ(sigma_column({kAreaProxyClass, kStabilityProxyClass, kStabilityProxyClass}), 1u);
  EXPECT_EQ(sigma_column({kAreaProxyClass}), 1u);  // none: one past the end
  EXPECT_EQ(sigma_column({}), 0u);
}

TEST(PaperGate, VariantsAndOverrides) {
  GateConfig c = paper_gate();
  override_parameter(c, kAreaProxyClass, "tau_area", "0.1", "--tau-area");
  select_gate_variant(c, GateVariant::kStability);
  ASSERT_EQ(c.proxies.size(), 1u);
  EXPECT_EQ(c.proxies[0].class_name, kStabilityProxyClass);
  EXPECT_THROW(override_parameter(c, kAreaProxyClass, "tau_area", "0.1", "--tau-area"), std::invalid_argument);
  select_gate_variant(c, GateVariant::kFull);
  EXPECT_EQ(c.proxies.size(), 2u);
  select_gate_variant(c, GateVariant::kAlways);
  EXPECT_TRUE(c.proxies.empty());
  select_hold_policy(c, kFreezeHoldClass);
  EXPECT_THROW(override_parameter(c, kBlendHoldClass, "alpha", "0.2", "--alpha"), std::invalid_argument);
  EXPECT_EQ(parse_gate_variant("full"), GateVariant::kFull);
  EXPECT_FALSE(parse_gate_variant("most"));
}
}  // namespace
