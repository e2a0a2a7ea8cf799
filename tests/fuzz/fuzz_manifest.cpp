// The plugin manifest reader on arbitrary bytes: ManifestError or a manifest
// with every required attribute, never a crash.
#include <cstdlib>

#include "confgate/core/loader_errors.hpp"
#include "confgate/core/manifest.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = confgate::fuzz::write_input(data, size, ".xml");
  try {
    const auto m = confgate::core::read_manifest(file);
    if (m.library.empty() || m.classes.empty()) std::abort();
    for (const auto& c : m.classes)
      if (c.name.empty() || c.type.empty() || c.base_class_type.empty()) std::abort();
    (void)confgate::core::library_candidates(m);
  } catch (const confgate::core::ManifestError&) {
  }
  return 0;
}
