// Pinhole camera on the UAV, looking forward and tilted down; world frame
// x east, y north, z up, headings counter-clockwise from +x in degrees.
#pragma once

#include <opencv2/core.hpp>

namespace confgate::vision {

struct CameraModel {
  double fx = 500.0, fy = 500.0;      // focal lengths [px]
  double cx = 320.0, cy = 320.0;      // principal point [px]
  int width = 640, height = 640;      // image size [px]
  double yaw_deg = 90.0;              // world heading of the optical axis
  double pitch_deg = 25.0;            // downward tilt of the optical axis
  cv::Vec3d position{0.0, 0.0, 1.2};  // camera centre [m]

  /// World-to-camera rotation (rows: camera x right, y down, z forward).
  cv::Matx33d rotation() const;
  /// t such that X_camera = R X_world + t.
  cv::Vec3d translation() const { return -(rotation() * position); }
  cv::Matx33d intrinsics() const { return {fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0}; }
  /// Image row of the horizon (roll is zero, so it is horizontal).
  double horizon_row() const;
  /// World heading of the ray through pixel (u, v) projected on the ground plane.
  double bearing_of_pixel(double u, double v) const;
  /// Image [px] to the ground plane z = 0 [m] (x east, y north), scaled so
  /// its last entry is +-1 and pixels of the ground in view have w > 0
  /// (those above the horizon w < 0): the motion predictors' `homography`.
  cv::Matx33d ground_homography() const;
};

/// Bearing from the camera to a world point, in degrees.
double bearing_deg(const cv::Vec3d& from, double to_x, double to_y);

}  // namespace confgate::vision
