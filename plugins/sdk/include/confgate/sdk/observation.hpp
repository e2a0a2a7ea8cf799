// One frame as the decision layer sees it.
#pragma once

#include <cstdint>
#include <limits>

namespace confgate::sdk {

/// Normalised bounding-box features of the UGV in the UAV image plus the
/// heading predicted from them. Angles in degrees.
struct Observation {
  std::int64_t frame = 0;
  double cx = 0.0;                                          // centroid x / image width
  double cy = 0.0;                                          // centroid y / image height
  double area = 0.0;                                        // box area / image area, in (0, 1]
  double aspect_ratio = 0.0;                                // box height / width
  double theta_hat = 0.0;                                   // predicted heading [deg]
  double stamp = std::numeric_limits<double>::quiet_NaN();  // [s], NaN if unknown
  double score = std::numeric_limits<double>::quiet_NaN();  // detector score, NaN if unknown
  /// The oriented box, when the detector gives one: its long axis in image
  /// axes (x right, y down) in [-90, 90) deg, and its long side over its
  /// short side (>= 1). NaN for an axis-aligned detector.
  double box_angle = std::numeric_limits<double>::quiet_NaN();
  double box_elongation = std::numeric_limits<double>::quiet_NaN();
  /// The predictor's own standard deviation of theta_hat [deg]; NaN when it
  /// gives none.
  double heading_sigma = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace confgate::sdk
