#include "confgate/node/recorder.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <vector>

#include <unistd.h>
#include "confgate/io/mcap.hpp"

namespace {
using confgate::node::Recorder;

// A full disk costs the caller nothing: sample() only queues; the failure
// is counted on the recorder's own thread.
TEST(Recorder, AFullDiskNeverBlocksTheCallerAndIsCounted) {
  Recorder r("/dev/full", "");
  r.declare("rt/uav1/heading_command", "confgate_msgs::msg::dds_::HeadingCommand_", true, {}, 10);
  const std::vector<std::uint8_t> payload(600 << 10, 0);  // 600 KiB each: a chunk per two samples
  const auto begin = std::chrono::steady_clock::now();
  for (int i = 0; i < 200; ++i) r.sample("rt/uav1/heading_command", true, payload.data(), payload.size());
  const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  r.drain(10.0);
  EXPECT_LT(spent, 2.0);  // 120 MB copied at most, nothing written on this thread
  EXPECT_GE(r.failed() + r.dropped(), 1u);
  EXPECT_EQ(r.recorded() + r.failed() + r.dropped(), 200u);
  EXPECT_ANY_THROW(r.close());  // the file cannot be finished: said once, here
}

// Every sample is written, and a closed file reads back whole.
TEST(Recorder, WhatIsQueuedIsWrittenBeforeTheFileCloses) {
  const auto file =
      std::filesystem::temp_directory_path() / ("confgate_recorder_" + std::to_string(getpid()) + ".mcap");
  {
    Recorder r(file, "zstd");
    r.declare("rt/uav1/heading_command", "confgate_msgs::msg::dds_::HeadingCommand_", true, {}, 10);
    const std::uint8_t payload[8] = {0, 1, 0, 0, 1, 2, 3, 4};
    for (int i = 0; i < 1000; ++i) r.sample("rt/uav1/heading_command", true, payload, sizeof payload);
    r.close();
    EXPECT_EQ(r.recorded(), 1000u);
    EXPECT_EQ(r.dropped(), 0u);
  }
  std::size_t messages = 0;
  confgate::io::mcap::for_each_message(file, [&](const confgate::io::mcap::MessageView&) { ++messages; });
  EXPECT_EQ(messages, 1000u);
  std::filesystem::remove(file);
  EXPECT_EQ(confgate::node::restart_recording("/d/run.mcap", 2), std::filesystem::path("/d/run.restart2.mcap"));
}

}  // namespace
