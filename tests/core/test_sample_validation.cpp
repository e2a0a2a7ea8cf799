#include "confgate/core/sample_validation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {
using namespace confgate::core;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Sample good() {
  Sample s;
  s.sequence = 5;
  s.stamp = 10.0;
  s.cx = 0.5;
  s.cy = 0.5;
  s.area = 0.1;
  s.aspect_ratio = 1.0;
  return s;
}

TEST(SampleValidation, BoundsAreInclusiveWhereDocumented) {
  const SampleLimits limits;
  Sample s = good();
  for (double area : {1.0, 1e-300}) {
    s.area = area;
    EXPECT_TRUE(check_sample_content(s, limits, kNaN).ok()) << area;
  }
  s = good();
  for (double c : {-0.5, 1.5}) {
    s.cx = c;
    EXPECT_TRUE(check_sample_content(s, limits, kNaN).ok()) << c;
  }
  s.cx = std::nextafter(1.5, 2.0);
  EXPECT_EQ(check_sample_content(s, limits, kNaN).reason, SampleRejection::kCentre);
  s = good();
  for (double p : {360.0, -360.0, kNaN}) {  // NaN: the gate may predict it
    s.prediction = p;
    EXPECT_TRUE(check_sample_content(s, limits, kNaN).ok()) << p;
  }
  s.prediction = std::nextafter(360.0, 400.0);
  EXPECT_EQ(check_sample_content(s, limits, kNaN).reason, SampleRejection::kPredictionRange);
  EXPECT_EQ(check_prediction(kNaN, limits).reason, SampleRejection::kNonFinite);
  EXPECT_EQ(check_prediction(-kInf, limits).reason, SampleRejection::kNonFinite);
  EXPECT_TRUE(check_prediction(-360.0, limits).ok());
}

TEST(SampleValidation, FutureStampsOnlyWithAReceiveClock) {
  const SampleLimits limits;  // max_clock_skew_s 0.5
  Sample s = good();
  s.stamp = 10.5;
  EXPECT_TRUE(check_sample_content(s, limits, 10.0).ok());
  s.stamp = 10.51;
  EXPECT_EQ(check_sample_content(s, limits, 10.0).reason, SampleRejection::kStampFuture);
  EXPECT_TRUE(check_sample_content(s, limits, kNaN).ok());  // replay: no receive clock
  s.stamp = kInf;
  EXPECT_EQ(check_sample_content(s, limits, 10.0).reason, SampleRejection::kNonFinite);
}

TEST(SampleValidation, OldStampsAreStalePerception) {
  SampleLimits limits;
  limits.max_age_s = 1.0;
  Sample s = good();
  s.stamp = 9.0;  // exactly 1 s old: still accepted
  EXPECT_TRUE(check_sample_content(s, limits, 10.0).ok());
  s.stamp = 8.99;
  EXPECT_EQ(check_sample_content(s, limits, 10.0).reason, SampleRejection::kStampTooOld);
  s.stamp = 0.0;  // a stamp left unset by a stock ROS 2 publisher
  EXPECT_EQ(check_sample_content(s, limits, 1.7e9).reason, SampleRejection::kStampTooOld);
  EXPECT_TRUE(check_sample_content(s, limits, kNaN).ok());  // replay: no receive clock
}

TEST(SampleValidation, OrderWithinAStream) {
  StreamOrder order;
  Sample s = good();
  EXPECT_TRUE(check_order(s, order).ok());  // first sample: anything goes
  order.advance(s);
  EXPECT_EQ(check_order(s, order).reason, SampleRejection::kSequenceOrder);
  s.sequence = 6;
  s.stamp = 9.0;
  EXPECT_EQ(check_order(s, order).reason, SampleRejection::kStampBackwards);
  s.stamp = kNaN;  // unknown stamps are not ordered
  EXPECT_TRUE(check_order(s, order).ok());
  // Signed replay frames keep their order through the sequence map.
  EXPECT_LT(sequence_of_frame(-5), sequence_of_frame(-4));
  EXPECT_LT(sequence_of_frame(-1), sequence_of_frame(0));
  EXPECT_EQ(frame_of_sequence(sequence_of_frame(-123456789)), -123456789);
}

}  // namespace

namespace {
// The oriented box is optional (NaN); present, it must be an axis and an
// elongation, and garbage there is rejected like garbage anywhere else.
TEST(SampleValidation, TheOrientedBoxIsOptionalButNeverGarbage) {
  using confgate::core::SampleField;
  using confgate::core::SampleRejection;
  Sample s = good();
  EXPECT_TRUE(check_sample_content(s, {}, kNaN).ok());  // NaN: an axis-aligned detector
  s.box_angle = -90.0;
  s.box_elongation = 1.0;
  EXPECT_TRUE(check_sample_content(s, {}, kNaN).ok());  // both bounds inclusive
  s.box_angle = 90.5;
  EXPECT_EQ(check_sample_content(s, {}, kNaN).reason, SampleRejection::kBoxAngleRange);
  s.box_angle = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check_sample_content(s, {}, kNaN).field, SampleField::kBoxAngle);
  s.box_angle = 10.0;
  s.box_elongation = 0.5;
  const auto check = check_sample_content(s, {}, kNaN);
  EXPECT_EQ(check.reason, SampleRejection::kElongationRange);
  EXPECT_EQ(std::string(sample_field_name(check.field, confgate::core::FieldNaming::kReplayCsv)), "box_elongation");
}
}  // namespace
