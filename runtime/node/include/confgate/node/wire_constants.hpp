// core::Action / core::Reason <-> the generated HeadingCommand
// constants. The values are the same by design; the asserts keep the IDL,
// the .msg package and the engine in step.
#pragma once

#include <cstdint>

#include "confgate/core/reason.hpp"
#include "confgate_msgs/msg/HeadingCommand.h"

namespace confgate::node::wire {
namespace k = confgate_msgs::msg::HeadingCommand_Constants;
using core::Action;
using core::Reason;

static_assert(k::EXECUTE == static_cast<std::uint8_t>(Action::kExecute));
static_assert(k::HOLD == static_cast<std::uint8_t>(Action::kHold));
static_assert(k::SAFE == static_cast<std::uint8_t>(Action::kSafe));
static_assert(k::REASON_EXECUTED == static_cast<std::uint8_t>(Reason::kExecuted));
static_assert(k::REASON_PROXY_FAILED == static_cast<std::uint8_t>(Reason::kProxyFailed));
static_assert(k::REASON_NOT_READY == static_cast<std::uint8_t>(Reason::kNotReady));
static_assert(k::REASON_REJECTED_INPUT == static_cast<std::uint8_t>(Reason::kRejectedInput));
static_assert(k::REASON_STALE == static_cast<std::uint8_t>(Reason::kStale));
static_assert(k::REASON_PLUGIN_FAULT == static_cast<std::uint8_t>(Reason::kPluginFault));
static_assert(k::REASON_PLUGIN_TIMEOUT == static_cast<std::uint8_t>(Reason::kPluginTimeout));
static_assert(k::REASON_ESCALATED == static_cast<std::uint8_t>(Reason::kEscalated));
static_assert(k::REASON_NO_COMMAND_YET == static_cast<std::uint8_t>(Reason::kNoCommandYet));
static_assert(k::REASON_RECOVERING == static_cast<std::uint8_t>(Reason::kRecovering));
static_assert(k::REASON_DEBOUNCING == static_cast<std::uint8_t>(Reason::kDebouncing));
static_assert(k::REASON_NO_DETECTION == static_cast<std::uint8_t>(Reason::kNoDetection));
static_assert(k::REASON_NO_HEADING == static_cast<std::uint8_t>(Reason::kNoHeading));
static_assert(k::REASON_NO_HEADING + 1 == static_cast<std::uint8_t>(Reason::kCount),
              "a reason without a wire constant");

constexpr std::uint8_t action(Action a) noexcept {
  return a == Action::kExecute ? k::EXECUTE : a == Action::kHold ? k::HOLD : k::SAFE;
}
constexpr std::uint8_t reason(Reason r) noexcept { return static_cast<std::uint8_t>(r); }

/// A command as received: known action and reason, or nullopt-like false.
constexpr bool known_action(std::uint8_t a) noexcept { return a == k::EXECUTE || a == k::HOLD || a == k::SAFE; }
constexpr bool known_reason(std::uint8_t r) noexcept { return r <= k::REASON_NO_HEADING; }
constexpr Action to_action(std::uint8_t a) noexcept {
  return a == k::EXECUTE ? Action::kExecute : a == k::HOLD ? Action::kHold : Action::kSafe;
}
constexpr Reason to_reason(std::uint8_t r) noexcept { return static_cast<Reason>(r); }

/// Commands that answer no new detection (they repeat the last sequence number).
constexpr bool answers_no_new_detection(std::uint8_t r) noexcept {
  return r == k::REASON_STALE || r == k::REASON_PLUGIN_TIMEOUT || r == k::REASON_REJECTED_INPUT;
}

}  // namespace confgate::node::wire
