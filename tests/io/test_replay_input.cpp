#include "confgate/io/replay_input.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "confgate/core/input_error.hpp"
#include "confgate/core/stamp.hpp"
#include "confgate/io/csv.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::io;
using ::testing::HasSubstr;
using ::testing::Not;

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

// A stamp is read to the nanosecond from its text, in place or field by
// field; a double alone would be off by up to ~120 ns at today's epoch.
TEST(ReplayInput, StampsAreReadExactlyInIntegerNanoseconds) {
  confgate::test::TempDir dir;
  const auto file = dir.write("in.csv",
                              "frame,stamp,cx,cy,area,aspect_ratio,theta_hat\n"
                              "1,1797752457.617372484,0.5,0.5,0.1,1,10\n"
                              "2,2147483647.999999999,0.5,0.5,0.1,1,10\n"
                              "3, 2147483648.000000001 ,0.5,0.5,0.1,1,10\n"  // padded: the checked path
                              "4,1e10,0.5,0.5,0.1,1,10\n"                    // not plain decimal: no exact stamp
                              "5,,0.5,0.5,0.1,1,10\n");
  ReplayInputOptions lenient;
  lenient.validate_samples = false;  // the order of stamps is the gate's business here
  const auto in = read_replay_input(file, lenient);
  ASSERT_EQ(in.stamp_ns.size(), 5u);
  EXPECT_EQ(in.stamp_ns[0], 1797752457617372484);
  EXPECT_EQ(in.stamp_ns[1], 2147483647999999999);
  EXPECT_EQ(in.stamp_ns[2], 2147483648000000001);
  EXPECT_EQ(in.stamp_ns[3], kNoStamp);
  EXPECT_DOUBLE_EQ(in.rows[3].stamp, 1e10);
  EXPECT_EQ(in.stamp_ns[4], kNoStamp);
  EXPECT_EQ(sample_of_row(in, 0).stamp_ns, 1797752457617372484);
  // The double that the arithmetic uses is not that exact.
  EXPECT_NE(static_cast<std::int64_t>(in.rows[0].stamp * 1e9), 1797752457617372484);
}

// Bare rows are parsed in place, the others (padding, '+', quotes, an empty
// field) field by field: both give the same observation.
TEST(ReplayInput, RowsParsedInPlaceOrFieldByFieldReadTheSame) {
  confgate::test::TempDir dir;
  const char* header = "stream,frame,cx,cy,area,aspect_ratio,theta_hat,note,score\n";
  const char* rows[] = {
      "a,7,0.25,0.5,0.125,1.5,-12.5,x,0.75\n",              // in place
      "a, 7 ,+0.25,0.5 ,0.125,1.5,-12.5,x,0.75\n",          // padding and '+'
      "a,7,0.25,0.5,0.125,1.5,-12.5,\"x,y\",0.75\n",        // a quoted field with a comma
      "a,7,0.25,0.5,0.125,1.5,-12.5,x,\n",                  // empty score: NaN
      "a,7,2.5e-1,0.5,0.125,1.5,-1.25e1,x,0.75\r\n",        // exponents, CRLF
      "\"a\",7,0.25,0.5,0.125,1.5,-12.5,x,0.75\n",          // a quoted stream: its name unquoted
      "a,\"7\",\"0.25\",0.5,0.125,1.5,-12.5,x,\"0.75\"\n",  // quoted numbers, the last one too
  };
  for (std::size_t i = 0; i < std::size(rows); ++i) {
    SCOPED_TRACE(rows[i]);
    const auto in = read_replay_input(dir.write("in" + std::to_string(i) + ".csv", std::string(header) + rows[i]));
    ASSERT_EQ(in.rows.size(), 1u);
    const auto& o = in.rows[0];
    EXPECT_EQ(in.streams, (std::vector<std::string>{"a"}));
    EXPECT_EQ(o.frame, 7);
    EXPECT_EQ(o.cx, 0.25);
    EXPECT_EQ(o.cy, 0.5);
    EXPECT_EQ(o.area, 0.125);
    EXPECT_EQ(o.aspect_ratio, 1.5);
    EXPECT_EQ(o.theta_hat, -12.5);
    if (i == 3)
      EXPECT_TRUE(std::isnan(o.score));
    else
      EXPECT_EQ(o.score, 0.75);
    EXPECT_TRUE(std::isnan(o.stamp));  // no stamp column
  }
  // Wrong field counts and junk after a number still fail with the checked path's messages.
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1.2,10,5,extra\n"), HasSubstr("has 8 fields, the header has 7"));
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1.2,10\n"), HasSubstr("has 6 fields, the header has 7"));
  EXPECT_THAT(error_of("1,0.5x,0.5,0.1,1.2,10,5\n"), HasSubstr("is not a number"));
  EXPECT_THAT(error_of("1.0,0.5,0.5,0.1,1.2,10,5\n"), HasSubstr("is not an integer frame index"));
}

TEST(ReplayInput, MissingColumn) {
  const auto msg = error_of("1,0.5,0.5,0.1,1\n", "frame,cx,cy,area,aspect_ratio\n");
  EXPECT_THAT(msg, HasSubstr("in.csv:1: column 'theta_hat'"));
  EXPECT_THAT(msg, HasSubstr("required column is missing"));
}

TEST(ReplayInput, NonNumberNamesLineAndColumn) {
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,10,10\n2,0.5,abc,0.1,1,10,10\n"),
              HasSubstr("in.csv:3: column 'cy': 'abc' is not a number"));
}

// A field's bytes reach the terminal escaped: no ESC, no forged line.
TEST(ReplayInput, ControlBytesInAFieldAreEscapedInTheMessage) {
  const auto field = error_of("1,0.5,0.5\x1b]0;owned\x07,0.1,1,10,10\n");
  EXPECT_THAT(field, HasSubstr("column 'cy': '0.5\\x1b]0;owned\\x07' is not a number"));
  EXPECT_EQ(field.find('\x1b'), std::string::npos);
}

TEST(ReplayInput, NonFiniteRejected) {
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,nan,10\n"), HasSubstr("in.csv:2: column 'theta_hat': nan is not finite"));
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,10,inf\n"), HasSubstr("column 'theta_gt'"));
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,-1e400,10\n"),
              HasSubstr("column 'theta_hat': -inf is not finite (inf itself, or a number beyond +-1.8e308)"));
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,nan,10\n"), Not(HasSubstr("beyond")));
}

TEST(ReplayInput, AreaOutsideUnitInterval) {
  EXPECT_THAT(error_of("1,0.5,0.5,0,1,10,10\n"), HasSubstr("column 'area': 0 is outside (0, 1]"));
  EXPECT_THAT(error_of("1,0.5,0.5,1.2,1,10,10\n"), HasSubstr("outside (0, 1]"));
  confgate::test::TempDir dir;
  EXPECT_NO_THROW(read_replay_input(dir.write("ok.csv", std::string(kHeader) + "1,0.5,0.5,1,1,10,10\n")));
}

TEST(ReplayInput, FramesMustIncreaseWithinStream) {
  EXPECT_THAT(error_of("2,0.5,0.5,0.1,1,10,10\n2,0.5,0.5,0.1,1,10,10\n"),
              HasSubstr("in.csv:3: column 'frame': 2 does not increase (the previous one was 2)"));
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

// Lenient mode reads bad samples as they are (the gate rejects them, see
// test_replay.cpp); a file that is not readable still stops.
TEST(ReplayInput, LenientModeKeepsBadSamplesAsRead) {
  confgate::test::TempDir dir;
  const auto file = dir.write(
      "in.csv", std::string(kHeader) + "1,0.5,0.5,0.1,1,10,10\n2,0.5,0.5,0,1,inf,10\n2,0.5,0.5,0.1,1,12,10\n");
  ReplayInputOptions o;
  o.validate_samples = false;
  const auto in = read_replay_input(file, o);
  ASSERT_EQ(in.rows.size(), 3u);
  EXPECT_EQ(in.rows[1].area, 0.0);
  EXPECT_TRUE(std::isinf(in.rows[1].theta_hat));
  EXPECT_EQ(in.rows[2].frame, 2);
  const auto broken = dir.write("broken.csv", "frame,cx,cy,area,aspect_ratio,theta_hat\n1,x,0.5,0.1,1,10\n");
  EXPECT_THAT(confgate::test::message_of<InputError>([&] { read_replay_input(broken, o); }),
              HasSubstr("is not a number"));
}

TEST(ReplayInput, PredictionBeyondTheLimitIsNotAHeading) {
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,1e308,10\n"), HasSubstr("column 'theta_hat': 1e+308 deg is beyond +-360 deg"));
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,-361,10\n"), HasSubstr("beyond +-360"));
  confgate::test::TempDir dir;
  EXPECT_NO_THROW(read_replay_input(dir.write("ok.csv", std::string(kHeader) + "1,0.5,0.5,0.1,1,-360,10\n")));
}

// Finding 5 (issue 9): the same column twice used to take the first silently.
TEST(ReplayInput, RepeatedColumnIsAnError) {
  EXPECT_THAT(error_of("1,0.5,0.5,0.1,1,10,10,11\n", "frame,cx,cy,area,aspect_ratio,theta_hat,theta_gt,theta_hat\n"),
              HasSubstr("in.csv:1: column 'theta_hat': appears twice in the header (columns 6 and 8)"));
}

// Finding 7 (issue 9): unbounded lines; a long bad field quoted whole.
TEST(ReplayInput, OverlongLineAndLongFieldsAreBounded) {
  const std::string huge(kMaxCsvLineBytes + 10, 'x');
  EXPECT_THAT(error_of(huge + "\n"), HasSubstr("in.csv:2: line is longer than 1048576 bytes"));
  const std::string field(100000, '7');
  const auto msg = error_of("1,0.5,0.5,0.1,1,10,10\n2,0.5," + field + "z,0.1,1,10,10\n");
  EXPECT_THAT(msg, HasSubstr("in.csv:3: column 'cy': '7777"));
  EXPECT_THAT(msg, HasSubstr("...' (100001 bytes) is not a number"));
  EXPECT_LT(msg.size(), 300u);
}

TEST(ReplayInput, DevZeroFailsFastWithTheRightMessage) {
  // No newline ever: the header line hits the bound instead of the memory.
  EXPECT_THAT(confgate::test::message_of<InputError>([] { read_replay_input("/dev/zero"); }),
              HasSubstr("/dev/zero:1: line is longer than 1048576 bytes"));
}

TEST(ReplayInput, HeaderOnlyIsAnError) { EXPECT_THAT(error_of(""), HasSubstr("no rows")); }

// A file of many blocks (the reader parses about 512 KiB at a time) whose
// rows take every path: plain, quoted stream names with commas, padding,
// CRLF, blank lines. What each row must read as is known from writing it.
struct Written {
  std::string csv;
  std::vector<std::size_t> line;  // of row k
  std::vector<std::string> stream;
};
Written many_blocks(int rows, int bad_row = -1, const std::string& bad_line = "") {
  Written w;
  w.csv = "stream,frame,cx,cy,area,aspect_ratio,theta_hat\n";
  std::size_t line = 1;
  for (int i = 0; i < rows; ++i) {
    if (i % 11 == 5) {
      w.csv += i % 2 ? "\n" : "  \t\r\n";  // blank lines count, give no row
      ++line;
    }
    ++line;
    if (i == bad_row) {
      w.csv += bad_line + "\n";
      continue;
    }
    const std::string stream = i % 7 == 3 ? "s,1" : (i % 3 ? "b" : "a");
    const std::string field = i % 7 == 3 ? "\"s,1\"" : stream;
    const std::string cx = i % 5 == 1 ? " 0.25 " : std::to_string(0.001 * (i % 997));
    w.csv += field + "," + std::to_string(i) + "," + cx + ",0.5,0.1,1," + std::to_string(i % 360) +
             (i % 13 == 0 ? "\r\n" : "\n");
    w.line.push_back(line);
    w.stream.push_back(stream);
  }
  return w;
}

// Every row, line number and stream, in order, whatever the chunk size and
// however many threads parse: chunks span blocks and blocks span chunks.
TEST(ReplayInput, ParseThreadsReadEveryRowOfManyBlocksInOrder) {
  confgate::test::TempDir dir;
  const Written w = many_blocks(60000);
  const auto file = dir.write("in.csv", w.csv);
  ASSERT_GT(w.csv.size(), std::size_t{3} << 19);  // more than three blocks
  for (std::size_t threads : {0u, 1u, 2u})
    for (std::size_t chunk_rows : {std::size_t{777}, std::size_t{16384}, std::size_t{1} << 30}) {
      ReplayInputReader reader(file, {.parse_threads = threads});
      ReplayInput chunk;
      std::size_t k = 0, chunks = 0;
      while (reader.next(chunk, chunk_rows)) {
        ++chunks;
        ASSERT_LE(chunk.rows.size(), chunk_rows);
        for (std::size_t r = 0; r < chunk.rows.size(); ++r, ++k) {
          ASSERT_LT(k, w.line.size());
          const auto i = static_cast<int>(k);
          ASSERT_EQ(chunk.rows[r].frame, i) << "threads " << threads << ", chunk rows " << chunk_rows;
          ASSERT_EQ(chunk.line_of_row[r], w.line[k]) << "row " << k;
          ASSERT_EQ(chunk.streams[chunk.stream_of_row[r]], w.stream[k]) << "row " << k;
          ASSERT_EQ(chunk.rows[r].cx, i % 5 == 1 ? 0.25 : std::stod(std::to_string(0.001 * (i % 997))));
          ASSERT_EQ(chunk.rows[r].theta_hat, i % 360);
        }
      }
      EXPECT_EQ(k, w.line.size());
      EXPECT_EQ(chunks, (w.line.size() + chunk_rows - 1) / chunk_rows);
      EXPECT_EQ(reader.rows_read(), w.line.size());
      EXPECT_FALSE(reader.next(chunk, chunk_rows));  // and for good
      EXPECT_TRUE(chunk.rows.empty());
    }
}

// Deep in the file, the bad line is named by its number in the file; the
// rows before it arrive first, nothing after.
TEST(ReplayInput, ParseThreadsNameABadLineDeepInTheFile) {
  confgate::test::TempDir dir;
  const std::string too_long(kMaxCsvLineBytes + 1, '7');
  const struct {
    std::string line, message;
  } cases[] = {{"a,45000,0.5,oops,0.1,1,3", "column 'cy': 'oops' is not a number"},
               {"a,45000,0.5,0.5,0.1,1", "has 6 fields, the header has 7"},
               {"\"a,45000,0.5,0.5,0.1,1,3", "unterminated quoted field"},
               {too_long, "line is longer than 1048576 bytes"}};
  for (const auto& c : cases)
    for (std::size_t threads : {0u, 1u}) {
      const Written w = many_blocks(60000, 45000, c.line);
      const auto file = dir.write("bad.csv", w.csv);
      const std::size_t bad_line = w.line[44999] + 1 + (45000 % 11 == 5 ? 1 : 0);
      ReplayInputReader reader(file, {.parse_threads = threads});
      ReplayInput chunk;
      std::size_t rows = 0;
      const auto message = confgate::test::message_of<InputError>([&] {
        while (reader.next(chunk, 1000)) rows += chunk.rows.size();
      });
      EXPECT_THAT(message, HasSubstr("bad.csv:" + std::to_string(bad_line) + ": ")) << c.message;
      EXPECT_THAT(message, HasSubstr(c.message));
      EXPECT_EQ(rows, 45000u);  // 45 chunks before the one that holds the bad line
      EXPECT_FALSE(reader.next(chunk, 1000));
    }
}

// A last line without its newline, across a block's end; and a reader
// dropped mid-file with blocks in flight, which joins without reading on.
TEST(ReplayInput, ParseThreadsEndWithTheLastLineAndStopCleanlyMidFile) {
  confgate::test::TempDir dir;
  Written w = many_blocks(30000);
  w.csv.pop_back();  // no final newline
  const auto file = dir.write("in.csv", w.csv);
  ReplayInput all = read_replay_input(file);
  ASSERT_EQ(all.rows.size(), 30000u);
  EXPECT_EQ(all.rows.back().frame, 29999);
  EXPECT_EQ(all.line_of_row.back(), w.line.back());
  for (int i = 0; i < 20; ++i) {
    ReplayInputReader reader(file, {.parse_threads = 1});
    ReplayInput chunk;
    if (i % 2) {
      EXPECT_TRUE(reader.next(chunk, 100));
    }
  }
}
}  // namespace
