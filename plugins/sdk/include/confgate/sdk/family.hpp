// Maps each plugin interface to its family id and base-class name.
#pragma once

#include <cstdint>

#include "confgate/sdk/abi.hpp"

namespace confgate::sdk {

class ReliabilityProxy;
class HoldPolicy;
class HeadingPredictor;
class DetectionSource;

template <typename Base>
struct FamilyTraits;  // specialised once per interface

template <>
struct FamilyTraits<ReliabilityProxy> {
  static constexpr std::uint32_t family = CONFGATE_FAMILY_RELIABILITY_PROXY;
  static constexpr const char* base_class_type = "confgate::sdk::ReliabilityProxy";
};

template <>
struct FamilyTraits<HoldPolicy> {
  static constexpr std::uint32_t family = CONFGATE_FAMILY_HOLD_POLICY;
  static constexpr const char* base_class_type = "confgate::sdk::HoldPolicy";
};

template <>
struct FamilyTraits<HeadingPredictor> {
  static constexpr std::uint32_t family = CONFGATE_FAMILY_HEADING_PREDICTOR;
  static constexpr const char* base_class_type = "confgate::sdk::HeadingPredictor";
};

template <>
struct FamilyTraits<DetectionSource> {
  static constexpr std::uint32_t family = CONFGATE_FAMILY_DETECTION_SOURCE;
  static constexpr const char* base_class_type = "confgate::sdk::DetectionSource";
};

/// Human-readable family name for messages ("reliability proxy", ...).
inline const char* family_label(std::uint32_t family) noexcept {
  switch (family) {
    case CONFGATE_FAMILY_RELIABILITY_PROXY:
      return "reliability proxy";
    case CONFGATE_FAMILY_HOLD_POLICY:
      return "hold policy";
    case CONFGATE_FAMILY_HEADING_PREDICTOR:
      return "heading predictor";
    case CONFGATE_FAMILY_DETECTION_SOURCE:
      return "detection source";
    default:
      return "unknown family";
  }
}

}  // namespace confgate::sdk
