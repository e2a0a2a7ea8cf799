#include "confgate/vision/detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace confgate::vision {
namespace {

PixelDetection largest_blob(const cv::Mat& mask, double min_area_px) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  PixelDetection best;
  double best_area = min_area_px;
  for (const auto& c : contours) {
    const double area = cv::contourArea(c);
    if (area < best_area) continue;
    best_area = area;
    const cv::Rect r = cv::boundingRect(c);
    best.found = true;
    best.box = {static_cast<double>(r.x), static_cast<double>(r.y), static_cast<double>(r.x + r.width),
                static_cast<double>(r.y + r.height)};
    best.score = area / std::max(1.0, static_cast<double>(r.area()));
    // The oriented box: the blob's minimum-area rectangle, its longer edge the axis.
    cv::Point2f corner[4];
    cv::minAreaRect(c).points(corner);
    const cv::Point2f a = corner[1] - corner[0], b = corner[2] - corner[1];
    const double la = std::hypot(a.x, a.y), lb = std::hypot(b.x, b.y);
    const cv::Point2f along = la >= lb ? a : b;
    if (std::min(la, lb) >= 1.0) {
      double angle = std::atan2(static_cast<double>(along.y), static_cast<double>(along.x)) * 180.0 / M_PI;
      angle = std::fmod(angle + 90.0, 180.0);  // the undirected axis, in [-90, 90)
      if (angle < 0.0) angle += 180.0;
      best.box_angle = angle - 90.0 >= 90.0 ? -90.0 : angle - 90.0;
      best.box_elongation = std::max(la, lb) / std::min(la, lb);
    } else {
      best.box_angle = best.box_elongation = std::numeric_limits<double>::quiet_NaN();
    }
  }
  return best;
}

}  // namespace

void apply(const PixelDetection& found, sdk::Detection& out) noexcept {
  out.detected = found.found;
  out.x1 = found.box.x1;
  out.y1 = found.box.y1;
  out.x2 = found.box.x2;
  out.y2 = found.box.y2;
  out.score = found.found ? found.score : std::numeric_limits<double>::quiet_NaN();
  out.box_angle = found.found ? found.box_angle : std::numeric_limits<double>::quiet_NaN();
  out.box_elongation = found.found ? found.box_elongation : std::numeric_limits<double>::quiet_NaN();
}

sdk::ImageView view_of(const cv::Mat& bgr) noexcept {
  return {bgr.data, bgr.cols, bgr.rows, static_cast<std::int32_t>(bgr.step[0])};
}

PixelDetection ColorBlobDetector::detect(const cv::Mat& bgr) {
  cv::cvtColor(bgr, hsv_, cv::COLOR_BGR2HSV);
  const double lo = config_.hue_center - config_.hue_width, hi = config_.hue_center + config_.hue_width;
  cv::inRange(hsv_, cv::Scalar(std::max(lo, 0.0), config_.min_saturation, config_.min_value),
              cv::Scalar(std::min(hi, 180.0), 255, 255), mask_);
  // Hue wraps at 180: add the other end when the range crosses it.
  if (lo < 0.0 || hi > 180.0) {
    const double a = lo < 0.0 ? lo + 180.0 : 0.0, b = hi > 180.0 ? hi - 180.0 : 180.0;
    cv::inRange(hsv_, cv::Scalar(lo < 0.0 ? a : 0.0, config_.min_saturation, config_.min_value),
                cv::Scalar(hi > 180.0 ? b : 180.0, 255, 255), mask2_);
    cv::bitwise_or(mask_, mask2_, mask_);
  }
  return largest_blob(mask_, config_.min_area_px);
}

BackgroundDetector::BackgroundDetector(double min_area_px)
    : model_(cv::createBackgroundSubtractorMOG2(200, 25.0, false)), min_area_px_(min_area_px) {}

PixelDetection BackgroundDetector::detect(const cv::Mat& bgr) {
  model_->apply(bgr, mask_);
  cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  return largest_blob(mask_, min_area_px_);
}

}  // namespace confgate::vision
