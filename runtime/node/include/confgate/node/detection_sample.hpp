// The one adapter from the wire's confgate_msgs/Detection to the gate's
// Sample, for the gate node and for replaying a bag of detections.
#pragma once

#include <limits>

#include "confgate/core/sample_validation.hpp"
#include "confgate/core/stamp.hpp"
#include "confgate_msgs/msg/Detection.h"

namespace confgate::node {

inline core::Sample sample_of_detection(const confgate_msgs::msg::Detection& d) noexcept {
  core::Sample s;
  s.sequence = d.sequence_number();
  s.stamp_ns = core::stamp_from_ros(d.header().stamp().sec(), d.header().stamp().nanosec());
  s.stamp = core::stamp_seconds(s.stamp_ns);
  s.cx = d.cx();
  s.cy = d.cy();
  s.area = d.area();
  s.aspect_ratio = d.aspect_ratio();
  s.score = d.score();
  // A stock ROS 2 publisher leaves prediction at 0.0 and has_prediction false:
  // that is "predict it", never a heading of 0 deg.
  s.prediction = d.has_prediction() ? d.prediction() : std::numeric_limits<double>::quiet_NaN();
  s.ground_truth = d.ground_truth();
  if (d.has_oriented_box()) {
    s.box_angle = d.box_angle();
    s.box_elongation = d.box_elongation();
  }
  return s;
}

}  // namespace confgate::node
