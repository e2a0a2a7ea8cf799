// What the gate decided for a frame and why: the codes a policy sees in its
// context and the runtime puts on the wire (HeadingCommand.action/.reason).
#pragma once

#include <cstdint>

namespace confgate::sdk {

enum class Action : std::uint8_t {
  kExecute = 0,  // the prediction is issued
  kHold = 1,     // the command comes from the HOLD policy, or repeats the last one
  kSafe = 2,     // escalated: the vehicle is to run its safe behaviour
};

enum class Reason : std::uint8_t {
  kExecuted = 0,       // every proxy passed
  kProxyFailed = 1,    // a ready proxy failed (failed_mask says which)
  kNotReady = 2,       // only proxies without enough history failed
  kRejectedInput = 3,  // the sample was invalid (non-finite, out of range, out of order): last command repeated
  kStale = 4,          // no fresh detection within the stale timeout: last command repeated
  kPluginFault = 5,    // a plugin threw or returned a non-finite value on this frame
  kPluginTimeout = 6,  // a plugin did not return within its budget: last command repeated
  kEscalated = 7,      // SAFE: a HOLD or stale period outlasted the escalation limit
  kNoCommandYet = 8,   // HOLD before the stream's first valid prediction: no heading to apply
  kRecovering = 9,     // SAFE: fresh passing frames, but fewer in a row than needed to leave SAFE
  kDebouncing = 10,    // HOLD: every proxy passed, but fewer frames in a row than debounce_frames
  kNoDetection = 11,   // HOLD: a frame arrived without the tracked object in it: last command repeated
  kNoHeading = 12,     // HOLD: the predictor cannot know the heading on this frame (e.g. a standing vehicle)
  kCount
};

inline constexpr const char* action_name(Action action) noexcept {
  return action == Action::kExecute ? "EXECUTE" : action == Action::kHold ? "HOLD" : "SAFE";
}

inline constexpr const char* reason_name(Reason reason) noexcept {
  switch (reason) {
    case Reason::kExecuted:
      return "EXECUTED";
    case Reason::kProxyFailed:
      return "PROXY_FAILED";
    case Reason::kNotReady:
      return "NOT_READY";
    case Reason::kRejectedInput:
      return "REJECTED_INPUT";
    case Reason::kStale:
      return "STALE";
    case Reason::kPluginFault:
      return "PLUGIN_FAULT";
    case Reason::kPluginTimeout:
      return "PLUGIN_TIMEOUT";
    case Reason::kEscalated:
      return "ESCALATED";
    case Reason::kNoCommandYet:
      return "NO_COMMAND_YET";
    case Reason::kRecovering:
      return "RECOVERING";
    case Reason::kDebouncing:
      return "DEBOUNCING";
    case Reason::kNoDetection:
      return "NO_DETECTION";
    case Reason::kNoHeading:
      return "NO_HEADING";
    case Reason::kCount:
      break;
  }
  return "UNKNOWN";
}

}  // namespace confgate::sdk
