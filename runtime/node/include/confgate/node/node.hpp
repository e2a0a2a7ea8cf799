// Runs a composed node until its duration ends or a stop is requested.
//
// Failure semantics:
// - Gate, per namespace: a detection older than stale_timeout_s (or none at
//   all) makes the stream STALE: every status period the gate issues a HOLD
//   command from its policy (towards the last prediction) and reports
//   health STALE in GateStatus; the first fresh detection resumes normal
//   gating, no restart needed; a stale stream also accepts a sequence that
//   starts over (its source restarted). Invalid detections are rejected,
//   counted by reason and answered with a HOLD. Plugins that throw, return
//   NaN or exceed plugin_budget_ms are isolated (see gate_stage.hpp).
// - Consumer: a simulated vehicle whose yaw turns towards the commanded
//   heading at up to max_yaw_rate. No command within deadline_s enters the
//   safe behaviour: yaw rate zero (keep the current heading), entry counted;
//   the next command leaves it.
#pragma once

#include <atomic>
#include <string>

#include "confgate/node/node_config.hpp"

namespace confgate::node {

/// Under `confgate node --respawn` (CONFGATE_SUPERVISOR_FD set by the
/// supervisor): tells the supervisor the run reached its end. A child that
/// exits without saying so (a plugin calling exit or _Exit) is a fault to
/// the supervisor, never "finished". Does nothing otherwise; never throws.
void tell_supervisor_finished() noexcept;

/// Returns the JSON report (also written to config.report when set).
std::string run_node(const NodeConfig& config, const std::atomic<bool>& stop);

}  // namespace confgate::node
