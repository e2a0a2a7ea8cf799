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

TEST(ReplayInput, CentreFarOutsideTheImage) {
  EXPECT_THAT(error_of("1,1.6,0.5,0.1,1,10,10\n"), HasSubstr("in.csv:2: column 'cx': 1.6 is far outside the image"));
  EXPECT_THAT(error_of("1,0.5,-0.7,0.1,1,10,10\n"), HasSubstr("column 'cy'"));
}

TEST(ReplayInput, StampGoingBackWithinAStream) {
  const auto msg = error_of("1,0.5,0.5,0.1,1,10,10,2.0\n2,0.5,0.5,0.1,1,10,10,1.5\n",
                            "frame,cx,cy,area,aspect_ratio,theta_hat,theta_gt,stamp\n");
  EXPECT_THAT(msg, HasSubstr("in.csv:3: column 'stamp': 1.5 is earlier than the stream's previous stamp 2"));
}

// Reject mode: each bad sample is kept as a row with theta_hat NaN, counted
// with its reason; good rows around it are untouched; gaps are counted.
TEST(ReplayInput, RejectModeCountsEachBadSampleWithItsReason) {
  confgate::test::TempDir dir;
  const auto file = dir.write("in.csv",
                              "frame,cx,cy,area,aspect_ratio,theta_hat,theta_gt\n"
                              "1,0.5,0.5,0.1,1,10,10\n"   // ok
                              "2,0.5,0.5,0,1,10,10\n"     // area 0
                              "3,0.5,0.5,0.1,1,inf,10\n"  // theta_hat Inf
                              "3,0.5,0.5,0.1,1,12,10\n"   // ok (frame 3 was rejected, so this one increases)
                              "3,0.5,0.5,0.1,1,12,10\n"   // frame repeated
                              "4,2.0,0.5,0.1,1,12,10\n"   // cx far outside
                              "5,0.5,0.5,0.1,0,12,10\n"   // zero-height box
                              "9,0.5,0.5,0.1,1,13,10\n");  // ok; frames 4..8 never accepted: 5 skipped
  ReplayInputOptions o;
  o.reject_bad_samples = true;
  const auto in = read_replay_input(file, o);
  using R = SampleRejection;
  EXPECT_EQ(in.rejection_of_row, (std::vector<R>{R::kNone, R::kArea, R::kNonFinite, R::kNone, R::kFrameOrder, R::kCentre,
                                                 R::kAspectRatio, R::kNone}));
  EXPECT_EQ(in.rejected, 5u);
  EXPECT_EQ(in.skipped_frames, 1u + 5u);  // 1 -> 3 and 3 -> 9
  for (std::size_t r = 0; r < in.rows.size(); ++r)
    EXPECT_EQ(std::isnan(in.rows[r].theta_hat), in.rejection_of_row[r] != R::kNone) << r;
  ASSERT_EQ(in.first_rejections.size(), 5u);
  EXPECT_EQ(in.first_rejections[0].line, 3u);
  EXPECT_THAT(in.first_rejections[0].detail, HasSubstr("area: 0 is outside (0, 1]"));
  // A file that is not readable still stops, in either mode.
  const auto broken = dir.write("broken.csv", "frame,cx,cy,area,aspect_ratio,theta_hat\n1,x,0.5,0.1,1,10\n");
  EXPECT_THAT(confgate::test::message_of<InputError>([&] { read_replay_input(broken, o); }), HasSubstr("is not a number"));
}

TEST(ReplayInput, HeaderOnlyIsAnError) { EXPECT_THAT(error_of(""), HasSubstr("no rows")); }
}  // namespace
