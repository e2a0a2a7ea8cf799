// Plugin family: what to issue while the gate HOLDs.
#pragma once

#include <cstdint>

#include "confgate/sdk/parameters.hpp"

namespace confgate::sdk {

/// Called only on HOLD frames after the first frame of a stream. Angles in
/// degrees; the result is wrapped to [-180, 180) by the engine.
/// hold_count is the number of consecutive HOLD frames including this one
/// (>= 1). configure() may throw ConfigError; hold() must neither throw nor
/// allocate.
class HoldPolicy {
 public:
  virtual ~HoldPolicy() = default;
  virtual void configure(const ParameterSet& parameters) = 0;
  virtual void reset() noexcept {}
  virtual double hold(double previous_command, double prediction, std::uint32_t hold_count) noexcept = 0;
};

}  // namespace confgate::sdk
