// Plugin family: the fixed heading predictor f: [cx, cy, area, aspect_ratio] -> heading.
#pragma once

#include <cstddef>
#include <span>

#include "confgate/sdk/parameters.hpp"

namespace confgate::sdk {

/// Normalised bounding-box features (see Observation for their meaning).
struct BoxFeatures {
  double cx = 0.0;
  double cy = 0.0;
  double area = 0.0;
  double aspect_ratio = 0.0;
};

/// configure() loads the model (may throw ConfigError naming the file).
///
/// Hot-path contract (the same for every family): predict() neither throws
/// nor allocates, and reports "cannot predict" in-band by returning NaN. A
/// throw (wrapped runtimes such as OpenCV DNN might) is a fault: counted,
/// and handled like NaN for that frame (HOLD, PLUGIN_FAULT). The heading
/// need not be wrapped; the engine wraps it.
class HeadingPredictor {
 public:
  virtual ~HeadingPredictor() = default;
  virtual void configure(const ParameterSet& parameters) = 0;
  virtual double predict(const BoxFeatures& features) = 0;
  /// Many frames at once (out.size() == in.size()); batch runtimes (ONNX) are
  /// much faster this way. Default: predict() per frame.
  virtual void predict_batch(std::span<const BoxFeatures> in, std::span<double> out) {
    for (std::size_t i = 0; i < in.size(); ++i) out[i] = predict(in[i]);
  }
};

}  // namespace confgate::sdk
