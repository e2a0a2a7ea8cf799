// Plugin family: what to issue while the gate HOLDs.
#pragma once

#include <cstdint>

#include "confgate/sdk/parameters.hpp"

namespace confgate::sdk {

/// Called only on HOLD frames after the first frame of a stream. Angles in
/// degrees; the result is wrapped to [-180, 180) by the engine.
/// hold_count is the number of consecutive HOLD frames including this one
/// (>= 1). configure() may throw ConfigError; hold() should neither throw nor
/// allocate. The engine isolates a policy that throws or returns a
/// non-finite heading: it repeats the previous command (freeze) for that
/// frame and counts the fault.
class HoldPolicy {
 public:
  virtual ~HoldPolicy() = default;
  virtual void configure(const ParameterSet& parameters) = 0;
  virtual void reset() noexcept {}
  virtual double hold(double previous_command, double prediction, std::uint32_t hold_count) = 0;
};

}  // namespace confgate::sdk
