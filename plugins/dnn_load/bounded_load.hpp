// Loading an ONNX file runs its constant folding: a 250-byte model can ask
// OpenCV's importer for gigabytes (ConstantOfShape of 25000 x 25000) or
// minutes. A plugin first loads and probes the model in a forked child whose
// address space may grow by a bounded amount and whose time is bounded, and
// only loads it itself when the child succeeded.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include <opencv2/dnn.hpp>

namespace confgate::dnn_load {

struct LoadLimits {
  std::size_t max_memory_bytes = std::size_t{1024} << 20;  // address space the load may add
  double timeout_s = 60.0;
};

/// Runs `probe` in a child process under `limits`. `probe` returns "" on
/// success or why it failed (the child's exceptions are its own: a
/// std::bad_alloc or OpenCV's out-of-memory error is reported as the memory
/// limit). Returns "" when the child succeeded, else the reason, worded for a
/// configuration error ("needs more than 1024 MiB to load ...").
[[nodiscard]] std::string run_bounded(const LoadLimits& limits, const std::function<std::string()>& probe);

/// Loads the ONNX file `path` and runs `exercise` on it (the plugin's own
/// configure-time forward pass) in a child under `limits`. Errors of
/// `exercise` other than running out of memory are left to the plugin's own
/// check in the parent, which words them. "" when the model may be loaded.
[[nodiscard]] std::string probe_onnx_model(const std::string& path, const LoadLimits& limits,
                                           const std::function<void(cv::dnn::Net&)>& exercise);

/// The limits from the plugins' parameters max_load_memory_mb and load_timeout_s.
[[nodiscard]] LoadLimits limits_from(double max_load_memory_mb, double load_timeout_s) noexcept;

}  // namespace confgate::dnn_load
