#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "confgate/node/bag_input.hpp"

namespace {
using confgate::node::vision_input_of;
using confgate::node::VisionInput;

confgate::io::mcap::Channel channel(confgate::io::mcap::StringMap metadata) {
  confgate::io::mcap::Channel c;
  c.topic = "/uav1/detections_2d";
  c.metadata = std::move(metadata);
  return c;
}

std::string error_of(const confgate::io::mcap::Channel& c, const VisionInput& flags) {
  try {
    (void)vision_input_of("run.mcap", c.topic, c, flags);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(BagInput, AConfgateRecordingSaysWhatReplayNeeds) {
  const auto c = channel({{"offered_qos_profiles", "- history: 1"},
                          {"confgate.image_width", "1280"},
                          {"confgate.image_height", "720"},
                          {"confgate.class_id", "ugv"},
                          {"confgate.min_score", "0.25"}});
  const VisionInput v = vision_input_of("run.mcap", c.topic, c, {});
  EXPECT_EQ(v.image_width, 1280.0);
  EXPECT_EQ(v.image_height, 720.0);
  EXPECT_EQ(v.class_id, "ugv");
  EXPECT_EQ(v.min_score, 0.25);
}

TEST(BagInput, FlagsWinOverTheRecording) {
  const auto c = channel({{"confgate.image_width", "1280"}, {"confgate.image_height", "720"}});
  VisionInput flags;
  flags.image_width = 640;
  flags.class_id = "car";
  const VisionInput v = vision_input_of("run.mcap", c.topic, c, flags);
  EXPECT_EQ(v.image_width, 640.0);
  EXPECT_EQ(v.image_height, 720.0);
  EXPECT_EQ(v.class_id, "car");
}

TEST(BagInput, EveryMissingFlagIsNamedInOneMessage) {
  // A bag of a stock ROS 2 detector: no confgate metadata.
  EXPECT_EQ(error_of(channel({}), {}),
            "run.mcap: /uav1/detections_2d carries vision_msgs/msg/Detection2DArray (boxes in pixels) and the bag "
            "does not record the camera's image size: give --image-width PX and --image-height PX");
  VisionInput width_only;
  width_only.image_width = 640;
  EXPECT_EQ(error_of(channel({}), width_only).substr(error_of(channel({}), width_only).rfind("give")),
            "give --image-height PX");
  // Garbage in the metadata is no size.
  EXPECT_NE(error_of(channel({{"confgate.image_width", "nan"}, {"confgate.image_height", "1e300"}}), {}), "");
  EXPECT_NE(error_of(channel({{"confgate.image_width", "-640"}, {"confgate.image_height", "640px"}}), {}), "");
}

}  // namespace
