// Plugin family: a heading predictor maps what the camera sees of the UGV in
// one frame of one stream (the box, its orientation when known, the time) to
// a heading and how sure it is of it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>

#include "confgate/sdk/parameters.hpp"

namespace confgate::sdk {

/// Normalised bounding-box features (see Observation for their meaning).
struct BoxFeatures {
  double cx = 0.0;
  double cy = 0.0;
  double area = 0.0;
  double aspect_ratio = 0.0;
};

/// Marks an unknown stamp in PredictionContext::stamp_ns.
inline constexpr std::int64_t kUnknownStamp = std::numeric_limits<std::int64_t>::min();

/// One frame of the predictor's stream, in the stream's order.
struct PredictionContext {
  BoxFeatures box;                                                   // first: batch kernels stride over it
  double box_angle = std::numeric_limits<double>::quiet_NaN();       // oriented box: long axis [deg], [-90, 90)
  double box_elongation = std::numeric_limits<double>::quiet_NaN();  // oriented box: long / short side
  double score = std::numeric_limits<double>::quiet_NaN();           // detector score
  /// Seconds since the stream's previous frame given to this predictor;
  /// NaN for the first frame after reset() and when stamps are unknown.
  double dt = std::numeric_limits<double>::quiet_NaN();
  std::int64_t stamp_ns = kUnknownStamp;  // capture time, integer nanoseconds
  std::int64_t frame = 0;
  std::string_view stream;  // the stream's name; valid during the call only
};

/// A heading [deg] (need not be wrapped; the engine wraps it) and its
/// standard deviation [deg]. heading NaN: the predictor cannot know the
/// heading on this frame (the gate HOLDs with NO_HEADING); +-infinity or a
/// value beyond the gate's prediction limit: a fault (PLUGIN_FAULT). sigma
/// NaN: the predictor gives no uncertainty.
struct HeadingEstimate {
  double heading = std::numeric_limits<double>::quiet_NaN();
  double sigma = std::numeric_limits<double>::quiet_NaN();
};

/// One instance serves one stream (like a proxy): per-stream state (a
/// track filter) lives in the instance, and frames arrive in the stream's
/// order. configure() runs once, off the hot path, and may throw
/// ConfigError naming the file or parameter.
///
/// Hot-path contract (the same for every family): predict() neither throws
/// nor allocates. An infinite or out-of-range heading, or a throw (wrapped
/// runtimes such as OpenCV DNN might), is a fault: counted, and the frame
/// HOLDs with PLUGIN_FAULT.
class HeadingPredictor {
 public:
  virtual ~HeadingPredictor() = default;
  virtual void configure(const ParameterSet& parameters) = 0;
  /// Forget the stream's history, as if no frame had been seen.
  virtual void reset() noexcept {}
  virtual HeadingEstimate predict(const PredictionContext& frame) = 0;
  /// Consecutive frames of the stream at once (out.size() == in.size());
  /// batch runtimes (ONNX, the ANN's kernels) are much faster this way.
  /// Must equal predict() on each frame in order. Default: predict() per frame.
  virtual void predict_batch(std::span<const PredictionContext> in, std::span<HeadingEstimate> out) {
    for (std::size_t i = 0; i < in.size(); ++i) out[i] = predict(in[i]);
  }
};

}  // namespace confgate::sdk
