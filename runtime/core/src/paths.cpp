#include "confgate/core/paths.hpp"

#include <dlfcn.h>

#include <stdexcept>
#include <system_error>

namespace confgate::core {
namespace fs = std::filesystem;

fs::path runtime_library_directory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&runtime_library_directory), &info) == 0 || info.dli_fname == nullptr) return {};
  std::error_code ec;
  const fs::path file = fs::canonical(info.dli_fname, ec);
  return ec ? fs::path() : file.parent_path();
}

fs::path data_directory() {
  const fs::path lib = runtime_library_directory();
  if (lib.empty()) return {};
  // Installed: the configured libdir -> datadir relation (lib/x86_64-linux-gnu
  // under /usr is two levels deep); build tree: build/lib -> build/share.
  for (const fs::path& candidate : {lib / CONFGATE_LIB_TO_DATA, lib / ".." / "share" / "confgate"}) {
    std::error_code ec;
    if (fs::is_directory(candidate, ec)) return fs::canonical(candidate, ec);
  }
  return {};
}

fs::path default_dataset() {
  const fs::path dir = data_directory();
  const fs::path file = dir / "datasets" / "default.csv";
  std::error_code ec;
  if (dir.empty() || !fs::is_regular_file(file, ec))
    throw std::runtime_error(
        "the embedded default dataset is missing (expected share/confgate/datasets/default.csv "
        "beside the runtime library); rebuild, or name an input CSV");
  return file;
}

}  // namespace confgate::core
