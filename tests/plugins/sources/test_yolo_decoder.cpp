// YOLO output decoding against boxes worked out by hand: a 64 x 48 frame
// letterboxed into 32 x 32 is scaled by 0.5 and padded 4 px top and bottom,
// so a network box (16, 14, 10, 6) is the frame's (32, 20, 20, 12).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "yolo_decoder.hpp"

namespace {
using confgate::sources::decode_yolo;
using confgate::sources::Letterbox;
using confgate::sources::YoloDecodeSettings;
using confgate::sources::YoloLayout;

// [1, attributes, candidates] from candidate rows (yolov8's transposed layout).
cv::Mat transposed(const std::vector<std::vector<float>>& rows) {
  const int n = static_cast<int>(rows.size()), k = static_cast<int>(rows[0].size());
  const int sizes[] = {1, k, n};
  cv::Mat out(3, sizes, CV_32F);
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < k; ++a)
      out.ptr<float>()[a * n + i] = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)];
  return out;
}

TEST(YoloDecoder, TheLetterboxScalesAndCentres) {
  cv::Mat frame(48, 64, CV_8UC3, cv::Scalar(0, 0, 255)), net;
  const Letterbox b = confgate::sources::letterbox(frame, 32, net);
  EXPECT_EQ(net.cols, 32);
  EXPECT_EQ(net.rows, 32);
  EXPECT_DOUBLE_EQ(b.scale, 0.5);
  EXPECT_DOUBLE_EQ(b.pad_x, 0.0);
  EXPECT_DOUBLE_EQ(b.pad_y, 4.0);
  EXPECT_EQ(net.at<cv::Vec3b>(1, 16), cv::Vec3b(114, 114, 114));  // the padding
  EXPECT_EQ(net.at<cv::Vec3b>(16, 16), cv::Vec3b(0, 0, 255));     // the frame
}

TEST(YoloDecoder, Yolov8BoxesBackInTheFramesPixelsBestFirstOfTheClass) {
  const Letterbox b{0.5, 0.0, 4.0};
  // cx, cy, w, h, class 0, class 1
  const cv::Mat out = transposed({{16, 14, 10, 6, 0.9f, 0.1f},
                                  {4, 8, 2, 2, 0.6f, 0.0f},
                                  {24, 20, 4, 4, 0.1f, 0.95f},
                                  {16.5f, 14, 10, 6, 0.8f, 0.0f},  // overlaps the first: suppressed
                                  {8, 8, 2, 2, 0.2f, 0.0f}});      // below the threshold
  YoloDecodeSettings s;
  s.class_index = 0;
  std::string why;
  const auto boxes = decode_yolo(out, s, b, &why);
  ASSERT_TRUE(why.empty()) << why;
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_DOUBLE_EQ(boxes[0].cx, 32.0);
  EXPECT_DOUBLE_EQ(boxes[0].cy, 20.0);
  EXPECT_DOUBLE_EQ(boxes[0].w, 20.0);
  EXPECT_DOUBLE_EQ(boxes[0].h, 12.0);
  EXPECT_FLOAT_EQ(static_cast<float>(boxes[0].score), 0.9f);
  EXPECT_DOUBLE_EQ(boxes[1].cx, 8.0);
  s.class_index = -1;  // any class: the class-1 box scores best
  const auto any = decode_yolo(out, s, b, &why);
  ASSERT_FALSE(any.empty());
  EXPECT_EQ(any[0].class_index, 1);
}

TEST(YoloDecoder, Yolov5MultipliesObjectnessAndYolov8ObbKeepsTheAngle) {
  const Letterbox identity;
  // yolov5: [1, N, 5 + C] rows: cx, cy, w, h, objectness, class 0.
  const int sizes[] = {1, 2, 6};
  cv::Mat v5(3, sizes, CV_32F);
  const float rows[2][6] = {{10, 10, 4, 4, 0.5f, 0.8f}, {30, 30, 4, 4, 0.9f, 0.9f}};
  std::memcpy(v5.ptr<float>(), rows, sizeof rows);
  YoloDecodeSettings s;
  s.layout = YoloLayout::kV5;
  s.score_threshold = 0.5;  // 0.5 x 0.8 = 0.4 is dropped
  std::string why;
  auto boxes = decode_yolo(v5, s, identity, &why);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_FLOAT_EQ(static_cast<float>(boxes[0].score), 0.81f);
  // yolov8-obb: the angle [rad] comes last; the axis-aligned bounds contain the turned box.
  s.layout = YoloLayout::kV8Obb;
  s.score_threshold = 0.25;
  const cv::Mat obb = transposed({{16, 14, 10, 6, 0.9f, static_cast<float>(M_PI / 6)}});
  boxes = decode_yolo(obb, s, Letterbox{0.5, 0.0, 4.0}, &why);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_NEAR(boxes[0].angle, M_PI / 6, 1e-7);
  const cv::Rect2d r = confgate::sources::aligned_bounds(boxes[0]);
  EXPECT_NEAR(r.width, 20 * std::cos(M_PI / 6) + 12 * 0.5, 1e-5);
  EXPECT_NEAR(r.height, 20 * 0.5 + 12 * std::cos(M_PI / 6), 1e-5);
}

TEST(YoloDecoder, AnOutputOfAnotherLayoutOrGarbageIsNamedNotRead) {
  std::string why;
  YoloDecodeSettings s;
  s.layout = YoloLayout::kV8;
  const cv::Mat four = transposed({{1, 2, 3, 4}});  // no class scores
  EXPECT_TRUE(decode_yolo(four, s, {}, &why).empty());
  EXPECT_NE(why.find("no class scores"), std::string::npos) << why;
  s.class_index = 5;
  EXPECT_TRUE(decode_yolo(transposed({{1, 2, 3, 4, 0.9f}}), s, {}, &why).empty());
  EXPECT_NE(why.find("the network has 1 classes"), std::string::npos) << why;
  s.class_index = -1;
  why.clear();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(decode_yolo(transposed({{nan, 2, 3, 4, 0.9f}, {1, 2, -3, 4, 0.9f}}), s, {}, &why).empty());
  EXPECT_TRUE(why.empty());  // garbage boxes are no boxes, not an error
}

}  // namespace

namespace {
// A model that passes every one of 8400 candidates (all overlapping, all
// rotated) is decoded in bounded time: only the best 1000 enter NMS.
TEST(YoloDecoder, AFloodOfCandidatesEntersNmsOnlyByItsBest) {
  std::vector<std::vector<float>> rows;
  for (int i = 0; i < 8400; ++i)
    rows.push_back(
        {16.0f + 0.001f * static_cast<float>(i), 14, 10, 6, 0.3f + 0.6f * static_cast<float>(i) / 8400, 0.5f});
  YoloDecodeSettings s;
  s.layout = YoloLayout::kV8Obb;
  std::string why;
  const auto boxes = decode_yolo(transposed(rows), s, {}, &why);
  ASSERT_FALSE(boxes.empty());
  EXPECT_LE(boxes.size(), confgate::sources::kMaxNmsCandidates);
  EXPECT_NEAR(boxes[0].score, 0.3 + 0.6 * 8399 / 8400, 1e-6);  // the best survives
}
}  // namespace
