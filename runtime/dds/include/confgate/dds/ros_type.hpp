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

#include "confgate/ros/message_definition.hpp"
#include "confgate/ros/xcdr.hpp"

namespace confgate::dds {

/// What the type has read, for diagnostics (shared by every endpoint of the topic).
struct PayloadCounters {
  std::atomic<std::uint64_t> xcdr1{0}, xcdr2{0}, undecodable{0};
  std::atomic<const char*> last_problem{nullptr};  // static strings only
};

/// "pkg::msg::dds_::Type_" -> "pkg/msg/Type".
std::string message_name_of_dds_type(const std::string& dds_name);

template <typename Generated>
class RosType : public Generated {
 public:
  RosType() : definition_(ros::MessageRegistry::builtin().find(message_name_of_dds_type(this->getName()))) {}

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    const std::span<const std::uint8_t> bytes(payload->data, payload->length);
    const std::uint16_t encapsulation = ros::encapsulation_of(bytes);
    if (!ros::is_xcdr2(encapsulation)) {
      if (encapsulation > 0x0001) return reject("not a CDR payload (unknown encapsulation)");
      ++counters_.xcdr1;
      return read(payload, data);
    }
    if (definition_ == nullptr) return reject("XCDR2 payload of a type without a .msg definition");
    std::lock_guard lock(scratch_mutex_);  // several readers of the topic may deserialize at once
    if (const char* problem = ros::xcdr2_to_xcdr1(ros::MessageRegistry::builtin(), *definition_, bytes, scratch_))
      return reject(problem);
    eprosima::fastrtps::rtps::SerializedPayload_t xcdr1;
    xcdr1.data = scratch_.data();
    xcdr1.length = xcdr1.max_size = static_cast<std::uint32_t>(scratch_.size());
    const bool ok = read(&xcdr1, data);
    xcdr1.data = nullptr;  // ours, not the payload's to free
    xcdr1.max_size = 0;
    if (ok) ++counters_.xcdr2;
    return ok;
  }

  static PayloadCounters& counters() noexcept { return counters_; }

 private:
  bool read(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) noexcept {
    try {
      if (Generated::deserialize(payload, data)) return true;
      return reject("the payload is shorter than its type");
    } catch (...) {  // fastcdr throws on malformed encapsulations and lengths
      return reject("the payload does not read as its type");
    }
  }
  bool reject(const char* why) noexcept {
    ++counters_.undecodable;
    counters_.last_problem = why;
    return false;
  }
  const ros::MessageDefinition* definition_;
  std::mutex scratch_mutex_;
  std::vector<std::uint8_t> scratch_;
  static inline PayloadCounters counters_;
};

}  // namespace confgate::dds
