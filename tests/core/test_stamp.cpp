// Integer stamps: ROS 2 Time <-> nanoseconds <-> CSV decimal text, exact at
// the edges (2^31 s, nanosec 999,999,999, before the epoch), checked against
// values worked out by hand.
#include "confgate/core/stamp.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string>

namespace {
using namespace confgate::core;

std::string text_of(std::int64_t ns) {
  char buffer[32];
  return std::string(buffer, format_stamp_decimal(ns, buffer));
}

TEST(Stamp, RosTimeRoundTripsAtTheEdges) {
  EXPECT_EQ(stamp_from_ros(0, 0), 0);
  EXPECT_EQ(stamp_from_ros(1797752457, 617372484), 1797752457617372484);
  EXPECT_EQ(stamp_from_ros(2147483647, 999999999), 2147483647999999999);
  EXPECT_EQ(stamp_from_ros(-1, 999999999), -1);
  EXPECT_EQ(stamp_from_ros(-2147483647 - 1, 0), -2147483648000000000);
  EXPECT_EQ(stamp_from_ros(5, 1500000000), 6500000000);  // nanosec beyond a second carries
  for (const std::int64_t ns : {std::int64_t{0}, std::int64_t{1}, std::int64_t{-1}, std::int64_t{1797752457617372484},
                                std::int64_t{2147483647999999999}, std::int64_t{-2147483648000000000}}) {
    const auto ros = ros_from_stamp(ns);
    ASSERT_TRUE(ros.has_value()) << ns;
    EXPECT_LT(ros->nanosec, 1000000000u);
    EXPECT_EQ(stamp_from_ros(ros->sec, ros->nanosec), ns);
  }
  const auto minus_one = ros_from_stamp(-1);
  EXPECT_EQ(minus_one->sec, -1);
  EXPECT_EQ(minus_one->nanosec, 999999999u);
  EXPECT_FALSE(ros_from_stamp(2147483648000000000).has_value());  // 2^31 s: beyond int32 seconds
  EXPECT_FALSE(ros_from_stamp(kNoStamp).has_value());
}

TEST(Stamp, DecimalTextIsExact) {
  EXPECT_EQ(text_of(1797752457617372484), "1797752457.617372484");
  EXPECT_EQ(text_of(2147483647999999999), "2147483647.999999999");
  EXPECT_EQ(text_of(12000000000), "12");
  EXPECT_EQ(text_of(12500000000), "12.5");
  EXPECT_EQ(text_of(-1), "-0.000000001");
  EXPECT_EQ(text_of(0), "0");
  EXPECT_EQ(parse_stamp_decimal("1797752457.617372484"), 1797752457617372484);
  EXPECT_EQ(parse_stamp_decimal("2147483647.999999999"), 2147483647999999999);
  EXPECT_EQ(parse_stamp_decimal("+2.25"), 2250000000);
  EXPECT_EQ(parse_stamp_decimal("-0.5"), -500000000);
  EXPECT_EQ(parse_stamp_decimal(".5"), 500000000);
  EXPECT_EQ(parse_stamp_decimal("7."), 7000000000);
  // A tenth decimal rounds half away from zero: what a double-formatted stamp gives.
  EXPECT_EQ(parse_stamp_decimal("0.03333333333333333"), 33333333);
  EXPECT_EQ(parse_stamp_decimal("0.0666666666666"), 66666667);
  EXPECT_EQ(parse_stamp_decimal("-0.0666666666666"), -66666667);
  EXPECT_EQ(parse_stamp_decimal("1.9999999995"), 2000000000);
  for (const char* bad : {"", ".", "-", "1e9", "inf", "nan", "0x10", "1.5.2", " 1", "1 ", "12345678901", "9300000000"})
    EXPECT_FALSE(parse_stamp_decimal(bad).has_value()) << bad;
  // Written, read back: the same integer, for random stamps of every size.
  std::mt19937_64 rng(7);
  for (int i = 0; i < 100000; ++i) {
    const std::int64_t ns = static_cast<std::int64_t>(rng() % 4000000000000000000ull) - 2000000000000000000;
    EXPECT_EQ(parse_stamp_decimal(text_of(ns)), ns) << text_of(ns);
  }
}

// The digit-by-digit reading of the same rules (at most 10 whole digits, 9
// fraction digits, the 10th rounding half up), against parse_stamp_decimal,
// which reads eight fraction digits at a time.
std::optional<std::int64_t> reference_stamp(const std::string& t) {
  std::size_t i = 0;
  bool negative = false;
  if (i < t.size() && (t[i] == '-' || t[i] == '+')) negative = t[i++] == '-';
  std::string whole, fraction;
  while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) whole += t[i++];
  if (i < t.size() && t[i] == '.')
    for (++i; i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]));) fraction += t[i++];
  if (i != t.size() || whole.size() + fraction.size() == 0 || whole.size() > 10) return std::nullopt;
  const std::int64_t sec = whole.empty() ? 0 : std::stoll(whole);
  if (sec >= 9'200'000'000) return std::nullopt;
  const bool up = fraction.size() > 9 && fraction[9] >= '5';
  fraction.resize(9, '0');
  const std::int64_t ns = sec * 1'000'000'000 + std::stoll(fraction) + (up ? 1 : 0);
  return negative ? -ns : ns;
}

TEST(Stamp, EightFractionDigitsAtATimeReadAsOneByOne) {
  std::mt19937_64 rng(11);
  const std::string alphabet = "0123456789.-+e x/:";
  for (int i = 0; i < 200000; ++i) {
    std::string t = std::to_string(rng() % 100000);
    if (rng() % 4 != 0) {
      t += '.';
      for (std::size_t d = rng() % 21; d > 0; --d) t += static_cast<char>('0' + rng() % 10);
    }
    if (rng() % 5 == 0) t[rng() % t.size()] = alphabet[rng() % alphabet.size()];  // junk, or another digit
    if (rng() % 7 == 0) t.insert(0, "-");
    EXPECT_EQ(parse_stamp_decimal(t), reference_stamp(t)) << t;
  }
}

TEST(Stamp, SecondsAreForArithmetic) {
  EXPECT_DOUBLE_EQ(stamp_seconds(1500000000), 1.5);
  EXPECT_DOUBLE_EQ(stamp_seconds(-1500000000), -1.5);
  EXPECT_TRUE(std::isnan(stamp_seconds(kNoStamp)));
  // Why stamps stay integers: at 2^31 s a double of seconds cannot tell these apart.
  EXPECT_EQ(stamp_seconds(2147483647999999999), stamp_seconds(2147483647999999990));
}
}  // namespace
