#include "confgate/io/detections_csv.hpp"

#include <cmath>
#include <string>

#include "confgate/core/text.hpp"

namespace confgate::io {

using namespace confgate::core;
namespace {
std::string known(double v) { return std::isfinite(v) ? format_double(v) : std::string(); }
}  // namespace

void write_detection_csv_header(std::ostream& out, DetectionCsvColumns columns) {
  out << "frame,stamp,cx,cy,area,aspect_ratio,score" << (columns.theta_gt ? ",theta_gt" : "")
      << (columns.theta_hat ? ",theta_hat" : "") << (columns.oriented ? ",box_angle,box_elongation" : "") << "\n";
}

void write_detection_csv_row(std::ostream& out, const sdk::Detection& d, const sdk::BoxFeatures& f,
                             DetectionCsvColumns columns, double theta_hat) {
  out << d.frame << "," << known(d.stamp) << "," << format_double(f.cx) << "," << format_double(f.cy) << ","
      << format_double(f.area) << "," << format_double(f.aspect_ratio) << "," << known(d.score);
  if (columns.theta_gt) out << "," << known(d.theta_gt);
  if (columns.theta_hat) out << "," << known(theta_hat);
  if (columns.oriented) out << "," << known(d.box_angle) << "," << known(d.box_elongation);
  out << "\n";
}

}  // namespace confgate::io
