#include "confgate/io/output_file.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "confgate/core/input_error.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::io;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

TEST(OutputFile, NothingAppearsWithoutCommit) {
  confgate::test::TempDir dir;
  const auto target = dir.path() / "out.csv";
  {
    OutputFile w(target);
    w.stream() << "partial";
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir.path()));
  {
    OutputFile w(target);
    w.stream() << "done";
    w.commit();
  }
  EXPECT_TRUE(fs::exists(target));
}

TEST(OutputFile, AFifoIsWrittenInPlaceNeverReplaced) {
  confgate::test::TempDir dir;
  const auto fifo = dir.path() / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  {
    // Open the reading end first (non-blocking), so the writer's open returns.
    const int fd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
    ASSERT_GE(fd, 0);
    OutputFile w(fifo);
    w.stream() << "row\n";
    w.commit();
    char buffer[16] = {};
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    ::close(fd);
    received.assign(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
  }
  EXPECT_EQ(received, "row\n");
  struct stat st {};
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_TRUE(is_stream_target(fifo));
  EXPECT_TRUE(is_stream_target("-"));
  EXPECT_TRUE(is_stream_target("/dev/null"));
  EXPECT_FALSE(is_stream_target(dir.path() / "missing.csv"));
}

TEST(CheckDistinctPaths, RefusesAnOutputThatIsAnInputOrAnotherOutput) {
  confgate::test::TempDir dir;
  const auto input = dir.write("in.csv", "x\n");
  const auto hard = dir.path() / "hard.csv";
  fs::create_hard_link(input, hard);
  const auto dotted = dir.path() / "sub" / ".." / "in.csv";
  fs::create_directory(dir.path() / "sub");
  const NamedPath inputs[] = {{"the input", input}};
  for (const fs::path& same : {fs::path(input), hard, dotted}) {
    const NamedPath outputs[] = {{"--out", same}};
    EXPECT_THAT(confgate::test::message_of<InputError>([&] { check_distinct_paths(inputs, outputs); }),
                HasSubstr("the output of --out is the same file as the input"))
        << same;
  }
  const NamedPath two[] = {{"--out", dir.path() / "a.csv"}, {"--metrics", dir.path() / "sub" / ".." / "a.csv"}};
  EXPECT_THAT(confgate::test::message_of<InputError>([&] { check_distinct_paths(inputs, two); }),
              HasSubstr("the output of --metrics is the same file as that of --out"));
  // Devices, "-" and unset outputs may repeat.
  const NamedPath streams[] = {
      {"--out", "/dev/null"}, {"--metrics", "/dev/null"}, {"--log", "-"}, {"--x", ""}, {"--y", ""}};
  EXPECT_NO_THROW(check_distinct_paths(inputs, streams));
}

}  // namespace
