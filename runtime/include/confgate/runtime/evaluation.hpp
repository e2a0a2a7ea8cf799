// Runs the protocol: split, calibrate (grid + Pareto front + rule), then every
// test condition x noise level x trial through every gate x policy, with the
// predictor re-run on perturbed features. Work is spread over threads; each
// trial's noise comes from its own seed, so results do not depend on the
// thread count.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "confgate/runtime/calibration.hpp"
#include "confgate/runtime/experiment.hpp"
#include "confgate/runtime/loader.hpp"
#include "confgate/runtime/metrics.hpp"
#include "confgate/runtime/replay_input.hpp"
#include "confgate/runtime/statistics.hpp"

namespace confgate::runtime {

inline const std::vector<std::string>& gate_names() {
  static const std::vector<std::string> names{"always", "area", "stability", "full"};
  return names;
}

struct CalibrationResult {
  std::vector<GridPoint> grid;
  double tau_area = 0, tau_sigma = 0;
  std::string how;                 // "explicit", or the rule and its outcome
  std::optional<double> always_mae_exec;  // always-execute on the calibration part
  std::size_t frames = 0;
};

struct ResultRow {
  std::string condition;  // clean, centroid, area
  double level = 0;
  std::string gate, policy;
  int trials = 0;
  Summary exec_frac, mae_exec, mae_issued, mean_jerk, mae_pred, rmse_pred;
};

struct TimeSeries {
  std::string condition;
  double level = 0;
  std::vector<std::int64_t> frame;
  std::vector<double> theta_gt, theta_hat;
  std::vector<std::vector<double>> command;  // per policy
  std::vector<int> hold;                     // 1 on HOLD (full gate)
};

struct ExperimentResult {
  std::string data;
  std::size_t calibration_frames = 0, test_frames = 0, streams = 0;
  CalibrationResult calibration;
  std::vector<std::string> policies;
  std::vector<ResultRow> rows;
  std::vector<TimeSeries> series;
  double seconds = 0;
  unsigned threads = 1;
};

/// progress(done, total) is called from worker threads.
ExperimentResult run_experiment(const ExperimentConfig& config, PluginLoader& loader,
                                const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace confgate::runtime
