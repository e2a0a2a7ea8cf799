#include "frame_renderer.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

// A compass in the corner: ground truth green, prediction yellow, issued cyan.
void draw_overlay(cv::Mat& img, const confgate_render_request& r) {
  const auto& d = *r.detection;
  if (d.detected) cv::rectangle(img, cv::Point2d(d.x1, d.y1), cv::Point2d(d.x2, d.y2), cv::Scalar(0, 255, 0), 2);
  const cv::Point c(60, img.rows - 60);
  cv::circle(img, c, 48, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  const auto arrow = [&](double deg, const cv::Scalar& colour) {
    if (!std::isfinite(deg)) return;
    const double a = deg * M_PI / 180.0;  // world heading, counter-clockwise from +x (east = right)
    cv::arrowedLine(img, c, c + cv::Point(static_cast<int>(45 * std::cos(a)), static_cast<int>(-45 * std::sin(a))),
                    colour, 2, cv::LINE_AA, 0, 0.2);
  };
  arrow(d.theta_gt, cv::Scalar(0, 220, 0));
  arrow(r.theta_hat, cv::Scalar(0, 220, 255));
  std::string text = "frame " + std::to_string(d.frame);
  if (r.has_decision) {
    arrow(r.command, cv::Scalar(255, 255, 0));
    text += r.executed ? "  EXECUTE" : "  HOLD h=" + std::to_string(r.hold_count);
  }
  if (!d.detected) text += "  no detection";
  cv::putText(img, text, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) int confgate_render_frame(const confgate_render_request* r,
                                                                            char* error, std::size_t error_size) {
  try {
    cv::Mat img;
    if (r->image && r->image->data) {
      img = cv::Mat(r->image->height, r->image->width, CV_8UC3, const_cast<std::uint8_t*>(r->image->data),
                    static_cast<std::size_t>(r->image->stride))
                .clone();
    } else {
      img = cv::Mat(r->detection->image_height, r->detection->image_width, CV_8UC3, cv::Scalar(60, 60, 60));
    }
    draw_overlay(img, *r);
    if (!cv::imwrite(r->file, img)) throw std::runtime_error(std::string("cannot write ") + r->file);
    return 0;
  } catch (const std::exception& e) {
    std::snprintf(error, error_size, "%s", e.what());
    return 1;
  }
}
