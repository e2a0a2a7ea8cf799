#include "confgate/core/stamp.hpp"

#include <bit>
#include <cstdint>
#include <cstring>

namespace confgate::core {
namespace {
// Eight ASCII characters at a time (the SWAR tricks of fast_float), for the
// fraction of a stamp, which a double formats with up to 17 digits.
std::uint64_t load_eight(const char* p) noexcept {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
bool eight_digits(std::uint64_t v) noexcept {
  return ((((v + 0x4646464646464646ULL) | (v - 0x3030303030303030ULL)) & 0x8080808080808080ULL) == 0);
}
// The value of eight digits, the first the most significant (little-endian load).
std::uint32_t value_of_eight(std::uint64_t v) noexcept {
  v -= 0x3030303030303030ULL;
  v = v * 10 + (v >> 8);
  v = (((v & 0x000000FF000000FFULL) * 0x000F424000000064ULL) +
       (((v >> 16) & 0x000000FF000000FFULL) * 0x0000271000000001ULL)) >>
      32;
  return static_cast<std::uint32_t>(v);
}
}  // namespace

std::optional<std::int64_t> parse_stamp_decimal(std::string_view text) noexcept {
  std::size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) negative = text[i++] == '-';
  // Whole seconds: at most 10 digits, so the sum below cannot overflow before the range check.
  std::int64_t sec = 0;
  std::size_t whole_digits = 0;
  for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i) {
    if (++whole_digits > 10) return std::nullopt;
    sec = sec * 10 + (text[i] - '0');
  }
  std::int64_t fraction = 0;
  std::size_t fraction_digits = 0;
  bool round_up = false;
  if (i < text.size() && text[i] == '.') {
    ++i;
    if constexpr (std::endian::native == std::endian::little) {
      if (text.size() - i >= 8)
        if (const std::uint64_t v = load_eight(text.data() + i); eight_digits(v)) {
          fraction = value_of_eight(v);
          fraction_digits = 8;
          i += 8;
        }
    }
    for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i) {
      if (fraction_digits < 9) {
        fraction = fraction * 10 + (text[i] - '0');
      } else if (fraction_digits == 9) {
        round_up = text[i] >= '5';
      }
      ++fraction_digits;
    }
  }
  if (i != text.size() || whole_digits + fraction_digits == 0) return std::nullopt;
  if (sec >= 9'200'000'000) return std::nullopt;  // beyond int64 nanoseconds (year 2261)
  for (std::size_t d = fraction_digits; d < 9; ++d) fraction *= 10;
  const std::int64_t ns = sec * kNanosecondsPerSecond + fraction + (round_up ? 1 : 0);
  return negative ? -ns : ns;
}

std::size_t format_stamp_decimal(std::int64_t ns, char* out) noexcept {
  char* p = out;
  // The magnitude as unsigned: -INT64_MIN does not fit an int64.
  std::uint64_t magnitude = static_cast<std::uint64_t>(ns);
  if (ns < 0) {
    *p++ = '-';
    magnitude = ~magnitude + 1;
  }
  const std::uint64_t sec = magnitude / kNanosecondsPerSecond, rest = magnitude % kNanosecondsPerSecond;
  char digits[24];
  int n = 0;
  std::uint64_t s = sec;
  do {
    digits[n++] = static_cast<char>('0' + s % 10);
    s /= 10;
  } while (s != 0);
  while (n > 0) *p++ = digits[--n];
  if (rest != 0) {
    char fraction[9];
    std::uint64_t r = rest;
    for (int d = 8; d >= 0; --d) {
      fraction[d] = static_cast<char>('0' + r % 10);
      r /= 10;
    }
    int last = 8;
    while (fraction[last] == '0') --last;
    *p++ = '.';
    std::memcpy(p, fraction, static_cast<std::size_t>(last + 1));
    p += last + 1;
  }
  return static_cast<std::size_t>(p - out);
}

}  // namespace confgate::core
