#include "confgate/core/text.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

namespace confgate::core {
namespace {

// A decimal number that from_chars read whole but found outside the range
// of double: it rounds to +-inf (|x| > DBL_MAX) or to +-0 (|x| below half
// the smallest subnormal), as strtod rounds it. Which one follows from the
// decimal exponent of its first significant digit: no number in between is
// out of range.
double out_of_range_value(std::string_view text) noexcept {
  const bool negative = !text.empty() && text.front() == '-';
  if (negative) text.remove_prefix(1);
  const std::size_t mantissa_end = std::min(text.find_first_of("eE"), text.size());
  const std::string_view mantissa = text.substr(0, mantissa_end);
  const std::size_t point = std::min(mantissa.find('.'), mantissa.size());
  const std::size_t first = mantissa.find_first_of("123456789");
  // 10^magnitude <= |mantissa| < 10^(magnitude + 1)
  long long magnitude = first == std::string_view::npos ? 0
                        : first < point                 ? static_cast<long long>(point - first) - 1
                                                        : -static_cast<long long>(first - point);
  long long exponent = 0;
  bool exponent_negative = false;
  std::string_view digits = mantissa_end < text.size() ? text.substr(mantissa_end + 1) : std::string_view();
  if (!digits.empty() && (digits.front() == '-' || digits.front() == '+')) {
    exponent_negative = digits.front() == '-';
    digits.remove_prefix(1);
  }
  for (const char c : digits) exponent = std::min(exponent * 10 + (c - '0'), 1'000'000'000LL);  // saturates
  magnitude += exponent_negative ? -exponent : exponent;
  const double value = magnitude >= 0 ? std::numeric_limits<double>::infinity() : 0.0;
  return negative ? -value : value;
}

// The whole text as one number (from_chars' grammar).
std::optional<double> whole_number(std::string_view text) noexcept {
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ptr != text.data() + text.size()) return std::nullopt;
  if (ec == std::errc()) return value;
  if (ec == std::errc::result_out_of_range) return out_of_range_value(text);
  return std::nullopt;
}

// Values from input files end up on terminals and in logs: a control byte
// (C0, DEL, or a C1 control in UTF-8) is written as \xHH, never raw, so a
// crafted field cannot move the cursor, recolour or forge lines.
void append_printable(std::string& out, std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  const auto hex = [&out](unsigned char byte) {
    out += "\\x";
    out += kHex[byte >> 4];
    out += kHex[byte & 0xf];
  };
  const auto at = [&text](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char byte = at(i);
    if (byte < 0x80) {
      if (byte >= 0x20 && byte != 0x7f)
        out += static_cast<char>(byte);
      else
        hex(byte);
      continue;
    }
    // Other UTF-8 passes through whole; a byte outside a well-formed sequence
    // (a raw 0x9b is CSI to an 8-bit terminal) and the C1 code points
    // U+0080-U+009F (C2 80-C2 9F) are escaped.
    const std::size_t tail = byte >= 0xc2 && byte <= 0xdf   ? 1
                             : byte >= 0xe0 && byte <= 0xef ? 2
                             : byte >= 0xf0 && byte <= 0xf4 ? 3
                                                            : 0;
    bool well_formed = tail > 0;
    for (std::size_t k = 1; well_formed && k <= tail; ++k)
      well_formed = i + k < text.size() && (at(i + k) & 0xc0) == 0x80;
    if (!well_formed) {
      hex(byte);
      continue;
    }
    if (byte == 0xc2 && at(i + 1) < 0xa0) {
      hex(byte);
      hex(at(++i));
      continue;
    }
    out.append(text.substr(i, tail + 1));
    i += tail;
  }
}

}  // namespace

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  append_printable(out, text);
  return out;
}

std::string quote_field(std::string_view text, std::size_t max_chars, bool quotes) {
  std::string out;
  const bool cut = text.size() > max_chars;
  if (quotes || cut) out += '\'';
  append_printable(out, cut ? text.substr(0, max_chars) : text);
  if (cut) return out + "...' (" + std::to_string(text.size()) + " bytes)";
  if (quotes) out += '\'';
  return out;
}

std::optional<double> parse_double(std::string_view text) noexcept {
  // Fast path, the common case of a replay CSV: nothing to trim, no '+'.
  if (!text.empty()) {
    const char f = text.front(), l = text.back();
    if (f != ' ' && f != '\t' && f != '+' && l != ' ' && l != '\t') return whole_number(text);
  }
  const auto b = text.find_first_not_of(" \t");
  if (b == std::string_view::npos) return std::nullopt;
  const auto e = text.find_last_not_of(" \t");
  text = text.substr(b, e - b + 1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  return whole_number(text);
}

std::string format_double(double value) {
  std::array<char, 32> buffer{};
  const auto [ptr, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), ec == std::errc() ? ptr : buffer.data());
}

}  // namespace confgate::core
