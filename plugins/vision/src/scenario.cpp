#include "confgate/vision/scenario.hpp"

#include <cmath>
#include <stdexcept>

#include "confgate/sdk/angles.hpp"

namespace confgate::vision {
namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kTourSegment = 50.0;  // seconds per pattern in the tour (12,000 frames = each pattern twice)
}  // namespace

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> names = {"loop", "figure8", "stop_and_go", "approach_retreat", "tour"};
  return names;
}

cv::Vec2d arena_centre(const CameraModel& camera) {
  const double psi = camera.yaw_deg * kDeg;
  return cv::Vec2d(camera.position[0], camera.position[1]) + kArenaDepth * cv::Vec2d(std::cos(psi), std::sin(psi));
}

Scenario::Scenario(const std::string& name, const CameraModel& camera, double fps, double speed_mps)
    : name_(name), fps_(fps), speed_(speed_mps) {
  const auto& names = scenario_names();
  pattern_ = -1;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) pattern_ = static_cast<int>(i);
  if (pattern_ < 0) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scenario '" + name + "'; known: " + list);
  }
  if (!(fps > 0.0) || !(speed_mps > 0.0)) throw std::invalid_argument("fps and UGV speed must be positive");
  const double psi = camera.yaw_deg * kDeg;
  forward_ = {std::cos(psi), std::sin(psi)};
  left_ = {-std::sin(psi), std::cos(psi)};
  centre_ = arena_centre(camera);
}

UgvPose Scenario::pattern(int which, double t) const {
  // Each pattern gives a position p(t) in (lateral, depth) metres around the
  // centre; the heading is the direction of travel (finite difference).
  const auto position = [&](double s) -> cv::Vec2d {
    switch (which) {
      case 0: {  // loop: circle of radius 0.6 m
        const double r = 0.6, w = speed_ / r;
        return {r * std::cos(w * s), r * std::sin(w * s)};
      }
      case 1: {  // figure-eight (Gerono lemniscate), 0.8 m half-width
        const double a = 0.8, w = speed_ / (1.6 * a);
        return {a * std::sin(w * s), 0.5 * a * std::sin(2.0 * w * s)};
      }
      case 2: {  // stop-and-go: lateral sweep +-1.0 m, 4 s stops at the ends
        const double span = 2.0, move = span / speed_, stop = 4.0, period = 2.0 * (move + stop);
        const double phase = std::fmod(s, period);
        double x;
        if (phase < move)
          x = -1.0 + speed_ * phase;
        else if (phase < move + stop)
          x = 1.0;
        else if (phase < 2 * move + stop)
          x = 1.0 - speed_ * (phase - move - stop);
        else
          x = -1.0;
        return {x, 0.3 * std::sin(2.0 * M_PI * s / period)};
      }
      default: {  // approach/retreat: depth 1.8 m .. 5.0 m with a slow lateral weave
        const double near = 1.8 - kArenaDepth, far = 5.0 - kArenaDepth, period = 2.0 * (far - near) / speed_;
        const double phase = std::fmod(s, period) / period;
        const double d = phase < 0.5 ? near + (far - near) * 2.0 * phase : far - (far - near) * (2.0 * phase - 1.0);
        return {0.4 * std::sin(2.0 * M_PI * s / 37.0), d};
      }
    }
  };
  const cv::Vec2d p = position(t);
  cv::Vec2d v = position(t + 0.05) - position(t - 0.05);
  const cv::Vec2d world = centre_ + p[0] * (-1.0) * left_ + p[1] * forward_;  // +lateral = to the camera's right
  const cv::Vec2d world_v = v[0] * (-1.0) * left_ + v[1] * forward_;
  UgvPose pose;
  pose.x = world[0];
  pose.y = world[1];
  // A stopped UGV keeps the heading it had: look back until it moves.
  double back = 0.05;
  while (cv::norm(world_v) < 1e-9 && back < 10.0) {
    back *= 2.0;
    v = position(t) - position(t - back);
    const cv::Vec2d wv = v[0] * (-1.0) * left_ + v[1] * forward_;
    if (cv::norm(wv) > 1e-9) {
      pose.heading_deg = sdk::wrap_deg(std::atan2(wv[1], wv[0]) / kDeg);
      return pose;
    }
  }
  pose.heading_deg = sdk::wrap_deg(std::atan2(world_v[1], world_v[0]) / kDeg);
  return pose;
}

UgvPose Scenario::ugv_at(std::int64_t frame) const {
  const double t = static_cast<double>(frame) / fps_;
  if (pattern_ < 4) return pattern(pattern_, t);
  const int segment = static_cast<int>(t / kTourSegment) % 4;
  return pattern(segment, std::fmod(t, kTourSegment));
}

}  // namespace confgate::vision
