// What an ONNX regressor's output must be for a batch of n rows, and the
// only way the predictor reads it: n float headings, one per row ([n],
// [n, 1] or [n, 1, 1, ...]), in one block. Anything else (a model that lies
// about its batch, another type, a view into a larger buffer) is never read:
// every row gets NaN, a fault the gate holds. Fuzzed by tests/fuzz/fuzz_onnx_output.cpp.
#pragma once

#include <cstddef>
#include <limits>

#include <opencv2/core/mat.hpp>

namespace confgate::predictors {

inline bool is_heading_column(const cv::Mat& y, std::size_t n) noexcept {
  if (y.empty() || y.depth() != CV_32F || y.channels() != 1 || !y.isContinuous() || y.total() != n) return false;
  if (y.dims < 1 || static_cast<std::size_t>(y.size[0]) != n) return n == 1 && y.total() == 1;
  return true;
}

/// out[0..n) = the model's headings when `y` has the shape of n rows,
/// otherwise NaN for all n. Returns whether `y` was read. Never throws.
/// Row i's heading goes to out[i * stride].
inline bool copy_headings(const cv::Mat& y, std::size_t n, double* out, std::size_t stride = 1) noexcept {
  if (!is_heading_column(y, n)) {
    for (std::size_t i = 0; i < n; ++i) out[i * stride] = std::numeric_limits<double>::quiet_NaN();
    return false;
  }
  const float* v = y.ptr<float>();
  for (std::size_t i = 0; i < n; ++i) out[i * stride] = static_cast<double>(v[i]);
  return true;
}

}  // namespace confgate::predictors
