// Text for messages and outputs: round-trip number formatting and parsing,
// and short quoting of user values in error messages.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace confgate::core {

/// 'text' for messages, cut to a short prefix (with the full length) when
/// long; quotes=false leaves a short value bare (numbers read better so).
/// Control bytes (C0, DEL, UTF-8 C1) are shown as \xHH.
std::string quote_field(std::string_view text, std::size_t max_chars = 40, bool quotes = true);

/// text with every control byte (C0, DEL, UTF-8 C1) written as \xHH, for
/// messages that carry bytes from files or peers to a terminal or a log.
std::string printable(std::string_view text);

/// Parses a whole field as a double (surrounding blanks allowed); nullopt if
/// it is not a number. "nan"/"inf" parse (callers reject non-finite values);
/// a number beyond the range of double reads as +-inf ("1e400"), one too
/// small for it as +-0 ("1e-400"), as strtod rounds them.
std::optional<double> parse_double(std::string_view text) noexcept;

/// Shortest text that reads back as the same double.
std::string format_double(double value);

}  // namespace confgate::core
