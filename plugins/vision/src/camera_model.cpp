#include "confgate/vision/camera_model.hpp"

#include <cmath>

#include "confgate/sdk/angles.hpp"

namespace confgate::vision {
namespace {
constexpr double kDeg = M_PI / 180.0;
}

cv::Matx33d CameraModel::rotation() const {
  const double psi = yaw_deg * kDeg, theta = pitch_deg * kDeg;
  const cv::Vec3d forward(std::cos(psi) * std::cos(theta), std::sin(psi) * std::cos(theta), -std::sin(theta));
  const cv::Vec3d right(std::sin(psi), -std::cos(psi), 0.0);
  const cv::Vec3d down = forward.cross(right);
  return {right[0], right[1], right[2], down[0], down[1], down[2], forward[0], forward[1], forward[2]};
}

double CameraModel::horizon_row() const { return cy - fy * std::tan(pitch_deg * kDeg); }

double CameraModel::bearing_of_pixel(double u, double v) const {
  const cv::Vec3d ray_camera((u - cx) / fx, (v - cy) / fy, 1.0);
  const cv::Vec3d ray_world = rotation().t() * ray_camera;
  return sdk::wrap_deg(std::atan2(ray_world[1], ray_world[0]) / kDeg);
}

cv::Matx33d CameraModel::ground_homography() const {
  // Ground (x, y, z = 0) to image: K [r1 r2 t], r1 r2 the rotation's first two columns.
  const cv::Matx33d r = rotation();
  const cv::Vec3d t = translation();
  const cv::Matx33d to_image =
      intrinsics() * cv::Matx33d(r(0, 0), r(0, 1), t[0], r(1, 0), r(1, 1), t[1], r(2, 0), r(2, 1), t[2]);
  const cv::Matx33d to_ground = to_image.inv();
  // Scaled so a pixel on the ground in view (the bottom row's centre) has w > 0.
  const cv::Vec3d bottom = to_ground * cv::Vec3d(cx, height - 1.0, 1.0);
  return to_ground * ((bottom[2] > 0 ? 1.0 : -1.0) / std::fabs(to_ground(2, 2)));
}

double bearing_deg(const cv::Vec3d& from, double to_x, double to_y) {
  return sdk::wrap_deg(std::atan2(to_y - from[1], to_x - from[0]) / kDeg);
}

}  // namespace confgate::vision
