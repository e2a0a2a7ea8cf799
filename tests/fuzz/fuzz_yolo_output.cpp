// What a YOLO detector hands back, on arbitrary shapes and values (a
// user's model, or a model file an attacker chose): decode_yolo reads only
// inside the output (ASan), never throws, and every box it returns is one
// the model produced above the threshold, of the class asked for, with a
// finite centre and positive, finite sides. Oracles abort on violation.
#include <cmath>
#include <cstdlib>
#include <cstring>

#include <opencv2/core.hpp>

#include "yolo_decoder.hpp"

namespace {
void check(bool ok) {
  if (!ok) std::abort();
}
std::uint8_t next(const std::uint8_t*& p, const std::uint8_t* end) { return p < end ? *p++ : 0; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace confgate::sources;
  const std::uint8_t* p = data;
  const std::uint8_t* end = data + size;
  YoloDecodeSettings s;
  s.layout = static_cast<YoloLayout>(next(p, end) % 3);
  s.score_threshold = next(p, end) / 255.0;
  s.nms_threshold = next(p, end) / 255.0;
  s.class_index = static_cast<int>(next(p, end) % 8) - 1;
  const int dims = 1 + next(p, end) % 4;
  int sizes[4];
  std::size_t total = 1;
  for (int d = 0; d < dims; ++d) {
    sizes[d] = next(p, end) % 40;
    total *= static_cast<std::size_t>(sizes[d]);
  }
  const int depth = next(p, end) % 4 == 0 ? CV_64F : CV_32F;
  cv::Mat y;
  if (total > 0 && total < 50000) {
    y.create(dims, sizes, depth);
    const std::size_t bytes = y.total() * y.elemSize();
    std::memset(y.data, 0, bytes);
    std::memcpy(y.data, p, std::min(bytes, static_cast<std::size_t>(end - p)));
  }
  const Letterbox box{0.25 + next(p, end) / 64.0, static_cast<double>(next(p, end)), static_cast<double>(next(p, end))};
  std::string why;
  std::vector<YoloBox> boxes;
  try {
    boxes = decode_yolo(y, s, box, &why);
  } catch (...) {
    check(false);  // the source's hot path: never a throw
  }
  for (const YoloBox& b : boxes) {
    check(std::isfinite(b.cx) && std::isfinite(b.cy) && std::isfinite(b.angle));
    check(b.w > 0 && b.h > 0 && std::isfinite(b.w) && std::isfinite(b.h));
    check(b.score >= s.score_threshold && std::isfinite(b.score));
    check(s.class_index < 0 || b.class_index == s.class_index);
  }
  if (!why.empty()) check(boxes.empty());
  return 0;
}
