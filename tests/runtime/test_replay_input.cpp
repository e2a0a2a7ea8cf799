#include "confgate/runtime/replay_input.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "confgate/runtime/input_error.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::runtime;
using ::testing::HasSubstr;

const char* kHeader = "frame,cx,cy,area,aspect_ratio,theta_hat,theta_gt\n";

std::string error_of(const std::string& body, const char* header = kHeader) {
  confgate::test::TempDir dir;
  const auto file = dir.write("in.csv", std::string(header) + body);
  return confgate::test::message_of<InputError>([&] { read_replay_input(file); });
}

TEST(ReplayInput, ReadsStreamsAndOptionalColumns) {
  confgate::test::TempDir dir;
  const auto file = dir.write("in.csv",
                              "stream,frame,cx,cy,area,aspect_ratio,theta_hat,extra,stamp\n"
                              "ugv1,1,0.5,0.5,0.1,1.2,10,zzz,0.0\n"
                              "ugv2,1,0.4,0.5,0.2,1.0,20,zzz,\n"
                              "ugv1,2,0.5,0.5,0.1,1.2,11,zzz,0.033\n");
  const auto in = read_replay_input(file);
  EXPECT_EQ(in.streams, (std::vector<std::string>{"ugv1", "ugv2"}));
  EXPECT_EQ(in.stream_of_row, (std::vector<std::uint32_t>{0, 1, 0}));
  EXPECT_FALSE(in.has_ground_truth);
  EXPECT_TRUE(std::isnan(in.theta_gt[0]));
  EXPECT_DOUBLE_EQ(in.rows[2].theta_hat, 11.0);
  EXPECT_DOUBLE_EQ(in.rows[2].stamp, 0.033);
  EXPECT_TRUE(std::isnan(in.rows[1].stamp));
  EXPECT_EQ(in.line_of_row[2], 4u);
}

TEST(ReplayInput, MissingColumn) {
  const auto msg = error_of("1,0.5,0.5,0.1,1\n", "frame,cx,cy,area,aspect_ratio\n");
  EXPECT_THAT(msg, HasSubstr("in.csv:1: column 'theta_hat'"));
  EXPECT_THAT(msg, HasSubstr("required column is missing"));
}

TEST(ReplayInput, NonNumberNamesLineAndColumn) {
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,10,10\n2,0.5,abc,0.1,1,10,10\n"), HasSubstr("in.csv:3: column 'cy': 'abc' is not a number"));
}

TEST(ReplayInput, NonFiniteRejected) {
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,nan,10\n"), HasSubstr("in.csv:2: column 'theta_hat': 'nan' is not finite"));
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,10,inf\n"), HasSubstr("column 'theta_gt'"));
}

TEST(ReplayInput, AreaOutsideUnitInterval) {
  EXPECT_THAT(error_of("1,0.5,0.5,0,1,10,10\n"), HasSubstr("column 'area': 0 is outside (0, 1]"));
  EXPECT_THAT(error_of("1,0.5,0.5,1.2,1,10,10\n"), HasSubstr("outside (0, 1]"));
  confgate::test::TempDir dir;
  EXPECT_NO_THROW(read_replay_input(dir.write("ok.csv", std::string(kHeader) + "1,0.5,0.5,1,1,10,10\n")));
}

TEST(ReplayInput, FramesMustIncreaseWithinStream) {
  EXPECT_THAT(error_of("2,0.5,0.5,0.1,1,10,10\n2,0.5,0.5,0.1,1,10,10\n"),
              HasSubstr("in.csv:3: column 'frame': 2 does not increase (previous frame was 2)"));
  EXPECT_THAT(error_of("1.5,0.5,0.5,0.1,1,10,10\n"), HasSubstr("not an integer"));
}

TEST(ReplayInput, NonPositiveAspectRatio) {
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,0,10,10\n"), HasSubstr("column 'aspect_ratio'"));
}

TEST(ReplayInput, HeaderOnlyIsAnError) { EXPECT_THAT(error_of(""), HasSubstr("no rows")); }
}  // namespace
