#include "confgate/core/escalation.hpp"

#include <cmath>

namespace confgate::core {

void Escalator::to_safe(GateOutput& out, Reason reason) const noexcept {
  out.decision.action = Action::kSafe;
  out.decision.reason = reason;
  // The heading at SAFE entry, frozen: a consumer that ignored the action
  // would still not be steered while SAFE.
  out.decision.command = safe_heading_;
  out.decision.has_command = std::isfinite(safe_heading_);
}

void Escalator::apply(GateOutput& out, double now) noexcept {
  if (out.decision.action == Action::kExecute) {
    hold_since_ = std::numeric_limits<double>::quiet_NaN();
    escalated_ = false;
    if (safe_) {
      if (++passing_ >= options_.resume_frames) {
        safe_ = false;
        ++recoveries_;
        try {
          recovery_times_.push_back(now);
        } catch (...) {
        }
      } else {
        to_safe(out, Reason::kRecovering);
      }
    }
  } else {
    passing_ = 0;
    if (std::isnan(hold_since_)) hold_since_ = std::isfinite(out.condition_since) ? out.condition_since : now;
    if (!escalated_ && now - hold_since_ > options_.after_s) {  // false for NaN times and after_s = inf
      escalated_ = true;
      ++escalations_;
      try {
        escalation_times_.push_back(now);
      } catch (...) {
      }
      if (options_.publish_safe && !safe_) {
        safe_ = true;
        const GateOutput& before = last_ ? *last_ : out;
        safe_heading_ =
            before.decision.has_command ? before.decision.command : std::numeric_limits<double>::quiet_NaN();
      }
    }
    if (safe_) to_safe(out, Reason::kEscalated);
  }
  last_ = out;
}

std::optional<GateOutput> Escalator::timeout_hold(double busy_since) const noexcept {
  if (!last_) return std::nullopt;
  GateOutput out = *last_;
  out.decision.action = Action::kHold;
  out.decision.reason = out.decision.has_command ? Reason::kPluginTimeout : Reason::kNoCommandYet;
  out.decision.hold_count += 1;
  out.decision.failed_mask = 0;
  out.decision.fault = PluginFault::kNone;
  out.stamp = std::numeric_limits<double>::quiet_NaN();  // stamp_ns stays: the last sample's, as its sequence
  out.prediction = std::numeric_limits<double>::quiet_NaN();
  out.condition_since = busy_since;
  out.rejection = {};
  out.judged = false;
  out.new_sample = false;
  return out;
}

}  // namespace confgate::core
