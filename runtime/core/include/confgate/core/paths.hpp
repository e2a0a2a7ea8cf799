// Where confgate's own files are, found relative to the runtime library so
// the build tree and any install prefix work without configuration.
#pragma once

#include <filesystem>

namespace confgate::core {

/// Directory holding libconfgate_runtime.so (empty if it cannot be found).
std::filesystem::path runtime_library_directory();

/// share/confgate of this build or install (empty if absent).
std::filesystem::path data_directory();

/// The embedded default dataset: a fixed-seed simulated tour with theta_hat
/// from the ANN trained on a training tour of its own (another seed). Throws
/// std::runtime_error when the build did not produce it.
std::filesystem::path default_dataset();

}  // namespace confgate::core
