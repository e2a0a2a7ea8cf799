// The closed loop's UAV on a path with turns: it flies to hold the UGV at a
// set-point bearing and distance, and the set-point bearing turns on a
// seeded schedule, so the UGV (steered to the bearing it is seen at) drives a
// path with turns. The UAV translates only (yaw, tilt and height stay), so a
// predictor that maps image position to bearing stays valid while it flies.
//
//   theta*(t): every turn_every_s a new offset from the camera's yaw, on the
//              other side of it from the last, |offset| uniform in
//              [max_offset / 4, max_offset]; theta* slews to it at turn_rate
//   set point: c*(t) = p_ugv(t) - r [cos theta*(t), sin theta*(t)], r = the
//              trial's starting distance
//   UAV:       c_{k+1} = c_k + (c* - c_k)(1 - exp(-dt / tau_uav))   (position control lag)
//
// With kind "straight" the UAV hovers where it starts: the UGV drives along
// the line of sight, as from a fixed camera.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "confgate/sdk/angles.hpp"

namespace confgate::evaluation {

struct PathSettings {
  std::string kind = "turns";           // turns | straight
  double turn_every_s = 5.0;            // a new target bearing this often
  double max_offset_deg = 20.0;         // largest target offset from the camera's yaw
  double turn_rate_deg_s = 15.0;        // the target bearing's slew rate
  double follow_time_constant_s = 1.0;  // the UAV's position lag
};

class FollowingUav {
 public:
  FollowingUav(const PathSettings& settings, double dt, std::uint64_t seed)
      : settings_(settings),
        dt_(dt),
        gain_(-std::expm1(-dt / settings.follow_time_constant_s)),
        turns_(settings.kind == "turns"),
        state_(seed) {}

  /// Starts the trial: the UAV at `camera`, the UGV at `ugv`; the target
  /// bearing is where the UGV is seen now.
  void reset(const Eigen::Vector2d& camera, const Eigen::Vector2d& ugv, double camera_yaw_deg) {
    camera_ = camera;
    yaw_ = camera_yaw_deg;
    const Eigen::Vector2d sight = ugv - camera;
    distance_ = sight.norm();
    bearing_ = std::atan2(sight.y(), sight.x()) * 180.0 / M_PI;
    goal_ = bearing_;
    frames_ = 0;
  }

  /// One frame later, the UGV at `ugv`: the target bearing turns, the UAV moves towards its set point.
  void step(const Eigen::Vector2d& ugv) {
    if (!turns_) return;
    ++frames_;
    const auto period = std::max<std::int64_t>(1, std::llround(settings_.turn_every_s / dt_));
    if (frames_ % period == 0) {
      const double side = sdk::wrap_deg(goal_ - yaw_) > 0.0 ? -1.0 : 1.0;  // turn to the other side
      goal_ = yaw_ + side * settings_.max_offset_deg * (0.25 + 0.75 * uniform());
    }
    const double step = settings_.turn_rate_deg_s * dt_;
    bearing_ += std::clamp(sdk::wrap_deg(goal_ - bearing_), -step, step);
    const double b = bearing_ * M_PI / 180.0;
    const Eigen::Vector2d set_point = ugv - distance_ * Eigen::Vector2d(std::cos(b), std::sin(b));
    camera_ += (set_point - camera_) * gain_;
  }

  const Eigen::Vector2d& position() const noexcept { return camera_; }
  double target_bearing_deg() const noexcept { return sdk::wrap_deg(bearing_); }

 private:
  double uniform() {  // splitmix64: the same turns on every platform
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }

  PathSettings settings_;
  double dt_, gain_;
  bool turns_;
  std::uint64_t state_;
  Eigen::Vector2d camera_ = Eigen::Vector2d::Zero();
  double yaw_ = 0, distance_ = 0, bearing_ = 0, goal_ = 0;
  std::int64_t frames_ = 0;
};

}  // namespace confgate::evaluation
