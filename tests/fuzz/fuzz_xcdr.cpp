// Arbitrary payloads into the types every confgate reader registers (XCDR1
// or XCDR2, as a DDS writer would send them): deserialize never throws into
// Fast DDS, and a vision frame that decodes goes through detection
// selection to a sample the gate's checks either accept or reject.
#include <cstdlib>
#include <cstring>

#include "confgate/dds/ros_type.hpp"
#include "confgate/node/vision_input.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"
#include "confgate_msgs/msg/HeadingCommandPubSubTypes.h"
#include "vision_msgs/msg/Detection2DArrayPubSubTypes.h"

namespace {
template <typename PubSub, typename T>
bool decode(const std::uint8_t* data, std::size_t size, T& out) {
  static confgate::dds::RosType<PubSub> type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  return type.deserialize(&payload, &out);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > (1u << 20)) return 0;
  confgate_msgs::msg::Detection d;
  (void)decode<confgate_msgs::msg::DetectionPubSubType>(data, size, d);
  confgate_msgs::msg::HeadingCommand c;
  (void)decode<confgate_msgs::msg::HeadingCommandPubSubType>(data, size, c);
  vision_msgs::msg::Detection2DArray a;
  if (decode<vision_msgs::msg::Detection2DArrayPubSubType>(data, size, a)) {
    confgate::core::Sample s;
    if (confgate::node::select_detection(a, {640, 480, "", 0.0}, 1, s)) {
      // Whatever the box, the gate's content check decides; it must not crash on it.
      (void)confgate::core::check_sample_content(s, {}, 1e9);
    }
  }
  return 0;
}
