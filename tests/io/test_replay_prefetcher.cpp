#include "confgate/io/replay_prefetcher.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "confgate/core/input_error.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::io;

std::string rows(int n, int bad_line = -1) {
  std::string csv = "stream,frame,cx,cy,area,aspect_ratio,theta_hat\n";
  for (int i = 0; i < n; ++i)
    csv += std::string(i % 2 ? "b" : "a") + "," + std::to_string(i) + ",0.5,0.5," +
           (i + 2 == bad_line ? std::string("oops") : std::string("0.1")) + ",1," + std::to_string(i) + "\n";
  return csv;
}

// The same chunks, in the same order, as the reader gives alone; false for
// good after the end. Repeated: the read after the last chunk races with
// handing that chunk over, and losing it must never happen.
TEST(ReplayPrefetcher, GivesTheReadersChunksInOrder) {
  confgate::test::TempDir dir;
  const auto file = dir.write("in.csv", rows(23));
  for (int repeat = 0; repeat < 200; ++repeat) {
    ReplayInputReader direct(file);
    ReplayInputReader ahead(file);
    ReplayPrefetcher prefetcher(ahead, 5);
    ReplayInput a, b;
    std::size_t chunks = 0;
    for (;;) {
      const bool more = direct.next(a, 5);
      ASSERT_EQ(prefetcher.next(b), more) << "chunk " << chunks << ", repeat " << repeat;
      if (!more) break;
      ++chunks;
      ASSERT_EQ(a.rows.size(), b.rows.size());
      for (std::size_t r = 0; r < a.rows.size(); ++r) {
        EXPECT_EQ(a.rows[r].frame, b.rows[r].frame);
        EXPECT_EQ(a.line_of_row[r], b.line_of_row[r]);
        EXPECT_EQ(a.streams[a.stream_of_row[r]], b.streams[b.stream_of_row[r]]);
      }
    }
    EXPECT_EQ(chunks, 5u);  // 5 + 5 + 5 + 5 + 3
    EXPECT_EQ(b.streams, (std::vector<std::string>{"a", "b"}));
    EXPECT_FALSE(prefetcher.next(b));
    EXPECT_TRUE(b.rows.empty());
  }
}

// A bad line in the third chunk: two chunks arrive, then the reader's own error, naming the line.
TEST(ReplayPrefetcher, RethrowsTheReadersErrorAtItsChunk) {
  confgate::test::TempDir dir;
  ReplayInputReader reader(dir.write("in.csv", rows(30, 13)));
  ReplayPrefetcher prefetcher(reader, 5);
  ReplayInput chunk;
  EXPECT_TRUE(prefetcher.next(chunk));
  EXPECT_TRUE(prefetcher.next(chunk));
  EXPECT_THAT(confgate::test::message_of<InputError>([&] { prefetcher.next(chunk); }),
              ::testing::AllOf(::testing::HasSubstr(":13"), ::testing::HasSubstr("not a number")));
  EXPECT_FALSE(prefetcher.next(chunk));
}

// Destroyed with a read in flight or pending: joins without reading on.
TEST(ReplayPrefetcher, StopsCleanlyMidFile) {
  confgate::test::TempDir dir;
  const auto file = dir.write("in.csv", rows(100));
  for (int i = 0; i < 20; ++i) {
    ReplayInputReader reader(file);
    ReplayPrefetcher prefetcher(reader, 3);
    ReplayInput chunk;
    if (i % 2) {
      EXPECT_TRUE(prefetcher.next(chunk));
    }
  }
}

}  // namespace
