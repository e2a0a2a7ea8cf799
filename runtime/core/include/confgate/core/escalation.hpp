// Escalation, applied where commands are published: a HOLD (or stale)
// period longer than after_s becomes SAFE, and SAFE ends only after
// resume_frames consecutive EXECUTE frames. It also keeps the last published
// command, hold count and reason as one unit, which is what a watchdog
// repeats while a plugin hangs. Not thread-safe: the caller serialises all
// publications of a stream (the node holds the stream's publish lock).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "confgate/core/gate_core.hpp"

namespace confgate::core {

struct EscalationOptions {
  /// A HOLD period longer than this escalates; infinity: never.
  double after_s = 2.0;
  /// true: escalation publishes SAFE; false: it is only counted and reported.
  bool publish_safe = true;
  /// Consecutive EXECUTE frames needed to leave SAFE (>= 1).
  std::uint32_t resume_frames = 5;
};

class Escalator {
 public:
  explicit Escalator(EscalationOptions options = {}) : options_(options) {}

  /// Applies the rule to an output about to be published at steady time
  /// `now` and records it as the last published one.
  void apply(GateOutput& out, double now) noexcept;
  /// A plugin has been running since `busy_since` (steady): the last
  /// published command repeated with reason PLUGIN_TIMEOUT, to be published
  /// through apply() like any HOLD (so it escalates). Nothing before the
  /// first publication.
  std::optional<GateOutput> timeout_hold(double busy_since) const noexcept;

  bool safe() const noexcept { return safe_; }
  /// The current HOLD period has outlasted after_s (whether or not SAFE is published).
  bool escalated() const noexcept { return escalated_; }
  std::uint64_t escalations() const noexcept { return escalations_; }
  std::uint64_t recoveries() const noexcept { return recoveries_; }
  const std::optional<GateOutput>& last_published() const noexcept { return last_; }
  const EscalationOptions& options() const noexcept { return options_; }
  /// Steady times of SAFE entries and exits (escalations with publish_safe false included).
  const std::vector<double>& escalation_times() const noexcept { return escalation_times_; }
  const std::vector<double>& recovery_times() const noexcept { return recovery_times_; }

 private:
  void to_safe(GateOutput& out, Reason reason) const noexcept;

  EscalationOptions options_;
  double hold_since_ = std::numeric_limits<double>::quiet_NaN();
  bool safe_ = false, escalated_ = false;
  double safe_heading_ = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t passing_ = 0;
  std::uint64_t escalations_ = 0, recoveries_ = 0;
  std::optional<GateOutput> last_;
  std::vector<double> escalation_times_, recovery_times_;
};

}  // namespace confgate::core
