#include "yolo_decoder.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

namespace confgate::sources {

std::optional<YoloLayout> parse_yolo_layout(const std::string& name) noexcept {
  if (name == "yolov5") return YoloLayout::kV5;
  if (name == "yolov8") return YoloLayout::kV8;
  if (name == "yolov8-obb") return YoloLayout::kV8Obb;
  return std::nullopt;
}

Letterbox letterbox(const cv::Mat& frame, int size, cv::Mat& out) {
  Letterbox b;
  b.scale = std::min(static_cast<double>(size) / frame.cols, static_cast<double>(size) / frame.rows);
  const int w = std::max(1, static_cast<int>(std::lround(frame.cols * b.scale)));
  const int h = std::max(1, static_cast<int>(std::lround(frame.rows * b.scale)));
  b.pad_x = (size - w) / 2.0;
  b.pad_y = (size - h) / 2.0;
  cv::Mat resized;
  cv::resize(frame, resized, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  const int left = static_cast<int>(std::floor(b.pad_x)), top = static_cast<int>(std::floor(b.pad_y));
  cv::copyMakeBorder(resized, out, top, size - h - top, left, size - w - left, cv::BORDER_CONSTANT,
                     cv::Scalar(114, 114, 114));
  b.pad_x = left;
  b.pad_y = top;
  return b;
}

cv::Rect2d aligned_bounds(const YoloBox& b) noexcept {
  const double c = std::fabs(std::cos(b.angle)), s = std::fabs(std::sin(b.angle));
  const double w = b.w * c + b.h * s, h = b.w * s + b.h * c;
  return {b.cx - w / 2, b.cy - h / 2, w, h};
}

std::vector<YoloBox> decode_yolo(const cv::Mat& output, const YoloDecodeSettings& settings, const Letterbox& lb,
                                 std::string* error) {
  const auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return std::vector<YoloBox>{};
  };
  if (output.empty() || output.depth() != CV_32F || !output.isContinuous())
    return fail("the network's output is empty or not float32");
  // [1, A, B] or [A, B].
  int a = 0, b = 0;
  if (output.dims == 3 && output.size[0] == 1) {
    a = output.size[1];
    b = output.size[2];
  } else if (output.dims == 2) {
    a = output.size[0];
    b = output.size[1];
  } else {
    return fail("the network's output has " + std::to_string(output.dims) + " dimensions; expected [1, A, B]");
  }
  const bool transposed = settings.layout != YoloLayout::kV5;  // yolov8: attributes x candidates
  const int attributes = transposed ? a : b, candidates = transposed ? b : a;
  const int fixed = settings.layout == YoloLayout::kV8 ? 4 : 5;  // box (+ objectness or angle)
  const int classes = attributes - fixed;
  const char* name = settings.layout == YoloLayout::kV5   ? "yolov5 [1, N, 5 + C]"
                     : settings.layout == YoloLayout::kV8 ? "yolov8 [1, 4 + C, N]"
                                                          : "yolov8-obb [1, 5 + C, N]";
  if (classes < 1)
    return fail("the network's output is [1, " + std::to_string(a) + ", " + std::to_string(b) + "]: not the " + name +
                " layout (no class scores)");
  if (settings.class_index >= classes)
    return fail("class_index " + std::to_string(settings.class_index) + " but the network has " +
                std::to_string(classes) + " classes");
  const float* data = output.ptr<float>();
  const auto at = [&](int candidate, int attribute) -> double {
    return transposed ? data[static_cast<std::size_t>(attribute) * candidates + candidate]
                      : data[static_cast<std::size_t>(candidate) * attributes + attribute];
  };
  const int first_class = settings.layout == YoloLayout::kV5 ? 5 : 4;
  std::vector<YoloBox> found;
  std::vector<cv::Rect2d> rects;
  std::vector<cv::RotatedRect> turned;
  std::vector<float> scores;
  for (int i = 0; i < candidates; ++i) {
    int best = -1;
    double score = -1;
    for (int c = 0; c < classes; ++c) {
      if (settings.class_index >= 0 && c != settings.class_index) continue;
      const double s = at(i, first_class + c);
      if (s > score) {
        score = s;
        best = c;
      }
    }
    if (settings.layout == YoloLayout::kV5) score *= at(i, 4);  // objectness x class
    if (best < 0 || !(score >= settings.score_threshold) || !std::isfinite(score)) continue;
    YoloBox box;
    box.cx = (at(i, 0) - lb.pad_x) / lb.scale;
    box.cy = (at(i, 1) - lb.pad_y) / lb.scale;
    box.w = at(i, 2) / lb.scale;
    box.h = at(i, 3) / lb.scale;
    box.angle = settings.layout == YoloLayout::kV8Obb ? at(i, attributes - 1) : 0.0;
    box.score = score;
    box.class_index = best;
    if (!(std::isfinite(box.cx) && std::isfinite(box.cy) && box.w > 0 && box.h > 0 && std::isfinite(box.w) &&
          std::isfinite(box.h) && std::isfinite(box.angle)))
      continue;  // garbage from the network is no box
    found.push_back(box);
    rects.push_back(aligned_bounds(box));
    turned.emplace_back(cv::Point2f(static_cast<float>(box.cx), static_cast<float>(box.cy)),
                        cv::Size2f(static_cast<float>(box.w), static_cast<float>(box.h)),
                        static_cast<float>(box.angle * 180.0 / M_PI));
    scores.push_back(static_cast<float>(score));
  }
  // Non-maximum suppression is quadratic (rotated boxes especially): only the
  // best candidates enter it, as YOLO's own exporters do, so a model that
  // passes every one of its thousands of candidates costs milliseconds.
  if (found.size() > kMaxNmsCandidates) {
    std::vector<std::size_t> order(found.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(kMaxNmsCandidates), order.end(),
                     [&](std::size_t x, std::size_t y) { return found[x].score > found[y].score; });
    order.resize(kMaxNmsCandidates);
    std::vector<YoloBox> f2;
    std::vector<cv::Rect2d> r2;
    std::vector<cv::RotatedRect> t2;
    std::vector<float> s2;
    for (std::size_t i : order) {
      f2.push_back(found[i]);
      r2.push_back(rects[i]);
      t2.push_back(turned[i]);
      s2.push_back(scores[i]);
    }
    found.swap(f2);
    rects.swap(r2);
    turned.swap(t2);
    scores.swap(s2);
  }
  std::vector<int> keep;
  const float score_threshold = static_cast<float>(settings.score_threshold);
  const float nms_threshold = static_cast<float>(settings.nms_threshold);
  try {
    if (settings.layout == YoloLayout::kV8Obb)
      cv::dnn::NMSBoxes(turned, scores, score_threshold, nms_threshold, keep);
    else
      cv::dnn::NMSBoxes(rects, scores, score_threshold, nms_threshold, keep);
  } catch (const cv::Exception&) {
    // OpenCV's rotated-rectangle intersection asserts on some degenerate
    // boxes a model can produce (found by fuzz_yolo_output): suppress on the
    // axis-aligned bounds instead, and keep every box if even that fails.
    keep.clear();
    try {
      cv::dnn::NMSBoxes(rects, scores, score_threshold, nms_threshold, keep);
    } catch (const cv::Exception&) {
      keep.clear();
      for (std::size_t i = 0; i < found.size(); ++i) keep.push_back(static_cast<int>(i));
    }
  }
  std::vector<YoloBox> out;
  for (int k : keep) out.push_back(found[static_cast<std::size_t>(k)]);
  std::sort(out.begin(), out.end(), [](const YoloBox& x, const YoloBox& y) { return x.score > y.score; });
  return out;
}

}  // namespace confgate::sources
