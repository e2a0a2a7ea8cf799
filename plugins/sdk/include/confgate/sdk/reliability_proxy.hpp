// Plugin family: a reliability proxy judges one frame.
#pragma once

#include <limits>

#include "confgate/sdk/observation.hpp"
#include "confgate/sdk/parameters.hpp"

namespace confgate::sdk {

struct ProxyVerdict {
  double value = std::numeric_limits<double>::quiet_NaN();  // NaN while not ready
  bool ready = false;  // false until the proxy has enough history
  bool pass = false;   // a proxy that is not ready fails
};

/// One instance serves one stream: per-stream state (e.g. a window) lives in
/// the instance. configure() runs once, off the hot path, and may throw
/// ConfigError; evaluate() is the hot path and must neither throw nor
/// allocate.
class ReliabilityProxy {
 public:
  virtual ~ReliabilityProxy() = default;
  virtual void configure(const ParameterSet& parameters) = 0;
  /// Forget all history, as if no frame had been seen.
  virtual void reset() noexcept = 0;
  virtual ProxyVerdict evaluate(const Observation& observation) noexcept = 0;
};

}  // namespace confgate::sdk
