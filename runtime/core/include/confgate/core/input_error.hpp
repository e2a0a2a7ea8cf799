// An error in a user's file: names file, line and (when known) column.
#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "confgate/core/text.hpp"

namespace confgate::core {

class InputError : public std::runtime_error {
 public:
  InputError(const std::filesystem::path& file, std::size_t line, const std::string& column, const std::string& what)
      : std::runtime_error(format(file, line, column, what)), line_(line), column_(column) {}
  std::size_t line() const noexcept { return line_; }
  const std::string& column() const noexcept { return column_; }

 private:
  static std::string format(const std::filesystem::path& file, std::size_t line, const std::string& column,
                            const std::string& what) {
    // append() rather than operator+ chains: GCC 12 warns falsely (-Wrestrict) on the latter.
    std::string out = file.string();
    if (line > 0) out.append(":").append(std::to_string(line));
    if (!column.empty()) out.append(": column '").append(printable(column)).append("'");  // a file's header bytes
    out.append(": ").append(what);
    return out;
  }
  std::size_t line_;
  std::string column_;
};

}  // namespace confgate::core
