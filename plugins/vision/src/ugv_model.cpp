#include "confgate/vision/ugv_model.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

namespace confgate::vision {

std::array<cv::Point3d, 8> ugv_corners(const UgvPose& pose, const UgvSize& size) {
  const double h = pose.heading_deg * M_PI / 180.0;
  const cv::Point2d f(std::cos(h), std::sin(h)), l(-std::sin(h), std::cos(h));
  const double a = size.length / 2, b = size.width / 2;
  const cv::Point2d c(pose.x, pose.y);
  const cv::Point2d base[4] = {c + a * f + b * l, c + a * f - b * l, c - a * f - b * l, c - a * f + b * l};
  std::array<cv::Point3d, 8> out;
  for (int i = 0; i < 4; ++i) {
    out[i] = {base[i].x, base[i].y, 0.0};
    out[i + 4] = {base[i].x, base[i].y, size.height};
  }
  return out;
}

Projection project_ugv(const CameraModel& camera, const UgvPose& pose, const UgvSize& size) {
  Projection p;
  const auto corners = ugv_corners(pose, size);
  const cv::Matx33d R = camera.rotation();
  const cv::Vec3d t = camera.translation();
  p.in_front = true;
  for (const auto& c : corners) p.in_front &= (R * cv::Vec3d(c.x, c.y, c.z) + t)[2] > 0.05;
  if (!p.in_front) return p;
  cv::Vec3d rvec;
  cv::Rodrigues(cv::Mat(R), rvec);
  std::vector<cv::Point3d> object(corners.begin(), corners.end());
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, rvec, t, camera.intrinsics(), cv::noArray(), image);
  p.box = {image[0].x, image[0].y, image[0].x, image[0].y};
  for (int i = 0; i < 8; ++i) {
    p.corners[i] = image[i];
    p.box.x1 = std::min(p.box.x1, image[i].x);
    p.box.y1 = std::min(p.box.y1, image[i].y);
    p.box.x2 = std::max(p.box.x2, image[i].x);
    p.box.y2 = std::max(p.box.y2, image[i].y);
  }
  return p;
}

bool clip_to_image(BoxPx& box, int width, int height) {
  box.x1 = std::clamp(box.x1, 0.0, static_cast<double>(width));
  box.x2 = std::clamp(box.x2, 0.0, static_cast<double>(width));
  box.y1 = std::clamp(box.y1, 0.0, static_cast<double>(height));
  box.y2 = std::clamp(box.y2, 0.0, static_cast<double>(height));
  return box.x2 - box.x1 >= 1.0 && box.y2 - box.y1 >= 1.0;
}

}  // namespace confgate::vision
