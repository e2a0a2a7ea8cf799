#include "confgate/core/parameter_input.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "confgate/core/loader_errors.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using ::testing::HasSubstr;

const double kInf = std::numeric_limits<double>::infinity();
const confgate_param_spec kSpecs[] = {
    {"gain", CONFGATE_PARAM_NUMBER, "0.5", "", "", 0.0, 1.0, CONFGATE_ROLE_PLAIN},
    {"count", CONFGATE_PARAM_INTEGER, "3", "frames", "", 1.0, kInf, CONFGATE_ROLE_PLAIN},
    {"on", CONFGATE_PARAM_BOOLEAN, "true", "", "", -kInf, kInf, CONFGATE_ROLE_PLAIN},
    {"label", CONFGATE_PARAM_STRING, "x", "", "", -kInf, kInf, CONFGATE_ROLE_PLAIN},
};

std::string error_of(const ParameterInputs& in) {
  return confgate::test::message_of<ParameterError>([&] { build_parameter_set("lab/P", kSpecs, 4, in); });
}

TEST(ParameterInput, DefaultsFillMissingValues) {
  const auto set = build_parameter_set("lab/P", kSpecs, 4, {{"count", {"7", ""}}});
  EXPECT_DOUBLE_EQ(set.number("gain"), 0.5);
  EXPECT_EQ(set.integer("count"), 7);
  EXPECT_TRUE(set.boolean("on"));
  EXPECT_EQ(set.string("label"), "x");
}

TEST(ParameterInput, UnknownKeyListsKnownOnes) {
  const auto msg = error_of({{"gian", {"0.1", "g.yaml:4:5 (gate.p.gian)"}}});
  EXPECT_THAT(msg, HasSubstr("g.yaml:4:5"));
  EXPECT_THAT(msg, HasSubstr("unknown parameter 'gian'"));
  EXPECT_THAT(msg, HasSubstr("count, gain, label, on"));
}

TEST(ParameterInput, WrongTypesAndRanges) {
  EXPECT_THAT(error_of({{"gain", {"abc", "w"}}}), HasSubstr("expects a finite number, got 'abc'"));
  EXPECT_THAT(error_of({{"gain", {"nan", "w"}}}), HasSubstr("finite number"));
  EXPECT_THAT(error_of({{"gain", {"1.5", "w"}}}), HasSubstr("outside its range [0, 1]"));
  EXPECT_THAT(error_of({{"count", {"2.5", "w"}}}), HasSubstr("expects an integer"));
  EXPECT_THAT(error_of({{"count", {"0", "w"}}}), HasSubstr("outside its range"));
  EXPECT_THAT(error_of({{"on", {"yes please", "w"}}}), HasSubstr("true or false"));
}

TEST(ParameterInput, ValuesBeyondTheTypesRangeAreNamedAsSuch) {
  EXPECT_THAT(error_of({{"gain", {"1e400", "w"}}}), HasSubstr("is '1e400', beyond what a double holds"));
  EXPECT_THAT(error_of({{"gain", {"-1e-400", "w"}}}), HasSubstr("is '-1e-400', beyond what a double holds"));
  EXPECT_THAT(error_of({{"count", {"99999999999999999999", "w"}}}), HasSubstr("beyond the range of a 64-bit integer"));
  // The smallest subnormal is in range: refused by the spec's range, not as unreadable.
  EXPECT_THAT(error_of({{"gain", {"-4.9e-324", "w"}}}), HasSubstr("outside its range [0, 1]"));
  EXPECT_DOUBLE_EQ(build_parameter_set("lab/P", kSpecs, 4, {{"gain", {"4.9e-324", ""}}}).number("gain"), 4.9e-324);
}
}  // namespace
