// XCDR2 payloads read by confgate's XCDR1 (classic CDR) types. A DDS writer
// may offer XCDR2 (Cyclone DDS with a data-representation QoS, other vendors
// with appendable types: what rosidl's IDL becomes without @final); Fast DDS
// 2.9's generated types read XCDR1 only. This rewrites such a payload, by
// the type's .msg layout, into XCDR1 little endian.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "confgate/ros/message_definition.hpp"

namespace confgate::ros {

/// The RTPS encapsulation identifier: the first two bytes of a serialized
/// payload, big endian.
enum class Encapsulation : std::uint16_t {
  kCdrBe = 0x0000,
  kCdrLe = 0x0001,
  kPlCdrBe = 0x0002,
  kPlCdrLe = 0x0003,
  kCdr2Be = 0x0006,
  kCdr2Le = 0x0007,  // XCDR2, final types
  kDCdr2Be = 0x0008,
  kDCdr2Le = 0x0009,  // XCDR2, appendable types (delimited)
  kPlCdr2Be = 0x000a,
  kPlCdr2Le = 0x000b,  // XCDR2, mutable types
};

/// Empty payloads read as 0xffff (no such identifier).
std::uint16_t encapsulation_of(std::span<const std::uint8_t> payload) noexcept;
bool is_xcdr2(std::uint16_t encapsulation) noexcept;

/// Rewrites `payload` (XCDR2, final or appendable, either byte order) of
/// message `type` as XCDR1 little endian into `out`, whose capacity is
/// reused. Appendable members a newer writer appended are skipped. Returns
/// null on success, otherwise why not (a static string). Never throws; no
/// allocation once `out` has grown to the largest payload.
const char* xcdr2_to_xcdr1(const MessageRegistry& registry, const MessageDefinition& type,
                           std::span<const std::uint8_t> payload, std::vector<std::uint8_t>& out) noexcept;

}  // namespace confgate::ros
