// Scripted UGV paths in front of a hovering UAV.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "confgate/vision/camera_model.hpp"
#include "confgate/vision/ugv_model.hpp"

namespace confgate::vision {

/// loop, figure8, stop_and_go, approach_retreat, and tour (each of the four
/// in turn, 50 s apiece, repeating; the embedded default).
const std::vector<std::string>& scenario_names();

/// Distance of the arena centre in front of the UAV [m].
inline constexpr double kArenaDepth = 2.6;
/// World (x, y) of the arena centre for a camera's nominal pose.
cv::Vec2d arena_centre(const CameraModel& camera);

class Scenario {
 public:
  /// Throws std::invalid_argument naming the known scenarios.
  Scenario(const std::string& name, const CameraModel& camera, double fps, double speed_mps);
  UgvPose ugv_at(std::int64_t frame) const;
  const std::string& name() const noexcept { return name_; }

 private:
  UgvPose pattern(int which, double t) const;
  std::string name_;
  int pattern_ = 0;  // 0..3, or 4 for the tour
  double fps_;
  double speed_;
  cv::Vec2d centre_, forward_, left_;
};

}  // namespace confgate::vision
