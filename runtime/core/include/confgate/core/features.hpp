// From a pixel box to the predictor's normalised features.
#pragma once

#include "confgate/sdk/detection_source.hpp"
#include "confgate/sdk/heading_predictor.hpp"

namespace confgate::runtime {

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

}  // namespace confgate::runtime
