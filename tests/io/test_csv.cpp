#include "confgate/io/csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include "confgate/core/input_error.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::io;

TEST(CsvReader, ReadsHeaderRowsAndQuotedFields) {
  confgate::test::TempDir dir;
  const auto file = dir.write("a.csv",
                              "\xEF\xBB\xBF"
                              "a, b ,c\r\n1,\"x,y\",\"say \"\"hi\"\"\"\n\n2,,3\n");
  CsvReader r(file);
  EXPECT_EQ(r.header(), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(r.column("c"), 2u);
  EXPECT_FALSE(r.column("d"));
  std::vector<std::string_view> f;
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(r.line(), 2u);
  EXPECT_EQ(f[1], "x,y");
  EXPECT_EQ(f[2], "say \"hi\"");
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(r.line(), 4u);  // blank line skipped, numbering kept
  EXPECT_EQ(f[1], "");
  EXPECT_FALSE(r.next(f));
}

TEST(CsvReader, WrongFieldCountNamesLine) {
  confgate::test::TempDir dir;
  CsvReader r(dir.write("a.csv", "a,b\n1,2\n1,2,3\n"));
  std::vector<std::string_view> f;
  r.next(f);
  try {
    r.next(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("a.csv:3"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("3 fields, the header has 2"));
  }
}

TEST(ParseDouble, StrictWholeField) {
  EXPECT_EQ(*parse_double(" 1.5 "), 1.5);
  EXPECT_EQ(*parse_double("+2e-3"), 2e-3);
  EXPECT_FALSE(parse_double(""));
  EXPECT_FALSE(parse_double("1.5x"));
  EXPECT_FALSE(parse_double("abc"));
  EXPECT_TRUE(std::isnan(*parse_double("nan")));  // parsed; callers reject non-finite
}

// Numbers beyond the range of double: from_chars refuses them, strtod (the
// independent reference here, in the "C" locale) rounds them to +-inf or +-0.
// The last one, 7e-311 written with 400 zeros, is a subnormal in range.
TEST(ParseDouble, OutOfRangeRoundsAsStrtodDoes) {
  const std::string four_hundred_digits = "1" + std::string(400, '0');
  const std::string tiny_fraction = "0." + std::string(400, '0') + "7";
  for (const std::string& text :
       {std::string("1e400"), std::string("-1e400"), std::string("1.8e308"), std::string("123456789e300"),
        std::string("1e-400"), std::string("-1e-400"), std::string("2e-324"), std::string("0.000001e-320"),
        std::string("1e+99999999999999999999"), std::string("1e-99999999999999999999"), four_hundred_digits,
        tiny_fraction, "-" + tiny_fraction, four_hundred_digits + "e-80", tiny_fraction + "e90"}) {
    SCOPED_TRACE(text);
    const auto value = parse_double(text);
    ASSERT_TRUE(value.has_value());
    const double reference = std::strtod(text.c_str(), nullptr);
    EXPECT_EQ(*value, reference);
    EXPECT_EQ(std::signbit(*value), std::signbit(reference));
  }
  EXPECT_EQ(*parse_double(" +1e400 "), std::numeric_limits<double>::infinity());  // the checked path too
  EXPECT_EQ(*parse_double("4e-324"), 4.9406564584124654e-324);                    // subnormal: in range
  EXPECT_FALSE(parse_double("1e400x"));
}

TEST(FormatDouble, RoundTripsExactly) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int i = 0; i < 10000; ++i) {
    const double v = u(rng) / 3.0;
    EXPECT_EQ(*parse_double(format_double(v)), v);
  }
  EXPECT_EQ(format_double(0.1), "0.1");
}

}  // namespace
