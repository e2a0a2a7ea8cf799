// Minimal RFC 4180 reading (quoted fields without embedded newlines); the
// number formatting it and the outputs use is confgate/core/text.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "confgate/core/text.hpp"
#include "confgate/io/output_file.hpp"

namespace confgate::io {

/// Lines longer than this are an error (a CSV row is a few hundred bytes;
/// a file without newlines, such as /dev/zero, must not eat the memory).
inline constexpr std::size_t kMaxCsvLineBytes = std::size_t{1} << 20;

/// Appends `text` as one CSV field: as it is, or quoted (quotes doubled)
/// when it holds a comma, a quote or a newline.
void append_csv_field(std::string& out, std::string_view text);

/// Splits one line into fields (RFC 4180 quotes undone into `unquoted`,
/// which the views may point into). False for an unterminated quoted field.
[[nodiscard]] bool split_csv_line(std::string_view line, std::vector<std::string_view>& fields, std::string& unquoted);

/// What CsvReader::read_lines found.
enum class CsvLines : std::uint8_t {
  kLines,        ///< whole lines (the file's last may lack its newline)
  kEnd,          ///< nothing more: end of file
  kLineTooLong,  ///< no lines: the next is over kMaxCsvLineBytes
  kReadError,    ///< no lines: the file could not be read on (after all lines before it)
};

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
  /// Reads the next non-empty row without splitting it (valid until the next
  /// call), for callers that parse fields in place; split_row() then gives
  /// next()'s fields and errors for the same row.
  bool next_row(std::string_view& row);
  void split_row(std::vector<std::string_view>& fields);
  /// The rest of the file after the rows returned so far, as raw whole lines
  /// of about `bytes` (at least one line), for callers that split lines
  /// themselves: `out` is replaced, line() no longer advances. Do not mix
  /// with next()/next_row().
  [[nodiscard]] CsvLines read_lines(std::string& out, std::size_t bytes);
  /// 1-based line number of the row last returned.
  std::size_t line() const noexcept { return line_; }

 private:
  void split(std::vector<std::string_view>& fields);
  bool read_line();  // the next line into text_; false at end of file
  std::filesystem::path file_;
  std::ifstream in_;
  std::vector<std::string> header_;
  std::vector<char> block_ = std::vector<char>(std::size_t{1} << 16);
  std::size_t block_pos_ = 0, block_end_ = 0;
  std::string buffer_;     // a line spanning two blocks
  std::string_view text_;  // the current line: in block_ or in buffer_
  std::string unquoted_;
  std::string pending_;      // read_lines: the start of a line not yet whole
  bool at_end_ = false;      // read_lines: the file is read to its end
  bool read_error_ = false;  // read_lines: ... because a read failed
  std::size_t line_ = 0;
};

}  // namespace confgate::io
