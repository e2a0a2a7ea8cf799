// Renders a simulator frame with OpenCV: textured floor seen through the
// ground-plane homography, wall above the horizon, the UGV as a shaded red
// cuboid with a dark front, a grey occluder, sensor noise and lens blur.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "confgate/vision/simulator.hpp"

namespace confgate::vision {

struct RenderConfig {
  double noise_sigma = 4.0;  // sensor noise [grey levels]
  double blur_sigma = 0.8;   // Gaussian blur [px], 0 = none
  std::uint64_t seed = 1;
};

class Renderer {
 public:
  Renderer(const CameraModel& nominal, const SimConfig& sim, const RenderConfig& config);
  /// The frame's image (BGR, camera size). Valid until the next call.
  const cv::Mat& render(const SimFrame& frame);

 private:
  void render_floor(const CameraModel& camera);
  RenderConfig config_;
  UgvSize ugv_;
  cv::Mat floor_texture_;       // top view of the arena floor
  cv::Matx33d floor_to_world_;  // texture pixel -> world metres (homogeneous, z = 0)
  cv::Mat floor_;               // floor as seen by the camera, cached per pose
  cv::Vec3d floor_pose_{1e9, 1e9, 1e9};
  cv::Mat image_;
  std::vector<cv::Mat> noise_plus_, noise_minus_;
  std::uint64_t frames_ = 0;
};

}  // namespace confgate::vision
