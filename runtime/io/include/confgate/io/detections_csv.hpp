// The CSV of simulated detections that `confgate sim` writes and the
// evaluation's vision source caches; replay and train read it back.
#pragma once

#include <ostream>

#include "confgate/sdk/detection_source.hpp"
#include "confgate/sdk/heading_predictor.hpp"

namespace confgate::io {

/// Optional trailing columns: theta_gt when the source knows the true
/// heading, theta_hat when a predictor ran, box_angle and box_elongation
/// when the detector gives oriented boxes.
struct DetectionCsvColumns {
  bool theta_gt = true;
  bool theta_hat = false;
  bool oriented = false;
};

/// "frame,stamp,cx,cy,area,aspect_ratio,score[,theta_gt][,theta_hat][,box_angle,box_elongation]".
void write_detection_csv_header(std::ostream& out, DetectionCsvColumns columns);

/// One frame with a box (f = features_of(d)); an unknown (NaN) stamp,
/// score, theta_gt or theta_hat is an empty field.
void write_detection_csv_row(std::ostream& out, const sdk::Detection& d, const sdk::BoxFeatures& f,
                             DetectionCsvColumns columns, double theta_hat);

}  // namespace confgate::io
