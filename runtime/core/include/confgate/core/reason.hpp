// Why the gate issued what it issued: one typed code per command, from the
// engine to the wire (HeadingCommand.reason, the decisions CSV, reports).
// The codes are the SDK's (policies see them); their numeric values are the
// wire constants of confgate_msgs/HeadingCommand (REASON_*), which the DDS
// layer asserts.
#pragma once

#include "confgate/sdk/decision.hpp"

namespace confgate::core {

using sdk::Action;
using sdk::action_name;
using sdk::Reason;
using sdk::reason_name;

/// Built on a fresh detection that the proxies judged: the only commands
/// that may reset a vehicle's command deadline or end its safe behaviour.
inline constexpr bool built_on_fresh_perception(Action action, Reason reason) noexcept {
  return action != Action::kSafe &&
         (reason == Reason::kExecuted || reason == Reason::kProxyFailed || reason == Reason::kNotReady ||
          reason == Reason::kDebouncing || reason == Reason::kNoDetection || reason == Reason::kNoHeading);
}

}  // namespace confgate::core
