// A gate fed by a ROS 2 detector: vision_msgs/Detection2DArray in, one
// confgate sample out (the tracked object's box, normalised by the image).
#pragma once

#include <cstdint>
#include <string>

#include "confgate/core/sample_validation.hpp"
#include "vision_msgs/msg/Detection2DArray.h"

namespace confgate::node {

struct VisionInput {
  double image_width = 0.0, image_height = 0.0;  // [px]; Detection2DArray does not carry them
  std::string class_id;                          // the tracked object's class; empty: any class
  double min_score = 0.0;                        // hypotheses below this do not count
  /// A frame with more detections than this is a flood, not a detector's
  /// frame: rejected whole (TOO_MANY_DETECTIONS), its boxes never looked at.
  std::size_t max_detections = kDefaultMaxDetections;
  static constexpr std::size_t kDefaultMaxDetections = 256;
};

/// The highest-scoring detection of `config.class_id` in `frame` (a
/// detection counts with its best hypothesis of that class; any class when
/// class_id is empty, and then a detection without hypotheses too, with an
/// unknown score) as a sample: centre / image size, area / image area,
/// aspect ratio = height / width, the score, the header's stamp and
/// `sequence`, no prediction (the gate predicts). False when nothing
/// matches. Never throws, never allocates.
bool select_detection(const vision_msgs::msg::Detection2DArray& frame, const VisionInput& config,
                      std::uint64_t sequence, core::Sample& out) noexcept;

}  // namespace confgate::node
