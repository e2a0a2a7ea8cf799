// Minimal RFC 4180 reading (quoted fields without embedded newlines) and
// round-trip number formatting for CSV and JSON output.
#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace confgate::runtime {

class CsvReader {
 public:
  /// Opens the file and reads the header; throws InputError.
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

/// Writes to a sibling temporary file and renames it into place on commit(),
/// so a failed run never leaves a half-written output.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path target);
  ~AtomicFileWriter();
  std::ofstream& stream() noexcept { return out_; }
  void commit();  // throws std::runtime_error if writing failed

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace confgate::runtime
