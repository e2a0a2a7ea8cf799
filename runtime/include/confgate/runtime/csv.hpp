// Minimal RFC 4180 reading (quoted fields without embedded newlines) and
// round-trip number formatting for CSV and JSON output.
#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>

#include "confgate/runtime/output_file.hpp"
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace confgate::runtime {

/// Lines longer than this are an error (a CSV row is a few hundred bytes;
/// a file without newlines, such as /dev/zero, must not eat the memory).
inline constexpr std::size_t kMaxCsvLineBytes = std::size_t{1} << 20;

/// 'text' for messages, cut to a short prefix (with the full length) when
/// long; quotes=false leaves a short value bare (numbers read better so).
std::string quote_field(std::string_view text, std::size_t max_chars = 40, bool quotes = true);

class CsvReader {
 public:
  /// Opens the file and reads the header; throws InputError (also for a
  /// header naming one column twice, and a line over kMaxCsvLineBytes).
  explicit CsvReader(const std::filesystem::path& file);

  const std::filesystem::path& file() const noexcept { return file_; }
  const std::vector<std::string>& header() const noexcept { return header_; }
  /// Index of a header column, if present.
  std::optional<std::size_t> column(std::string_view name) const;

  /// Reads the next non-empty row into fields (views valid until the next
  /// call). Returns false at end of file; throws InputError on a row whose
  /// field count differs from the header's.
  bool next(std::vector<std::string_view>& fields);
  /// 1-based line number of the row last returned.
  std::size_t line() const noexcept { return line_; }

 private:
  void split(std::vector<std::string_view>& fields);
  bool read_line();  // the next line into buffer_; false at end of file
  std::filesystem::path file_;
  std::ifstream in_;
  std::vector<std::string> header_;
  std::string buffer_;
  std::string unquoted_;
  std::size_t line_ = 0;
};

/// Parses a whole field as a double (surrounding blanks allowed); nullopt if
/// it is not a number. "nan"/"inf" parse (callers reject non-finite values).
std::optional<double> parse_double(std::string_view text) noexcept;

/// Shortest text that reads back as the same double.
std::string format_double(double value);

}  // namespace confgate::runtime
