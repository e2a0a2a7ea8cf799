#include "confgate/node/vision_input.hpp"

#include <cmath>
#include <limits>

namespace confgate::node {

bool select_detection(const vision_msgs::msg::Detection2DArray& frame, const VisionInput& config,
                      std::uint64_t sequence, runtime::Sample& out) noexcept {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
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
  out = runtime::Sample{};
  out.sequence = sequence;
  out.stamp = frame.header().stamp().sec() + frame.header().stamp().nanosec() * 1e-9;
  out.stamp_ns = runtime::stamp_from_ros(frame.header().stamp().sec(), frame.header().stamp().nanosec());
  out.cx = box.center().position().x() / w;
  out.cy = box.center().position().y() / h;
  out.area = box.size_x() * box.size_y() / (w * h);
  out.aspect_ratio = box.size_y() / box.size_x();  // NaN or inf for a degenerate box: rejected by the gate
  out.score = best_score;
  out.prediction = kNaN;
  out.ground_truth = kNaN;
  return true;
}

}  // namespace confgate::node
