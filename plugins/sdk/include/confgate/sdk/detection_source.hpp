// Plugin family: where bounding boxes come from (a simulator, a camera, footage).
#pragma once

#include <cstdint>
#include <limits>

#include "confgate/sdk/parameters.hpp"

namespace confgate::sdk {

/// One camera frame's detection of the UGV, in pixels.
struct Detection {
  std::int64_t frame = 0;
  double stamp = std::numeric_limits<double>::quiet_NaN();     // [s]
  bool detected = false;                                       // false: no box this frame (dropout, target not found)
  double x1 = 0.0, y1 = 0.0, x2 = 0.0, y2 = 0.0;               // box corners [px], x1 < x2, y1 < y2
  std::int32_t image_width = 0, image_height = 0;              // [px]
  double score = std::numeric_limits<double>::quiet_NaN();     // detector confidence in [0, 1]
  double theta_gt = std::numeric_limits<double>::quiet_NaN();  // ground-truth heading [deg], NaN if unknown
  /// The oriented box when the detector finds one (x1..y2 then bound it):
  /// long axis in image axes [deg, -90..90), long side / short side. NaN: none.
  double box_angle = std::numeric_limits<double>::quiet_NaN();
  double box_elongation = std::numeric_limits<double>::quiet_NaN();
};

/// A view of the last frame's pixels (8-bit BGR, row stride in bytes).
struct ImageView {
  const std::uint8_t* data = nullptr;
  std::int32_t width = 0, height = 0, stride = 0;
};

enum class SourceStatus : std::uint8_t { kFrame, kEnd, kError };

/// configure() opens the source (may throw ConfigError).
///
/// Hot-path contract (the same for every family): next() does not throw,
/// and reports failure in-band: kError, with the reason in error_message().
/// A throw is handled as that kError (the stream ends with the exception's
/// message as the error).
class DetectionSource {
 public:
  virtual ~DetectionSource() = default;
  virtual void configure(const ParameterSet& parameters) = 0;
  virtual SourceStatus next(Detection& out) = 0;
  virtual const char* error_message() const noexcept { return ""; }
  /// The pixels behind the last detection, for sources that have them.
  virtual bool image(ImageView& out) const noexcept {
    (void)out;
    return false;
  }
};

}  // namespace confgate::sdk
