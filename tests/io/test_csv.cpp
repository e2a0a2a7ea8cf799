#include "confgate/io/csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "confgate/core/input_error.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::runtime;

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
