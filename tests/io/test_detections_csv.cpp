#include "confgate/io/detections_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "confgate/core/features.hpp"
#include "confgate/io/replay_input.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::io;
using confgate::sdk::Detection;

// A 200 x 100 image, box (50, 20)-(150, 60): cx = 200/400 = 0.5,
// cy = 80/200 = 0.4, area = 100*40 / 20000 = 0.2, aspect ratio = 40/100 = 0.4.
Detection box_detection() {
  return Detection{.frame = 7,
                   .stamp = 0.25,
                   .detected = true,
                   .x1 = 50,
                   .y1 = 20,
                   .x2 = 150,
                   .y2 = 60,
                   .image_width = 200,
                   .image_height = 100,
                   .theta_gt = -12.5};  // score unknown (NaN)
}

TEST(DetectionsCsv, OptionalColumnsAndUnknownValuesAsEmptyFields) {
  const Detection d = box_detection();
  std::ostringstream both, neither;
  write_detection_csv_header(both, {.theta_gt = true, .theta_hat = true});
  write_detection_csv_row(both, d, features_of(d), {.theta_gt = true, .theta_hat = true}, 3.0);
  EXPECT_EQ(both.str(),
            "frame,stamp,cx,cy,area,aspect_ratio,score,theta_gt,theta_hat\n"
            "7,0.25,0.5,0.4,0.2,0.4,,-12.5,3\n");
  write_detection_csv_header(neither, {.theta_gt = false, .theta_hat = false});
  write_detection_csv_row(neither, d, features_of(d), {.theta_gt = false, .theta_hat = false}, 3.0);
  EXPECT_EQ(neither.str(),
            "frame,stamp,cx,cy,area,aspect_ratio,score\n"
            "7,0.25,0.5,0.4,0.2,0.4,\n");
}

TEST(DetectionsCsv, ReplayReadsBackWhatWasWritten) {
  confgate::test::TempDir dir;
  const auto file = dir.path() / "tour.csv";
  Detection d = box_detection();
  {
    std::ofstream out(file);
    write_detection_csv_header(out, {.theta_gt = true, .theta_hat = true});
    write_detection_csv_row(out, d, features_of(d), {.theta_gt = true, .theta_hat = true}, 1.0 / 3.0);
    d.frame = 8;
    d.stamp = std::nan("");
    d.score = 0.75;
    d.x2 = 130;  // box 80 x 40: cx = 180/400, area = 3200/20000, aspect ratio 0.5
    write_detection_csv_row(out, d, features_of(d), {.theta_gt = true, .theta_hat = true}, -179.0);
  }
  const ReplayInput input = read_replay_input(file, {});
  ASSERT_EQ(input.rows.size(), 2u);
  EXPECT_EQ(input.rows[0].frame, 7);
  EXPECT_EQ(input.rows[0].stamp, 0.25);
  EXPECT_EQ(input.rows[0].cx, 0.5);
  EXPECT_EQ(input.rows[0].area, 0.2);
  EXPECT_TRUE(std::isnan(input.rows[0].score));
  EXPECT_EQ(input.rows[0].theta_hat, 1.0 / 3.0);  // shortest round-trip digits read back exactly
  EXPECT_EQ(input.theta_gt[0], -12.5);
  EXPECT_EQ(input.rows[1].frame, 8);
  EXPECT_TRUE(std::isnan(input.rows[1].stamp));
  EXPECT_EQ(input.rows[1].cx, 180.0 / 400.0);
  EXPECT_EQ(input.rows[1].area, 3200.0 / 20000.0);
  EXPECT_EQ(input.rows[1].aspect_ratio, 0.5);
  EXPECT_EQ(input.rows[1].score, 0.75);
  EXPECT_EQ(input.rows[1].theta_hat, -179.0);
}

}  // namespace
