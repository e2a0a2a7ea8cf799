// Shared by the libFuzzer targets: the input as a file (the readers take paths).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace confgate::fuzz {

// One scratch file per fuzzing process, removed when the process exits
// normally (libFuzzer exits through exit(), which runs static destructors).
struct ScratchFile {
  std::filesystem::path path;
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
};

inline std::filesystem::path write_input(const std::uint8_t* data, std::size_t size, const char* suffix) {
  static const ScratchFile scratch{std::filesystem::temp_directory_path() /
                                   ("confgate-fuzz-" + std::to_string(getpid()) + suffix)};
  const std::filesystem::path& file = scratch.path;
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return file;
}

}  // namespace confgate::fuzz
