#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "confgate/node/vision_input.hpp"

namespace {
using confgate::node::select_detection;
using confgate::node::VisionInput;

vision_msgs::msg::Detection2D box(const char* cls, double score, double x, double y, double w, double h) {
  vision_msgs::msg::Detection2D d;
  vision_msgs::msg::ObjectHypothesisWithPose hyp;
  hyp.hypothesis().class_id(cls);
  hyp.hypothesis().score(score);
  d.results().push_back(hyp);
  d.bbox().center().position().x(x);
  d.bbox().center().position().y(y);
  d.bbox().size_x(w);
  d.bbox().size_y(h);
  return d;
}

TEST(VisionInput, PicksTheBestOfTheClassAndNormalisesByTheImage) {
  vision_msgs::msg::Detection2DArray a;
  a.header().stamp().sec(10);
  a.header().stamp().nanosec(500000000);
  a.detections().push_back(box("person", 0.99, 10, 10, 5, 5));
  a.detections().push_back(box("ugv", 0.6, 100, 100, 10, 10));
  a.detections().push_back(box("ugv", 0.8, 320, 120, 64, 32));  // this one
  const VisionInput config{640, 480, "ugv", 0.0};
  confgate::core::Sample s;
  ASSERT_TRUE(select_detection(a, config, 7, s));
  EXPECT_EQ(s.sequence, 7u);
  EXPECT_DOUBLE_EQ(s.stamp, 10.5);
  EXPECT_DOUBLE_EQ(s.cx, 0.5);                       // 320 / 640
  EXPECT_DOUBLE_EQ(s.cy, 0.25);                      // 120 / 480
  EXPECT_DOUBLE_EQ(s.area, 64.0 * 32.0 / 307200.0);  // box / image
  EXPECT_DOUBLE_EQ(s.aspect_ratio, 0.5);             // height / width
  EXPECT_DOUBLE_EQ(s.score, 0.8);
  EXPECT_TRUE(std::isnan(s.prediction));  // the gate predicts
}

TEST(VisionInput, NothingOfTheClassOrAboveTheScoreIsNoDetection) {
  vision_msgs::msg::Detection2DArray a;
  a.detections().push_back(box("person", 0.99, 10, 10, 5, 5));
  a.detections().push_back(box("ugv", 0.3, 10, 10, 5, 5));
  confgate::core::Sample s;
  EXPECT_FALSE(select_detection(a, VisionInput{640, 480, "ugv", 0.5}, 1, s));
  EXPECT_FALSE(select_detection(vision_msgs::msg::Detection2DArray{}, VisionInput{640, 480, "", 0.0}, 1, s));
  // Any class: the most confident box, whatever it is.
  ASSERT_TRUE(select_detection(a, VisionInput{640, 480, "", 0.0}, 1, s));
  EXPECT_DOUBLE_EQ(s.score, 0.99);
}

TEST(VisionInput, AHypothesisOfTheClassCountsAmongOthers) {
  vision_msgs::msg::Detection2DArray a;
  auto d = box("car", 0.9, 64, 48, 8, 8);
  vision_msgs::msg::ObjectHypothesisWithPose ugv;
  ugv.hypothesis().class_id("ugv");
  ugv.hypothesis().score(0.4);
  d.results().push_back(ugv);
  a.detections().push_back(d);
  confgate::core::Sample s;
  ASSERT_TRUE(select_detection(a, VisionInput{640, 480, "ugv", 0.0}, 1, s));
  EXPECT_DOUBLE_EQ(s.score, 0.4);
  EXPECT_DOUBLE_EQ(s.cx, 0.1);
}

TEST(VisionInput, ADegenerateBoxIsPassedOnForTheGateToReject) {
  vision_msgs::msg::Detection2DArray a;
  a.detections().push_back(box("ugv", 0.9, 64, 48, 0, 8));
  confgate::core::Sample s;
  ASSERT_TRUE(select_detection(a, VisionInput{640, 480, "ugv", 0.0}, 1, s));
  EXPECT_EQ(s.area, 0.0);                   // area_out_of_range at the gate
  EXPECT_TRUE(std::isinf(s.aspect_ratio));  // non-finite at the gate
}

}  // namespace

namespace {
// center.theta (radians) turns the box: the gate's features are of the
// axis-aligned box around it, and the oriented box goes to the predictor.
TEST(VisionInput, AnOrientedBoxGivesItsAxisAndTheBoxAroundIt) {
  vision_msgs::msg::Detection2DArray a;
  auto d = box("ugv", 0.9, 320, 240, 64, 32);
  d.bbox().center().theta(M_PI / 6);
  a.detections().push_back(d);
  confgate::core::Sample s;
  ASSERT_TRUE(select_detection(a, VisionInput{640, 480, "ugv", 0.0}, 1, s));
  const double w = 64 * std::cos(M_PI / 6) + 32 * 0.5, h = 64 * 0.5 + 32 * std::cos(M_PI / 6);
  EXPECT_DOUBLE_EQ(s.area, w * h / (640.0 * 480.0));
  EXPECT_DOUBLE_EQ(s.aspect_ratio, h / w);
  EXPECT_NEAR(s.box_angle, 30.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.box_elongation, 2.0);
  // The long side along y: the axis is theta + 90 deg, folded into [-90, 90).
  a.detections()[0].bbox().size_x(20);
  a.detections()[0].bbox().size_y(50);
  a.detections()[0].bbox().center().theta(0.2);
  ASSERT_TRUE(select_detection(a, VisionInput{640, 480, "ugv", 0.0}, 2, s));
  EXPECT_NEAR(s.box_angle, 0.2 * 180 / M_PI + 90 - 180, 1e-12);
  EXPECT_DOUBLE_EQ(s.box_elongation, 2.5);
  // theta 0 (what an axis-aligned detector leaves): no orientation claimed.
  a.detections()[0].bbox().center().theta(0.0);
  ASSERT_TRUE(select_detection(a, VisionInput{640, 480, "ugv", 0.0}, 3, s));
  EXPECT_TRUE(std::isnan(s.box_angle));
  EXPECT_TRUE(std::isnan(s.box_elongation));
}
}  // namespace

namespace {
// A frame of more detections than max_detections is a flood (an open domain
// lets anyone publish one): never searched, and rejected by the gate as such.
TEST(VisionInput, AFloodOfDetectionsIsRejectedWholeAndCounted) {
  vision_msgs::msg::Detection2DArray a;
  a.header().stamp().sec(3);
  for (int i = 0; i < 257; ++i) a.detections().push_back(box("ugv", 0.9, 10 + i, 10, 5, 5));
  confgate::core::Sample s;
  VisionInput config{640, 480, "ugv", 0.0};
  ASSERT_EQ(config.max_detections, 256u);
  ASSERT_TRUE(select_detection(a, config, 4, s));
  EXPECT_EQ(s.detections_in_frame, 257u);
  EXPECT_EQ(s.sequence, 4u);
  EXPECT_EQ(s.stamp_ns, 3'000'000'000);
  const auto check = confgate::core::check_sample_content(s, {}, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(check.reason, confgate::core::SampleRejection::kTooManyDetections);
  EXPECT_EQ(std::string(confgate::core::sample_rejection_key(check.reason)), "too_many_detections");
  a.detections().resize(256);  // at the limit: an ordinary frame
  ASSERT_TRUE(select_detection(a, config, 5, s));
  EXPECT_EQ(s.detections_in_frame, 0u);
  EXPECT_TRUE(confgate::core::check_sample_content(s, {}, std::numeric_limits<double>::quiet_NaN()).ok());
}
}  // namespace
