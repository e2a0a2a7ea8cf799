// Capture stamps as integers: whole nanoseconds since the epoch, the way ROS 2
// carries them (builtin_interfaces/Time: int32 sec, uint32 nanosec). A stamp
// passes from every input to every output as this integer, so a command
// echoes its detection's header.stamp bit for bit; seconds as a double are
// for arithmetic (dt, ages) only, since at today's epoch a double of seconds
// resolves about 240 ns.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

namespace confgate::core {

/// No stamp (a CSV without a stamp column, an empty field, a NaN).
inline constexpr std::int64_t kNoStamp = std::numeric_limits<std::int64_t>::min();
inline constexpr std::int64_t kNanosecondsPerSecond = 1'000'000'000;

/// ROS 2 Time -> nanoseconds. Exact for every (sec, nanosec) a peer can
/// send; nanosec beyond 999,999,999 carries into the seconds, as rclcpp's
/// Time does.
constexpr std::int64_t stamp_from_ros(std::int32_t sec, std::uint32_t nanosec) noexcept {
  return static_cast<std::int64_t>(sec) * kNanosecondsPerSecond + static_cast<std::int64_t>(nanosec);
}

struct RosTime {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};

/// Nanoseconds -> ROS 2 Time: floor division, so nanosec is in [0, 1e9)
/// for stamps before the epoch too. Outside int32 seconds: nullopt.
constexpr std::optional<RosTime> ros_from_stamp(std::int64_t ns) noexcept {
  if (ns == kNoStamp) return std::nullopt;
  std::int64_t sec = ns / kNanosecondsPerSecond, rest = ns % kNanosecondsPerSecond;
  if (rest < 0) {
    rest += kNanosecondsPerSecond;
    sec -= 1;
  }
  if (sec < std::numeric_limits<std::int32_t>::min() || sec > std::numeric_limits<std::int32_t>::max())
    return std::nullopt;
  return RosTime{static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(rest)};
}

/// The same instant as a double of seconds (for arithmetic only).
constexpr double stamp_seconds(std::int64_t ns) noexcept {
  if (ns == kNoStamp) return std::numeric_limits<double>::quiet_NaN();
  const std::int64_t sec = ns / kNanosecondsPerSecond, rest = ns % kNanosecondsPerSecond;
  return static_cast<double>(sec) + static_cast<double>(rest) * 1e-9;
}

/// A decimal number of seconds as written in a CSV ("1797752457.617372484",
/// "-3", "0.5", "+2.25"), read exactly: digits beyond the ninth decimal round
/// to the nearest nanosecond (half away from zero). nullopt for anything
/// else (exponents, inf, nan, hex, an empty field) and for values beyond
/// +-9.2e9 s; the caller then has only the double it parsed.
std::optional<std::int64_t> parse_stamp_decimal(std::string_view text) noexcept;

/// Exact decimal text of a stamp, for CSV output: "sec.nnnnnnnnn" with the
/// trailing zeros of the fraction dropped ("12", "12.5", "-0.000000001").
/// Writes at most 32 characters into out; returns the length.
std::size_t format_stamp_decimal(std::int64_t ns, char* out) noexcept;

}  // namespace confgate::core
