// Offline replay of a recorded sequence through a gate.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "confgate/runtime/decision_engine.hpp"
#include "confgate/runtime/gate_config.hpp"
#include "confgate/runtime/loader.hpp"
#include "confgate/runtime/metrics.hpp"
#include "confgate/runtime/replay_input.hpp"

namespace confgate::runtime {

struct ReplayOutcome {
  std::vector<Decision> decisions;   // one per input row, in input order
  std::vector<double> proxy_values;  // row-major rows x proxies; NaN while not ready
  std::vector<std::string> proxy_ids;
  std::vector<std::string> proxy_classes;
  std::string policy_class;
  Metrics metrics;                   // all streams pooled
  std::vector<Metrics> stream_metrics;
};

/// Each stream gets its own engine (own windows, hold counts, commands).
ReplayOutcome run_replay(const ReplayInput& input, PluginLoader& loader, const GateConfig& config);

/// frame,theta_hat,theta_gt,area,sigma,action,hold_count,u, then
/// stream, failed (ids of failing proxies joined by '|') and one
/// proxy.<id> column per proxy. Written atomically.
void write_decisions_csv(const std::filesystem::path& file, const ReplayInput& input, const ReplayOutcome& outcome);

/// {"frames","exec_frac","mae_exec","mae_issued","mean_jerk","mae_pred","rmse_pred"}; null where undefined.
void write_metrics_json(const std::filesystem::path& file, const Metrics& metrics);
std::string metrics_json(const Metrics& metrics);

/// Human-readable table for stdout.
std::string format_metrics_table(const ReplayInput& input, const ReplayOutcome& outcome);

}  // namespace confgate::runtime
