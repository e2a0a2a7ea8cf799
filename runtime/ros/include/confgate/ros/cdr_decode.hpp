// A ROS 2 payload (XCDR1, or XCDR2 rewritten as XCDR1 by its .msg
// definition) read into a fastddsgen type with Fast CDR alone: what the DDS
// readers (dds/ros_type.hpp) and the bag reader (node/bag_input.hpp) share,
// without the bag reader needing Fast DDS itself.
#pragma once

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/NotEnoughMemoryException.h>

#include <cstdint>
#include <span>
#include <vector>

#include "confgate/ros/message_definition.hpp"
#include "confgate/ros/xcdr.hpp"

namespace confgate::ros {

struct CdrDecodeResult {
  bool ok = false;
  bool xcdr2 = false;             // the payload was XCDR2
  const char* problem = nullptr;  // a static string when !ok
};

/// Reads `bytes` (encapsulation header first) into `out`, a fastddsgen type
/// (a deserialize(eprosima::fastcdr::Cdr&) member). An XCDR2 payload needs
/// `definition` and is rewritten into `scratch` first. Never throws.
template <typename Generated>
CdrDecodeResult decode_cdr(std::span<const std::uint8_t> bytes, const MessageDefinition* definition, Generated& out,
                           std::vector<std::uint8_t>& scratch) noexcept {
  CdrDecodeResult result;
  const std::uint16_t encapsulation = encapsulation_of(bytes);
  result.xcdr2 = is_xcdr2(encapsulation);
  std::span<const std::uint8_t> xcdr1 = bytes;
  if (!result.xcdr2) {
    if (encapsulation > 0x0001) {
      result.problem = "not a CDR payload (unknown encapsulation)";
      return result;
    }
  } else {
    if (definition == nullptr) {
      result.problem = "XCDR2 payload of a type without a .msg definition";
      return result;
    }
    if ((result.problem = xcdr2_to_xcdr1(MessageRegistry::builtin(), *definition, bytes, scratch))) return result;
    xcdr1 = scratch;
  }
  try {
    // Fast CDR only reads through this pointer.
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(const_cast<std::uint8_t*>(xcdr1.data())),
                                         xcdr1.size());
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    out.deserialize(cdr);
  } catch (const eprosima::fastcdr::exception::NotEnoughMemoryException&) {
    result.problem = "the payload is shorter than its type";
    return result;
  } catch (...) {  // Fast CDR throws on malformed encapsulations and lengths
    result.problem = "the payload does not read as its type";
    return result;
  }
  result.ok = true;
  return result;
}

}  // namespace confgate::ros
