// From a pixel box to the predictor's normalised features.
#pragma once

#include <algorithm>
#include <cmath>

#include "confgate/sdk/detection_source.hpp"
#include "confgate/sdk/heading_predictor.hpp"

namespace confgate::core {

/// cx = (x1+x2)/2W, cy = (y1+y2)/2H, area = (x2-x1)(y2-y1)/(WH),
/// aspect_ratio = (y2-y1)/(x2-x1). The detection must have a box of positive size.
inline sdk::BoxFeatures features_of(const sdk::Detection& d) noexcept {
  const double w = static_cast<double>(d.image_width), h = static_cast<double>(d.image_height);
  sdk::BoxFeatures f;
  f.cx = (d.x1 + d.x2) / (2.0 * w);
  f.cy = (d.y1 + d.y2) / (2.0 * h);
  f.area = (d.x2 - d.x1) * (d.y2 - d.y1) / (w * h);
  f.aspect_ratio = (d.y2 - d.y1) / (d.x2 - d.x1);
  return f;
}

/// The predictor's view of a detection: its features, oriented box and
/// score (the caller sets dt and the stamp).
inline sdk::PredictionContext context_of(const sdk::Detection& d) noexcept {
  sdk::PredictionContext c;
  c.box = features_of(d);
  c.box_angle = d.box_angle;
  c.box_elongation = d.box_elongation;
  c.score = d.score;
  c.frame = d.frame;
  return c;
}

/// An undirected axis [deg] in [-90, 90): a and a + 180 are the same axis.
inline double axis_deg(double a) noexcept {
  double r = std::fmod(a + 90.0, 180.0);
  if (r < 0.0) r += 180.0;
  return r - 90.0 >= 90.0 ? -90.0 : r - 90.0;
}

/// A rectangle of sides size_x, size_y turned by theta [rad] in image axes
/// (vision_msgs BoundingBox2D): the axis-aligned box around it, the long
/// axis [deg, -90..90) and long / short side.
struct OrientedBox {
  double aligned_width = 0.0, aligned_height = 0.0, angle_deg = 0.0, elongation = 1.0;
};
inline OrientedBox oriented_box_of(double size_x, double size_y, double theta_rad) noexcept {
  const double c = std::fabs(std::cos(theta_rad)), s = std::fabs(std::sin(theta_rad));
  OrientedBox b;
  b.aligned_width = size_x * c + size_y * s;
  b.aligned_height = size_x * s + size_y * c;
  const double long_axis = size_x >= size_y ? theta_rad : theta_rad + M_PI / 2.0;
  b.angle_deg = axis_deg(long_axis * 180.0 / M_PI);
  b.elongation = std::max(size_x, size_y) / std::min(size_x, size_y);  // inf or NaN for a degenerate box: rejected
  return b;
}

/// The inverse for a detection: the oriented rectangle (sides, turn [rad])
/// whose axis-aligned box is x1..y2, from its long axis and elongation; the
/// axis-aligned box itself (theta 0) when there is no oriented box or it
/// cannot be recovered (a long axis at 45 deg of a square).
struct OrientedSides {
  double size_x = 0.0, size_y = 0.0, theta_rad = 0.0;
};
inline OrientedSides oriented_sides_of(const sdk::Detection& d) noexcept {
  const double w = d.x2 - d.x1, h = d.y2 - d.y1;
  OrientedSides out{w, h, 0.0};
  if (!(std::isfinite(d.box_angle) && std::isfinite(d.box_elongation) && d.box_elongation >= 1.0)) return out;
  const double a = d.box_angle * M_PI / 180.0, c = std::fabs(std::cos(a)), s = std::fabs(std::sin(a));
  const double denominator = d.box_elongation * c + s;  // w = L c + W s with L = e W
  if (!(denominator > 1e-9)) return out;
  const double short_side = w / denominator;
  return {d.box_elongation * short_side, short_side, a};  // size_x along the long axis
}

/// A box centre may sit a little outside the image (a clipped box, a detector
/// that extrapolates); further out than this margin it is garbage. Used by
/// the replay reader and the gate node alike.
inline constexpr double kCentreMargin = 0.5;
inline bool centre_plausible(double cx, double cy) noexcept {
  return cx >= -kCentreMargin && cx <= 1.0 + kCentreMargin && cy >= -kCentreMargin && cy <= 1.0 + kCentreMargin;
}

/// True when the box is usable: positive size inside a positive image.
inline bool has_box(const sdk::Detection& d) noexcept {
  return d.detected && d.image_width > 0 && d.image_height > 0 && d.x2 > d.x1 && d.y2 > d.y1;
}

}  // namespace confgate::core
