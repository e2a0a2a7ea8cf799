#include "confgate/runtime/csv.hpp"

#include <unistd.h>

#include <array>
#include <charconv>
#include <system_error>

#include "confgate/runtime/input_error.hpp"

namespace confgate::runtime {

CsvReader::CsvReader(const std::filesystem::path& file) : file_(file), in_(file) {
  if (!in_) throw InputError(file, 0, "", "cannot open for reading (does it exist?)");
  std::vector<std::string_view> fields;
  while (std::getline(in_, buffer_)) {
    ++line_;
    if (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
    if (line_ == 1 && buffer_.size() >= 3 && buffer_.compare(0, 3, "\xEF\xBB\xBF") == 0) buffer_.erase(0, 3);
    if (buffer_.find_first_not_of(" \t") == std::string::npos) continue;
    split(fields);
    for (auto f : fields) {
      const auto b = f.find_first_not_of(" \t");
      const auto e = f.find_last_not_of(" \t");
      header_.emplace_back(b == std::string_view::npos ? std::string_view() : f.substr(b, e - b + 1));
    }
    return;
  }
  throw InputError(file, 0, "", "is empty: expected a header line naming the columns");
}

std::optional<std::size_t> CsvReader::column(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  return std::nullopt;
}

void CsvReader::split(std::vector<std::string_view>& fields) {
  fields.clear();
  if (buffer_.find('"') == std::string::npos) {
    std::string_view rest(buffer_);
    for (;;) {
      const auto comma = rest.find(',');
      fields.push_back(rest.substr(0, comma));
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
    return;
  }
  // Quoted fields: unquote into a side buffer, then take views into it.
  unquoted_.clear();
  unquoted_.reserve(buffer_.size());
  std::vector<std::pair<std::size_t, std::size_t>> spans;
  std::size_t start = 0;
  bool quoted = false;
  for (std::size_t i = 0; i < buffer_.size(); ++i) {
    const char c = buffer_[i];
    if (quoted) {
      if (c == '"' && i + 1 < buffer_.size() && buffer_[i + 1] == '"') {
        unquoted_.push_back('"');
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        unquoted_.push_back(c);
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      spans.emplace_back(start, unquoted_.size() - start);
      start = unquoted_.size();
    } else {
      unquoted_.push_back(c);
    }
  }
  if (quoted) throw InputError(file_, line_, "", "unterminated quoted field");
  spans.emplace_back(start, unquoted_.size() - start);
  for (auto [b, n] : spans) fields.emplace_back(unquoted_.data() + b, n);
}

bool CsvReader::next(std::vector<std::string_view>& fields) {
  while (std::getline(in_, buffer_)) {
    ++line_;
    if (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
    if (buffer_.find_first_not_of(" \t") == std::string::npos) continue;
    split(fields);
    if (fields.size() != header_.size())
      throw InputError(file_, line_, "",
                       "has " + std::to_string(fields.size()) + " fields, the header has " +
                           std::to_string(header_.size()));
    return true;
  }
  if (in_.bad()) throw InputError(file_, line_, "", "read error");
  return false;
}

std::optional<double> parse_double(std::string_view text) noexcept {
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

AtomicFileWriter::AtomicFileWriter(std::filesystem::path target) : target_(std::move(target)) {
  temporary_ = target_;
  temporary_ += ".tmp." + std::to_string(::getpid());
  out_.open(temporary_, std::ios::out | std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot write " + target_.string() + " (is the directory writable?)");
  out_.precision(17);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
  }
}

void AtomicFileWriter::commit() {
  out_.flush();
  if (!out_) throw std::runtime_error("writing " + target_.string() + " failed (disk full?)");
  out_.close();
  std::filesystem::rename(temporary_, target_);
  committed_ = true;
}

}  // namespace confgate::runtime
