// Plugin family: a reliability proxy judges one frame.
#pragma once

#include <cstddef>
#include <limits>
#include <span>

#include "confgate/sdk/observation.hpp"
#include "confgate/sdk/parameters.hpp"

namespace confgate::sdk {

struct ProxyVerdict {
  double value = std::numeric_limits<double>::quiet_NaN();  // NaN while not ready
  bool ready = false;                                       // false until the proxy has enough history
  bool pass = false;                                        // a proxy that is not ready fails
};

/// One instance serves one stream: per-stream state (e.g. a window) lives in
/// the instance. configure() runs once, off the hot path, and may throw
/// ConfigError.
///
/// Hot-path contract (the same for every family): evaluate() neither throws
/// nor allocates, and reports "cannot judge" in-band: a verdict that is not
/// ready, or that fails. A throw, or a ready verdict with a non-finite
/// value, is a fault: the engine counts it, fails the proxy for that frame
/// (the gate HOLDs) and reset()s a thrower. Declare the override noexcept
/// when it cannot throw.
class ReliabilityProxy {
 public:
  virtual ~ReliabilityProxy() = default;
  virtual void configure(const ParameterSet& parameters) = 0;
  /// Forget all history, as if no frame had been seen.
  virtual void reset() noexcept = 0;
  virtual ProxyVerdict evaluate(const Observation& observation) = 0;

  /// Consecutive frames of one stream at once (out.size() == in.size()):
  /// one virtual call per chunk instead of per frame. Must equal calling
  /// evaluate() on each frame in order. Override with
  /// `sdk::evaluate_each(*this, in, out)` to let the compiler inline a final
  /// class's evaluate() into the loop.
  virtual void evaluate_batch(std::span<const Observation> in, std::span<ProxyVerdict> out) {
    for (std::size_t i = 0; i < in.size(); ++i) out[i] = evaluate(in[i]);
  }
};

/// Loop over a batch calling Proxy::evaluate non-virtually (Proxy final).
template <typename Proxy>
inline void evaluate_each(Proxy& proxy, std::span<const Observation> in,
                          std::span<ProxyVerdict> out) noexcept(noexcept(proxy.Proxy::evaluate(in[0]))) {
  for (std::size_t i = 0; i < in.size(); ++i) out[i] = proxy.Proxy::evaluate(in[i]);
}

}  // namespace confgate::sdk
