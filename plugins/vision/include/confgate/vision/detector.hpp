// Detectors that find the UGV's bounding box in pixels.
#pragma once

#include <limits>

#include <memory>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include "confgate/sdk/detection_source.hpp"
#include "confgate/vision/ugv_model.hpp"

namespace confgate::vision {

struct PixelDetection {
  bool found = false;
  BoxPx box;
  double score = 0.0;  // fraction of the box covered by the blob
  /// The blob's minimum-area rectangle: long axis [deg, -90..90, image axes]
  /// and long / short side; NaN for a blob under a pixel wide.
  double box_angle = std::numeric_limits<double>::quiet_NaN();
  double box_elongation = std::numeric_limits<double>::quiet_NaN();
};

/// Copies a pixel detection's box and score into a Detection (frame, stamp,
/// size and ground truth are the caller's).
void apply(const PixelDetection& found, sdk::Detection& out) noexcept;

/// A non-owning view of a BGR frame for DetectionSource::image().
sdk::ImageView view_of(const cv::Mat& bgr) noexcept;

/// Colour threshold in HSV + external contours; the largest blob wins.
struct ColorDetectorConfig {
  double hue_center = 0.0;     // OpenCV hue, 0..180 (0 = red)
  double hue_width = 12.0;     // +- around the centre, wrapping at 180
  double min_saturation = 90;  // 0..255
  double min_value = 50;       // 0..255
  double min_area_px = 40;     // smaller blobs are noise
};

class ColorBlobDetector {
 public:
  explicit ColorBlobDetector(ColorDetectorConfig config = {}) : config_(config) {}
  PixelDetection detect(const cv::Mat& bgr);

 private:
  ColorDetectorConfig config_;
  cv::Mat hsv_, mask_, mask2_;
};

/// MOG2 background subtraction for a static camera; the largest moving blob wins.
class BackgroundDetector {
 public:
  explicit BackgroundDetector(double min_area_px = 40);
  PixelDetection detect(const cv::Mat& bgr);

 private:
  cv::Ptr<cv::BackgroundSubtractorMOG2> model_;
  double min_area_px_;
  cv::Mat mask_;
};

}  // namespace confgate::vision
