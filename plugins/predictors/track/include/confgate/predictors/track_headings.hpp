// What one stream's ground track says about the heading: the direction of
// its motion, and the oriented box's axis with its front told by that
// motion (or by continuity while the vehicle stands). The motion, oriented-
// box and fusion predictors are thin wrappers over this class.
#pragma once

#include <cmath>
#include <cstdint>

#include "confgate/predictors/track_parameters.hpp"
#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/heading_predictor.hpp"

namespace confgate::predictors {

#define CONFGATE_MIN_SPEED_PARAM                                                                                   \
  {"min_speed",                                                                                                    \
   CONFGATE_PARAM_NUMBER,                                                                                          \
   "0.5",                                                                                                          \
   "unit/s",                                                                                                       \
   "Slower than this (filtered speed), motion gives no heading (NaN) and cannot tell the box's front",             \
   0,                                                                                                              \
   1e9,                                                                                                            \
   CONFGATE_ROLE_PLAIN},                                                                                           \
      {"rear_axle_offset",                                                                                         \
       CONFGATE_PARAM_NUMBER,                                                                                      \
       "0",                                                                                                        \
       "unit",                                                                                                     \
       "Box centre to the axle the vehicle turns about (car-like: about 1.3 m; 0 for a vehicle that turns about "  \
       "its centre, e.g. differential drive): corrects the motion heading by the sideslip in turns",               \
       0,                                                                                                          \
       1e6,                                                                                                        \
       CONFGATE_ROLE_PLAIN},                                                                                       \
  {                                                                                                                \
    "turn_rate_tau", CONFGATE_PARAM_NUMBER, "0.5", "s", "Smoothing time of the turn rate the sideslip uses", 1e-6, \
        1e6, CONFGATE_ROLE_PLAIN                                                                                   \
  }

#define CONFGATE_ORIENTED_BOX_PARAMS                                                                              \
  {"angle_std",                                                                                                   \
   CONFGATE_PARAM_NUMBER,                                                                                         \
   "1",                                                                                                           \
   "deg",                                                                                                         \
   "Spread of the oriented box's long axis for a very elongated box; sigma = angle_std * e / (e - 1)",            \
   1e-9,                                                                                                          \
   180,                                                                                                           \
   CONFGATE_ROLE_PLAIN},                                                                                          \
      {"min_elongation",                                                                                          \
       CONFGATE_PARAM_NUMBER,                                                                                     \
       "1.05",                                                                                                    \
       "",                                                                                                        \
       "A box less elongated than this (long / short side) has no usable axis: no heading from it",               \
       1.000001,                                                                                                  \
       1e6,                                                                                                       \
       CONFGATE_ROLE_PLAIN},                                                                                      \
  {                                                                                                               \
    "front_frames", CONFGATE_PARAM_INTEGER, "5", "frames",                                                        \
        "Frames in a row the motion must point to one end of the box (moving, direction sigma <= 20 deg) before " \
        "that end is the front",                                                                                  \
        1, 1e6, CONFGATE_ROLE_PLAIN                                                                               \
  }

class TrackHeadings {
 public:
  /// Reads the map, track and min_speed parameters; with_box also angle_std
  /// and min_elongation.
  void configure(const sdk::ParameterSet& p, bool with_box) {
    map_ = ground_map_of(p);
    track_.configure(track_settings_of(p));
    min_speed_ = p.number("min_speed");
    rear_axle_offset_ = p.number("rear_axle_offset");
    turn_rate_tau_ = p.number("turn_rate_tau");
    nominal_dt_ = p.number("nominal_dt");
    if (with_box) {
      angle_std_ = p.number("angle_std");
      min_elongation_ = p.number("min_elongation");
      front_frames_ = p.integer("front_frames");
    }
  }
  void reset() noexcept {
    track_.reset();
    resolved_ = false;
    votes_ = 0;
    turning_known_ = false;
    turn_rate_ = 0.0;
  }

  /// Feeds the frame's box centre to the track; false when it has no
  /// ground point (on or beyond the horizon of the homography).
  bool update(const sdk::PredictionContext& f) noexcept {
    on_ground_ = map_.ground(f.box.cx, f.box.cy, x_, y_);
    if (!on_ground_) return false;
    track_.update(x_, y_, f.dt);
    // The turn rate: the filtered direction's change, smoothed over turn_rate_tau.
    const double dt = f.dt == f.dt ? f.dt : nominal_dt_;
    if (moving() && dt > 0.0) {
      const double direction = track_.direction();
      if (turning_known_) {
        const double rate = std::remainder(direction - last_direction_, 2.0 * M_PI) / dt;
        turn_rate_ += dt / (turn_rate_tau_ + dt) * (rate - turn_rate_);
      } else {
        turn_rate_ = 0.0;
      }
      last_direction_ = direction;
      turning_known_ = true;
    } else {
      turning_known_ = false;
    }
    return true;
  }

  bool moving() const noexcept { return on_ground_ && track_.updates() >= 2 && track_.speed() >= min_speed_; }
  double speed() const noexcept { return track_.started() ? track_.speed() : 0.0; }

  /// The filtered velocity's direction and spread [deg]; NaN when not moving.
  /// With rear_axle_offset d, the body's heading: a car-like vehicle turns
  /// about its rear axle, so its box centre moves at the sideslip angle
  /// atan(turn rate * d / speed) off its axis; half of that correction is
  /// added to the spread (the turn rate is an estimate too).
  sdk::HeadingEstimate motion() const noexcept {
    if (!moving()) return {};
    const double sideslip = std::atan2(turn_rate_ * rear_axle_offset_, track_.speed());
    const double spread = std::hypot(track_.direction_std(), 0.5 * sideslip);
    return {(track_.direction() - sideslip) * kDeg, spread * kDeg};
  }

  /// The oriented box's heading [deg]; NaN without a usable box or before
  /// its front is known.
  sdk::HeadingEstimate oriented(const sdk::PredictionContext& f) noexcept {
    const double e = f.box_elongation;
    if (!on_ground_ || !std::isfinite(f.box_angle) || !(e >= min_elongation_)) return {};
    const double axis = map_.ground_direction(f.box.cx, f.box.cy, f.box_angle / kDeg) * kDeg;
    const auto nearer = [axis](double reference) {
      return std::fabs(sdk::wrap_deg(axis - reference)) <= 90.0 ? sdk::wrap_deg(axis) : sdk::wrap_deg(axis + 180.0);
    };
    // The front is where the vehicle goes, once the motion has said so on
    // front_frames frames in a row with a direction it is sure of: one
    // noisy velocity on a standing vehicle must not turn it around.
    if (moving() && track_.direction_std() * kDeg <= kFrontDirectionStdDeg) {
      const double by_motion = nearer(track_.direction() * kDeg);
      const bool same = votes_ > 0 && std::fabs(sdk::wrap_deg(by_motion - voted_)) <= 90.0;
      votes_ = same ? votes_ + 1 : 1;
      voted_ = by_motion;
      if (votes_ >= front_frames_) {
        last_oriented_ = by_motion;
        resolved_ = true;
      } else if (resolved_) {
        last_oriented_ = nearer(last_oriented_);
      }
    } else if (resolved_) {
      last_oriented_ = nearer(last_oriented_);  // standing or slow: the end nearer the last heading
    }
    if (!resolved_) return {};  // which end is the front cannot be known yet
    return {last_oriented_, angle_std_ * e / (e - 1.0)};
  }

 private:
  static constexpr double kDeg = 180.0 / M_PI;
  GroundMap map_;
  GroundTrack track_;
  double min_speed_ = 0.5, angle_std_ = 1.0, min_elongation_ = 1.05;
  static constexpr double kFrontDirectionStdDeg = 20.0;
  double rear_axle_offset_ = 0.0, turn_rate_tau_ = 0.5, nominal_dt_ = 1.0 / 30;
  double turn_rate_ = 0.0, last_direction_ = 0.0;  // [rad/s], [rad]
  bool turning_known_ = false;
  std::int64_t front_frames_ = 5, votes_ = 0;
  double voted_ = 0.0;
  double x_ = 0.0, y_ = 0.0;
  bool on_ground_ = false, resolved_ = false;
  double last_oriented_ = 0.0;
};

/// Inverse-variance mean on the circle [deg]: weights 1 / sigma^2, the mean
/// direction of the weighted unit vectors, sigma 1 / sqrt(sum of weights).
/// NaN headings are skipped; NaN when all are.
inline sdk::HeadingEstimate fuse_on_circle(const sdk::HeadingEstimate* estimates, std::size_t n) noexcept {
  constexpr double kRad = M_PI / 180.0;
  double s = 0.0, c = 0.0, weights = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& e = estimates[i];
    if (!std::isfinite(e.heading) || !(e.sigma > 0.0) || !std::isfinite(e.sigma)) continue;
    const double w = 1.0 / (e.sigma * e.sigma);
    s += w * std::sin(e.heading * kRad);
    c += w * std::cos(e.heading * kRad);
    weights += w;
  }
  if (!(weights > 0.0) || (s == 0.0 && c == 0.0)) return {};
  return {std::atan2(s, c) / kRad, 1.0 / std::sqrt(weights)};
}

}  // namespace confgate::predictors
