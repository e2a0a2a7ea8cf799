// Offline replay of a recorded sequence through a gate.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "confgate/core/decision_engine.hpp"
#include "confgate/core/escalation.hpp"
#include "confgate/core/gate_config.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/core/metrics.hpp"
#include "confgate/io/replay_input.hpp"

namespace confgate::runtime {

struct RejectedRow {
  std::size_t line;
  SampleRejection reason;
  std::string detail;
};

struct ReplayOptions {
  SampleLimits limits{};
  /// Off by default (the paper has no escalation); with stamps it runs as in a node.
  EscalationOptions escalation{std::numeric_limits<double>::infinity(), true, 5};
};

struct ReplayOutcome {
  std::vector<Decision> decisions;   // one per input row, in input order
  std::vector<double> proxy_values;  // row-major rows x proxies; NaN while not ready
  std::vector<std::string> proxy_ids;
  std::vector<std::string> proxy_classes;
  std::string policy_class;
  Metrics metrics;  // all streams pooled; rejected rows and rows without a command left out
  std::vector<Metrics> stream_metrics;
  std::vector<SampleRejection> rejection_of_row;  // kNone for accepted rows
  std::vector<RejectedRow> first_rejections;      // the first 20, for messages
  std::size_t rejected = 0;
  std::size_t skipped_frames = 0;  // gaps in the frame numbers of a stream (counted, not rejected)
};

/// Each stream gets its own runtime::GateCore (own windows, hold counts,
/// commands), fed row by row as a gate node is fed detection by detection.
ReplayOutcome run_replay(const ReplayInput& input, PluginLoader& loader, const GateConfig& config,
                         const ReplayOptions& options = {});

/// frame,theta_hat,theta_gt,area,sigma,action,hold_count,u, then stream,
/// failed (ids of failing proxies joined by '|'), reason (EXECUTED,
/// PROXY_FAILED, ...), rejection (why the sample was rejected) and one
/// proxy.<id> column per proxy. u is empty before the stream's first valid
/// prediction (no command yet). "-" writes to standard output.
void write_decisions_csv(const std::filesystem::path& file, const ReplayInput& input, const ReplayOutcome& outcome);

/// {"frames","exec_frac","mae_exec","mae_issued","mean_jerk","mae_pred","rmse_pred"}; null where undefined.
void write_metrics_json(const std::filesystem::path& file, const Metrics& metrics);
std::string metrics_json(const Metrics& metrics);

/// Human-readable table for stdout.
std::string format_metrics_table(const ReplayInput& input, const ReplayOutcome& outcome);

}  // namespace confgate::runtime
