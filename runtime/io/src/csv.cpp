#include "confgate/io/csv.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <system_error>

#include "confgate/core/input_error.hpp"

namespace confgate::io {

using namespace confgate::core;

void append_csv_field(std::string& out, std::string_view text) {
  if (text.find_first_of(",\"\n") == std::string_view::npos) {
    out.append(text);
    return;
  }
  out.push_back('"');
  for (char c : text) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

bool CsvReader::read_line() {
  // A line inside the current block is viewed where it lies; only a line
  // that spans two blocks is copied together into buffer_.
  buffer_.clear();
  bool spanning = false;
  for (;;) {
    if (block_pos_ == block_end_) {
      // Block reads: one virtual call per 64 KiB, not one per character.
      block_pos_ = 0;
      block_end_ =
          static_cast<std::size_t>(in_.rdbuf()->sgetn(block_.data(), static_cast<std::streamsize>(block_.size())));
      if (block_end_ == 0) {
        if (!spanning) return false;
        text_ = buffer_;
        ++line_;
        return true;
      }
    }
    const char* begin = block_.data() + block_pos_;
    const std::size_t available = block_end_ - block_pos_;
    const void* newline = std::memchr(begin, '\n', available);
    const std::size_t take = newline ? static_cast<std::size_t>(static_cast<const char*>(newline) - begin) : available;
    if (buffer_.size() + take > kMaxCsvLineBytes)
      throw InputError(
          file_, line_ + 1, "",
          "line is longer than " + std::to_string(kMaxCsvLineBytes) + " bytes (1 MiB): not a CSV file of detections?");
    block_pos_ += take;
    if (newline && !spanning) {
      text_ = std::string_view(begin, take);
    } else {
      buffer_.append(begin, take);
      spanning = true;
      text_ = buffer_;
    }
    if (newline) {
      ++block_pos_;
      ++line_;
      return true;
    }
  }
}

CsvReader::CsvReader(const std::filesystem::path& file) : file_(file), in_(file, std::ios::binary) {
  if (!in_) throw InputError(file, 0, "", "cannot open for reading (does it exist?)");
  if (std::filesystem::is_directory(file)) throw InputError(file, 0, "", "is a directory, not a CSV file");
  std::vector<std::string_view> fields;
  while (read_line()) {
    if (!text_.empty() && text_.back() == '\r') text_.remove_suffix(1);
    if (line_ == 1 && text_.size() >= 3 && text_.compare(0, 3, "\xEF\xBB\xBF") == 0) text_.remove_prefix(3);
    if (text_.find_first_not_of(" \t") == std::string_view::npos) continue;
    split(fields);
    for (auto f : fields) {
      const auto b = f.find_first_not_of(" \t");
      const auto e = f.find_last_not_of(" \t");
      header_.emplace_back(b == std::string_view::npos ? std::string_view() : f.substr(b, e - b + 1));
    }
    for (std::size_t i = 0; i < header_.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (!header_[i].empty() && header_[i] == header_[j])
          throw InputError(file, line_, header_[i],
                           "appears twice in the header (columns " + std::to_string(j + 1) + " and " +
                               std::to_string(i + 1) + "): which one is meant is ambiguous");
    return;
  }
  throw InputError(file, 0, "", "is empty: expected a header line naming the columns");
}

std::optional<std::size_t> CsvReader::column(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  return std::nullopt;
}

bool split_csv_line(std::string_view line, std::vector<std::string_view>& fields, std::string& unquoted) {
  fields.clear();
  if (line.find('"') == std::string_view::npos) {
    for (;;) {
      const auto comma = line.find(',');
      fields.push_back(line.substr(0, comma));
      if (comma == std::string_view::npos) break;
      line.remove_prefix(comma + 1);
    }
    return true;
  }
  // Quoted fields: unquote into a side buffer, then take views into it.
  unquoted.clear();
  unquoted.reserve(line.size());
  std::vector<std::pair<std::size_t, std::size_t>> spans;
  std::size_t start = 0;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        unquoted.push_back('"');
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        unquoted.push_back(c);
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      spans.emplace_back(start, unquoted.size() - start);
      start = unquoted.size();
    } else {
      unquoted.push_back(c);
    }
  }
  if (quoted) return false;
  spans.emplace_back(start, unquoted.size() - start);
  for (auto [b, n] : spans) fields.emplace_back(unquoted.data() + b, n);
  return true;
}

void CsvReader::split(std::vector<std::string_view>& fields) {
  if (!split_csv_line(text_, fields, unquoted_)) throw InputError(file_, line_, "", "unterminated quoted field");
}

CsvLines CsvReader::read_lines(std::string& out, std::size_t bytes) {
  // Copied, not swapped: `out` keeps its capacity from one block to the next.
  out.assign(pending_);
  pending_.clear();
  // What the line reader had read past the last line it returned.
  out.append(block_.data() + block_pos_, block_end_ - block_pos_);
  block_pos_ = block_end_ = 0;
  std::size_t searched = 0;  // out[0, searched) is known to hold no newline
  std::size_t last_newline = std::string::npos;
  const auto find_last_newline = [&] {
    for (std::size_t i = out.size(); i > searched; --i)
      if (out[i - 1] == '\n') return i - 1;
    return std::string::npos;
  };
  for (;;) {
    if (out.size() >= bytes || at_end_) {
      last_newline = find_last_newline();
      if (last_newline != std::string::npos || at_end_) break;
      // A line longer than the block: read on, but not without bound.
      if (out.size() > kMaxCsvLineBytes) {
        out.clear();
        return CsvLines::kLineTooLong;
      }
      searched = out.size();
    }
    // 64 KiB at a time: a small file costs no more than that.
    const std::size_t at = out.size();
    constexpr std::size_t want = std::size_t{1} << 16;
    out.resize(at + want);
    const auto got = static_cast<std::size_t>(in_.rdbuf()->sgetn(out.data() + at, static_cast<std::streamsize>(want)));
    out.resize(at + got);
    if (got == 0) {
      at_end_ = true;
      read_error_ = in_.bad();  // reported once the lines before it are
    }
  }
  if (at_end_ && last_newline == std::string::npos) {
    // The file's last line, without a newline (or nothing at all).
    if (out.size() > kMaxCsvLineBytes) {
      out.clear();
      return CsvLines::kLineTooLong;
    }
    if (out.empty()) return read_error_ ? CsvLines::kReadError : CsvLines::kEnd;
    return CsvLines::kLines;
  }
  if (last_newline + 1 < out.size()) pending_.assign(out, last_newline + 1);
  out.resize(last_newline + 1);
  return CsvLines::kLines;
}

bool CsvReader::next_row(std::string_view& row) {
  while (read_line()) {
    if (!text_.empty() && text_.back() == '\r') text_.remove_suffix(1);
    if (text_.find_first_not_of(" \t") == std::string_view::npos) continue;
    row = text_;
    return true;
  }
  if (in_.bad()) throw InputError(file_, line_, "", "read error");
  return false;
}

void CsvReader::split_row(std::vector<std::string_view>& fields) {
  split(fields);
  if (fields.size() != header_.size())
    throw InputError(
        file_, line_, "",
        "has " + std::to_string(fields.size()) + " fields, the header has " + std::to_string(header_.size()));
}

bool CsvReader::next(std::vector<std::string_view>& fields) {
  std::string_view row;
  if (!next_row(row)) return false;
  split_row(fields);
  return true;
}

}  // namespace confgate::io
