#include "confgate/node/vision_input.hpp"

#include <cmath>
#include <limits>

#include "confgate/core/features.hpp"

namespace confgate::node {

bool select_detection(const vision_msgs::msg::Detection2DArray& frame, const VisionInput& config,
                      std::uint64_t sequence, core::Sample& out) noexcept {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (frame.detections().size() > config.max_detections) {
    // A flood: rejected by the gate as such, never searched.
    out = core::Sample{};
    out.sequence = sequence;
    out.stamp = frame.header().stamp().sec() + frame.header().stamp().nanosec() * 1e-9;
    out.stamp_ns = core::stamp_from_ros(frame.header().stamp().sec(), frame.header().stamp().nanosec());
    out.cx = out.cy = 0.5;
    out.area = 0.5;
    out.aspect_ratio = 1.0;
    out.detections_in_frame = frame.detections().size();
    out.max_detections_in_frame = config.max_detections;
    return true;
  }
  const vision_msgs::msg::Detection2D* best = nullptr;
  double best_score = kNaN;
  for (const auto& d : frame.detections()) {
    bool matches = false;
    double score = kNaN;
    for (const auto& h : d.results()) {
      if (!config.class_id.empty() && h.hypothesis().class_id() != config.class_id) continue;
      const double s = h.hypothesis().score();
      if (!(s >= config.min_score)) continue;  // NaN scores never pass a threshold
      if (!matches || s > score) score = s;
      matches = true;
    }
    // Without hypotheses a detection has no class: it is the object only when any class will do.
    if (d.results().empty() && config.class_id.empty() && config.min_score <= 0.0) matches = true;
    if (!matches) continue;
    const bool better = best == nullptr || (std::isnan(best_score) && !std::isnan(score)) || score > best_score;
    if (better) {
      best = &d;
      best_score = score;
    }
  }
  if (best == nullptr) return false;
  const auto& box = best->bbox();
  const double w = config.image_width, h = config.image_height;
  out = core::Sample{};
  out.sequence = sequence;
  out.stamp = frame.header().stamp().sec() + frame.header().stamp().nanosec() * 1e-9;
  out.stamp_ns = core::stamp_from_ros(frame.header().stamp().sec(), frame.header().stamp().nanosec());
  out.cx = box.center().position().x() / w;
  out.cy = box.center().position().y() / h;
  const double theta = box.center().theta();
  if (theta == 0.0) {  // an axis-aligned detector (the ROS 2 default): no orientation known
    out.area = box.size_x() * box.size_y() / (w * h);
    out.aspect_ratio = box.size_y() / box.size_x();  // NaN or inf for a degenerate box: rejected by the gate
  } else {
    // An oriented box (radians on the wire): the gate's features are of the axis-aligned box around it.
    const core::OrientedBox o = core::oriented_box_of(box.size_x(), box.size_y(), theta);
    out.area = o.aligned_width * o.aligned_height / (w * h);
    out.aspect_ratio = o.aligned_height / o.aligned_width;
    out.box_angle = std::isfinite(theta) ? o.angle_deg : theta;  // a non-finite theta is rejected as such
    out.box_elongation = o.elongation;
  }
  out.score = best_score;
  out.prediction = kNaN;
  out.ground_truth = kNaN;
  return true;
}

}  // namespace confgate::node
