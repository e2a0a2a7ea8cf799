// The UGV as a box on the ground and its image-space bounding box.
#pragma once

#include <array>

#include <opencv2/core.hpp>

#include "confgate/vision/camera_model.hpp"

namespace confgate::vision {

struct UgvPose {
  double x = 0.0, y = 0.0;   // centre on the ground [m]
  double heading_deg = 0.0;  // direction of travel
};

struct UgvSize {
  double length = 0.7, width = 0.5, height = 0.4;  // [m]
};

/// Eight corners in world coordinates: 0-3 bottom (front-left, front-right,
/// rear-right, rear-left), 4-7 the same on top.
std::array<cv::Point3d, 8> ugv_corners(const UgvPose& pose, const UgvSize& size);

struct BoxPx {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;
  double width() const { return x2 - x1; }
  double height() const { return y2 - y1; }
};

struct Projection {
  bool in_front = false;                 // every corner in front of the camera
  std::array<cv::Point2d, 8> corners{};  // projected with cv::projectPoints
  BoxPx box;                             // min/max of the corners, unclipped
};

Projection project_ugv(const CameraModel& camera, const UgvPose& pose, const UgvSize& size);

/// Clips a box to the image; false when nothing of it is visible.
bool clip_to_image(BoxPx& box, int width, int height);

}  // namespace confgate::vision
