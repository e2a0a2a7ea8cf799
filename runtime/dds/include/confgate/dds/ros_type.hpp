// The TopicDataType confgate's endpoints register: the generated one, made
// to read what any ROS 2 / DDS writer sends. XCDR2 payloads (final or
// appendable, either byte order) are rewritten to XCDR1 by the type's .msg
// layout before the generated code reads them; a payload that reads as
// neither is counted and dropped, never thrown into Fast DDS.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "confgate/ros/cdr_decode.hpp"
#include "confgate/ros/message_definition.hpp"
#include "confgate/ros/xcdr.hpp"

namespace confgate::dds {

/// What the type has read, for diagnostics (shared by every endpoint of the topic).
struct PayloadCounters {
  std::atomic<std::uint64_t> xcdr1{0}, xcdr2{0}, undecodable{0};
  std::atomic<std::uint64_t> oversized{0};         // refused before decoding (also counted undecodable)
  std::atomic<const char*> last_problem{nullptr};  // static strings only
};

/// "pkg::msg::dds_::Type_" -> "pkg/msg/Type".
std::string message_name_of_dds_type(const std::string& dds_name);

/// The largest payload a reader decodes for a message: anyone on an open
/// domain can send a sample, and decoding a large one (sequences of
/// sequences) costs far more memory than its bytes. 1 MiB for
/// vision_msgs/msg/Detection2DArray (about 2,000 detections of a real
/// detector at ~460 bytes each), 64 KiB for every other confgate message.
std::size_t max_payload_bytes(const std::string& message_name) noexcept;

template <typename Generated>
class RosType : public Generated {
 public:
  RosType()
      : definition_(ros::MessageRegistry::builtin().find(message_name_of_dds_type(this->getName()))),
        max_payload_(max_payload_bytes(message_name_of_dds_type(this->getName()))) {}

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if (payload->length > max_payload_) {  // cheap: nothing decoded, nothing allocated
      ++counters_.oversized;
      ++counters_.undecodable;
      counters_.last_problem = "larger than the message's payload limit (max_payload_bytes)";
      return false;
    }
    const std::span<const std::uint8_t> bytes(payload->data, payload->length);
    auto& out = *static_cast<typename Generated::type*>(data);
    // Only XCDR2 is rewritten into scratch_, which several readers of the
    // topic may want at once; XCDR1 leaves it alone and takes no lock.
    std::unique_lock lock(scratch_mutex_, std::defer_lock);
    if (ros::is_xcdr2(ros::encapsulation_of(bytes))) lock.lock();
    const ros::CdrDecodeResult result = ros::decode_cdr(bytes, definition_, out, scratch_);
    if (!result.ok) {
      ++counters_.undecodable;
      counters_.last_problem = result.problem;
      return false;
    }
    ++(result.xcdr2 ? counters_.xcdr2 : counters_.xcdr1);
    return true;
  }

  static PayloadCounters& counters() noexcept { return counters_; }

 private:
  const ros::MessageDefinition* definition_;
  std::size_t max_payload_;
  std::mutex scratch_mutex_;
  std::vector<std::uint8_t> scratch_;
  static inline PayloadCounters counters_;
};

}  // namespace confgate::dds
