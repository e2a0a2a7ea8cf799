// Outputs that never destroy anything: "-" is standard output; an existing
// character device or FIFO is written in place (never replaced by a regular
// file); a regular file is written to a sibling temporary and renamed into
// place on commit(), so a failed run never leaves a half-written output.
#pragma once

#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <span>
#include <string>

namespace confgate::io {

class OutputFile {
 public:
  /// Throws std::runtime_error when the target cannot be opened.
  explicit OutputFile(std::filesystem::path target);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  std::ostream& stream() noexcept { return *out_; }
  /// Throws std::runtime_error if writing failed (disk full, closed pipe).
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;  // empty: written in place (stdout, device, FIFO)
  std::ofstream file_;
  std::ostream* out_ = nullptr;
  bool committed_ = false;
};

/// True for "-" and for paths naming an existing character device or FIFO.
bool is_stream_target(const std::filesystem::path& path);

/// A path given on the command line or in a config, with the flag or key
/// that named it, for messages.
struct NamedPath {
  std::string name;  // e.g. "--out", "input"
  std::filesystem::path path;
};

/// Throws InputError when an output resolves (symlinks, "..", hard links)
/// to an input or to another output of the same run. Stream targets ("-",
/// devices, FIFOs) and empty paths are exempt.
void check_distinct_paths(std::span<const NamedPath> inputs, std::span<const NamedPath> outputs);

}  // namespace confgate::io
