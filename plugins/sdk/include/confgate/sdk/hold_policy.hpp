// Plugin family: what command to issue, given the gate's decision.
#pragma once

#include <cstdint>
#include <limits>
#include <span>

#include "confgate/sdk/decision.hpp"
#include "confgate/sdk/observation.hpp"
#include "confgate/sdk/parameters.hpp"

namespace confgate::sdk {

/// One proxy's verdict on this frame, under the gate config's id for it.
struct ProxyReading {
  const char* id = "";  // e.g. "stability"; valid for the engine's lifetime
  double value = std::numeric_limits<double>::quiet_NaN();
  bool ready = false;
  bool pass = false;
};

/// Everything a policy may base the command on. Angles in degrees, wrapped
/// to [-180, 180); times in seconds.
struct PolicyContext {
  const Observation* observation = nullptr;              // this frame (stamp, frame, features, score)
  double dt = std::numeric_limits<double>::quiet_NaN();  // since the previous frame given to the policy; NaN if unknown
  double prediction = 0.0;                               // p_t, finite
  double previous_command = std::numeric_limits<double>::quiet_NaN();  // u_{t-1}; NaN iff !has_previous
  bool has_previous = false;               // false on a stream's first frame with a prediction
  Action action = Action::kHold;           // the gate's decision: kExecute or kHold
  Reason reason = Reason::kExecuted;       // kExecuted, kProxyFailed, kNotReady or kDebouncing
  std::uint32_t hold_count = 0;            // consecutive non-EXECUTE frames including this one; 0 on EXECUTE
  std::span<const ProxyReading> verdicts;  // one per configured proxy, in gate order
};

/// Which frames a policy shapes, declared once (queried at construction).
enum class PolicyScope : std::uint8_t {
  kEveryFrame,      // issue() on every frame with a prediction (the default)
  kHoldFramesOnly,  // the policy issues p_t whenever issues_prediction(context) holds, so the engine
                    // does that itself and calls issue() only on the other frames: the paper's
                    // freeze and bounded blend, without a virtual call per executed frame
};

/// Called on every frame that has a prediction (EXECUTE and HOLD alike),
/// after the proxies; returns the command u_t, which the engine wraps. The
/// paper's semantics are one possible policy: u_t = p_t on EXECUTE and on a
/// stream's first frame, a HOLD rule otherwise. Frames without a prediction
/// (stale, rejected input) repeat the last command without a call.
///
/// Hot-path contract (the same for every family): issue() neither throws
/// nor allocates, and reports "no usable command" in-band by returning a
/// non-finite value. Either way, a throw or a non-finite result, the engine
/// counts a fault and HOLDs on the previous command for that frame.
/// configure() runs off the hot path and may throw ConfigError.
class HoldPolicy {
 public:
  virtual ~HoldPolicy() = default;
  virtual void configure(const ParameterSet& parameters) = 0;
  /// Forget the stream: called before a new stream and after a fault.
  virtual void reset() noexcept {}
  virtual double issue(const PolicyContext& context) = 0;
  virtual PolicyScope scope() const noexcept { return PolicyScope::kEveryFrame; }
};

/// The paper's rule for frames the policy does not shape: the prediction on
/// EXECUTE and on a stream's first frame (u_1 = p_1).
inline bool issues_prediction(const PolicyContext& context) noexcept {
  return context.action == Action::kExecute || !context.has_previous;
}

}  // namespace confgate::sdk
