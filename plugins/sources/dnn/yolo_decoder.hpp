// What a YOLO detection network's output means, without the network: the
// letterbox that fits a frame into the network's square input, and the
// decoding of the three common output layouts into boxes in the frame's
// pixels, with score threshold, class filter and non-maximum suppression.
//   yolov5:     [1, N, 5 + C]  cx, cy, w, h, objectness, C class scores
//   yolov8:     [1, 4 + C, N]  cx, cy, w, h, C class scores (transposed)
//   yolov8-obb: [1, 5 + C, N]  cx, cy, w, h, C class scores, angle [rad]
// (cx, cy, w, h in the network input's pixels; scores in [0, 1].)
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace confgate::sources {

enum class YoloLayout { kV5, kV8, kV8Obb };

/// "yolov5", "yolov8", "yolov8-obb"; nullopt otherwise.
std::optional<YoloLayout> parse_yolo_layout(const std::string& name) noexcept;

/// frame px = (network px - pad) / scale.
struct Letterbox {
  double scale = 1.0, pad_x = 0.0, pad_y = 0.0;
};

/// Resizes `frame` (keeping its aspect) into a size x size image padded
/// with grey 114 on both sides, as the YOLO exporters expect.
Letterbox letterbox(const cv::Mat& frame, int size, cv::Mat& out);

/// One box in the frame's pixels: centre, sides (w along the box's own x
/// axis turned by angle), angle [rad] (0 for an axis-aligned layout).
struct YoloBox {
  double cx = 0, cy = 0, w = 0, h = 0, angle = 0, score = 0;
  int class_index = 0;
};

struct YoloDecodeSettings {
  YoloLayout layout = YoloLayout::kV8;
  double score_threshold = 0.25;
  double nms_threshold = 0.45;  // IoU above which the lower-scoring box is dropped
  int class_index = -1;         // -1: any class
};

/// Candidates above the threshold that enter non-maximum suppression, the
/// best first (YOLO's exporters keep a few hundred; a model passing all of
/// its thousands must not make a frame take seconds).
inline constexpr std::size_t kMaxNmsCandidates = 1000;

/// The boxes above the threshold, of the class, after NMS, best first.
/// Empty with *error set when the output's shape is not the layout's
/// (a model exported with another layout, or no classes). Throws only on
/// allocation failure (the DnnDetector's next() turns that into kError).
std::vector<YoloBox> decode_yolo(const cv::Mat& output, const YoloDecodeSettings& settings, const Letterbox& box,
                                 std::string* error);

/// The axis-aligned box around a (turned) box [px]: x1, y1, x2, y2.
cv::Rect2d aligned_bounds(const YoloBox& box) noexcept;

}  // namespace confgate::sources
