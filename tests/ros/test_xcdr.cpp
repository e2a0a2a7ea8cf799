// XCDR2 -> XCDR1 against payloads Cyclone DDS serialized (an independent
// implementation; tests/interop/cyclone_xcdr2_samples.c), final and
// appendable, read back through the Fast DDS generated types.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "confgate/dds/ros_type.hpp"
#include "confgate/ros/message_definition.hpp"
#include "confgate/ros/xcdr.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"
#include "vision_msgs/msg/Detection2DArrayPubSubTypes.h"

namespace {
using confgate::ros::MessageRegistry;

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs the Cyclone program once per variant; its files, by variant.
std::filesystem::path cyclone_samples(const std::string& variant) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("confgate_xcdr2_" + variant + "_" + std::to_string(getpid()));
  if (std::filesystem::exists(dir / "detection2darray.cdr")) return dir;
  std::filesystem::create_directories(dir);
  const std::string program = variant == "final" ? CONFGATE_CYCLONE_XCDR2_FINAL : CONFGATE_CYCLONE_XCDR2_APPENDABLE;
  // A private domain on loopback: the samples never leave this process anyway.
  const std::string command =
      "CYCLONEDDS_URI='<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/>"
      "</Interfaces></General></Domain></CycloneDDS>' " +
      program + " " + std::to_string(200 + getpid() % 10) + " " + dir.string();
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  return dir;
}

template <typename PubSub, typename T>
bool read_as(const std::vector<std::uint8_t>& bytes, T& out) {
  confgate::dds::RosType<PubSub> type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bytes.size());
  return type.deserialize(&payload, &out);
}

class CycloneXcdr2 : public ::testing::TestWithParam<std::string> {};

TEST_P(CycloneXcdr2, DetectionReadsFieldForField) {
  const auto bytes = read_bytes(cyclone_samples(GetParam()) / "detection.cdr");
  ASSERT_GE(bytes.size(), 8u);
  EXPECT_EQ(confgate::ros::encapsulation_of(bytes), GetParam() == "final" ? 0x0007 : 0x0009);
  confgate_msgs::msg::Detection d;
  ASSERT_TRUE((read_as<confgate_msgs::msg::DetectionPubSubType>(bytes, d)));
  EXPECT_EQ(d.header().stamp().sec(), 1700000000);
  EXPECT_EQ(d.header().stamp().nanosec(), 250000000u);
  EXPECT_EQ(d.header().frame_id(), "cam");
  EXPECT_EQ(d.stream_id(), "uav7");
  EXPECT_EQ(d.sequence_number(), 42u);
  EXPECT_EQ(d.cx(), 0.25);
  EXPECT_EQ(d.cy(), 0.75);
  EXPECT_EQ(d.area(), 0.0625);
  EXPECT_EQ(d.aspect_ratio(), 1.5);
  EXPECT_EQ(d.score(), 0.875);
  EXPECT_EQ(d.image_width(), 640u);
  EXPECT_EQ(d.image_height(), 480u);
  EXPECT_TRUE(d.has_prediction());
  EXPECT_EQ(d.prediction(), -12.5);
  EXPECT_EQ(d.ground_truth(), 33.0);
}

TEST_P(CycloneXcdr2, Detection2DArrayReadsNestedSequencesAndArrays) {
  const auto bytes = read_bytes(cyclone_samples(GetParam()) / "detection2darray.cdr");
  vision_msgs::msg::Detection2DArray a;
  ASSERT_TRUE((read_as<vision_msgs::msg::Detection2DArrayPubSubType>(bytes, a)));
  EXPECT_EQ(a.header().stamp().sec(), 1700000001);
  EXPECT_EQ(a.header().stamp().nanosec(), 5u);
  EXPECT_EQ(a.header().frame_id(), "camera_optical");
  ASSERT_EQ(a.detections().size(), 2u);
  const auto& first = a.detections()[0];
  EXPECT_EQ(first.header().frame_id(), "a");
  ASSERT_EQ(first.results().size(), 2u);
  EXPECT_EQ(first.results()[0].hypothesis().class_id(), "person");
  EXPECT_EQ(first.results()[0].hypothesis().score(), 0.5);
  EXPECT_EQ(first.results()[0].pose().pose().orientation().w(), 1.0);
  EXPECT_EQ(first.results()[0].pose().covariance()[35], 9.0);
  EXPECT_EQ(first.results()[1].hypothesis().class_id(), "ugv");
  EXPECT_EQ(first.results()[1].hypothesis().score(), 0.75);
  EXPECT_EQ(first.results()[1].pose().pose().position().z(), -2.0);
  EXPECT_EQ(first.bbox().center().position().x(), 320.0);
  EXPECT_EQ(first.bbox().center().position().y(), 240.0);
  EXPECT_EQ(first.bbox().center().theta(), 0.125);
  EXPECT_EQ(first.bbox().size_x(), 64.0);
  EXPECT_EQ(first.bbox().size_y(), 32.0);
  EXPECT_EQ(first.id(), "first");
  const auto& second = a.detections()[1];
  EXPECT_EQ(second.header().stamp().sec(), 7);
  EXPECT_EQ(second.header().frame_id(), "bb");
  EXPECT_TRUE(second.results().empty());
  EXPECT_EQ(second.bbox().size_x(), 1.0);
  EXPECT_EQ(second.id(), "");
}

TEST_P(CycloneXcdr2, EveryTruncationIsRefusedNeverRead) {
  const auto bytes = read_bytes(cyclone_samples(GetParam()) / "detection2darray.cdr");
  const auto* def = MessageRegistry::builtin().find("vision_msgs/msg/Detection2DArray");
  ASSERT_NE(def, nullptr);
  std::vector<std::uint8_t> out;
  ASSERT_EQ(confgate::ros::xcdr2_to_xcdr1(MessageRegistry::builtin(), *def, bytes, out), nullptr);
  // Cutting the payload anywhere inside its last detection must fail cleanly (ASan watches).
  for (std::size_t n = 4; n + 8 < bytes.size(); ++n) {
    const std::span<const std::uint8_t> cut(bytes.data(), n);
    EXPECT_NE(confgate::ros::xcdr2_to_xcdr1(MessageRegistry::builtin(), *def, cut, out), nullptr) << n;
  }
}

INSTANTIATE_TEST_SUITE_P(FinalAndAppendable, CycloneXcdr2, ::testing::Values("final", "appendable"));

TEST(Xcdr, Xcdr1PayloadsGoStraightToTheGeneratedType) {
  // Detection written by Fast DDS's own serializer, read back.
  confgate_msgs::msg::Detection d;
  d.sequence_number(9);
  d.cx(0.5);
  d.header().frame_id("f");
  confgate::dds::RosType<confgate_msgs::msg::DetectionPubSubType> type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&d)());
  ASSERT_TRUE(type.serialize(&d, &payload));
  EXPECT_EQ(confgate::ros::encapsulation_of({payload.data, payload.length}), 0x0001);
  confgate_msgs::msg::Detection back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  EXPECT_EQ(back.sequence_number(), 9u);
  EXPECT_EQ(back.header().frame_id(), "f");
}

TEST(Xcdr, MalformedPayloadsAreCountedNotThrown) {
  confgate::dds::RosType<confgate_msgs::msg::DetectionPubSubType> type;
  auto& counters = confgate::dds::RosType<confgate_msgs::msg::DetectionPubSubType>::counters();
  const auto before = counters.undecodable.load();
  confgate_msgs::msg::Detection d;
  for (const std::vector<std::uint8_t>& bytes :
       {std::vector<std::uint8_t>{0x00, 0x01, 0x00, 0x00, 0xff, 0xff, 0xff, 0x7f},  // string length 2^31
        std::vector<std::uint8_t>{0x00, 0x07, 0x00, 0x00, 0x01},                    // XCDR2, cut short
        std::vector<std::uint8_t>{0x00, 0x0b, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},  // PL_CDR2 (mutable)
        std::vector<std::uint8_t>{0x12, 0x34, 0x00, 0x00}}) {                       // no such encapsulation
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
    std::copy(bytes.begin(), bytes.end(), payload.data);
    payload.length = static_cast<std::uint32_t>(bytes.size());
    EXPECT_FALSE(type.deserialize(&payload, &d));
  }
  EXPECT_EQ(counters.undecodable.load() - before, 4u);
}

TEST(Xcdr, AppendedMembersOfANewerWriterAreSkipped) {
  // Point2D {x, y} appendable, with one extra float64 a newer definition appended.
  std::vector<std::uint8_t> in = {0x00, 0x09, 0x00, 0x00, 24, 0, 0, 0};
  const auto put = [&](double v) {
    std::uint8_t b[8];
    std::memcpy(b, &v, 8);
    in.insert(in.end(), b, b + 8);
  };
  put(1.5);
  put(-2.0);
  put(99.0);
  const auto* def = MessageRegistry::builtin().find("vision_msgs/Point2D");
  ASSERT_NE(def, nullptr);
  std::vector<std::uint8_t> out;
  ASSERT_EQ(confgate::ros::xcdr2_to_xcdr1(MessageRegistry::builtin(), *def, in, out), nullptr);
  ASSERT_EQ(out.size(), 4u + 16u);
  double x = 0, y = 0;
  std::memcpy(&x, out.data() + 4, 8);
  std::memcpy(&y, out.data() + 12, 8);
  EXPECT_EQ(x, 1.5);
  EXPECT_EQ(y, -2.0);
}

}  // namespace
