#include "confgate/core/text.hpp"

#include <array>
#include <charconv>
#include <system_error>

namespace confgate::runtime {

std::string quote_field(std::string_view text, std::size_t max_chars, bool quotes) {
  if (text.size() <= max_chars) return quotes ? "'" + std::string(text) + "'" : std::string(text);
  return "'" + std::string(text.substr(0, max_chars)) + "...' (" + std::to_string(text.size()) + " bytes)";
}

std::optional<double> parse_double(std::string_view text) noexcept {
  // Fast path, the common case of a replay CSV: nothing to trim, no '+'.
  if (!text.empty()) {
    const char f = text.front(), l = text.back();
    if (f != ' ' && f != '\t' && f != '+' && l != ' ' && l != '\t') {
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (ec == std::errc() && ptr == text.data() + text.size()) return value;
      return std::nullopt;
    }
  }
  const auto b = text.find_first_not_of(" \t");
  if (b == std::string_view::npos) return std::nullopt;
  const auto e = text.find_last_not_of(" \t");
  text = text.substr(b, e - b + 1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

std::string format_double(double value) {
  std::array<char, 32> buffer{};
  const auto [ptr, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), ec == std::errc() ? ptr : buffer.data());
}

}  // namespace confgate::runtime
