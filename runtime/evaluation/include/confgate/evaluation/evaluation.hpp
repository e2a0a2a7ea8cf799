// Runs the protocol for any composition: split, calibrate the free
// thresholds (grid + Pareto front + rule), then every test condition x noise
// level x trial through every gate x policy, each a DecisionEngine built
// from the plugins exactly as replay and the node build it, with the
// predictor re-run on perturbed features. Work is spread over threads; each
// trial's noise comes from its own seed, so results do not depend on the
// thread count.
#pragma once

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "confgate/core/loader.hpp"
#include "confgate/core/metrics.hpp"
#include "confgate/evaluation/calibration.hpp"
#include "confgate/evaluation/experiment.hpp"
#include "confgate/evaluation/statistics.hpp"
#include "confgate/io/replay_input.hpp"

namespace confgate::evaluation {

/// A proxy's threshold as the evaluation ran it.
struct ThresholdSetting {
  std::string proxy, parameter;  // e.g. "area", "tau_area"
  std::uint32_t role = 0;        // confgate_param_role: which way the value passes
  double value = 0;
  bool calibrated = false;              // swept on the grid; else fixed by the config
  double min_value = 0, max_value = 0;  // the parameter's declared bounds
  std::string calibrated_on;            // the gate whose sweep set it ("" when fixed)
};

/// calibration.method risk: what was certified, and what the test part gives.
struct RiskCertificate {
  double error_deg = 0, alpha = 0, delta = 0;
  int block_frames = 0;
  bool certified = false;  // false: nothing could be, and the gate holds every frame
  std::size_t calibration_blocks = 0, calibration_errors = 0;
  double p_value = 1.0;
  double bound = 1.0;  // Clopper-Pearson upper bound of the risk at 1 - delta, on the calibration blocks
  /// The calibration gate under the calibration policy on the clean test part:
  /// the fraction of executed frames more than error_deg off, and the executed fraction.
  std::optional<double> test_risk;
  double test_exec_frac = 0;
};

/// A calibration after the first (calibration.mode staged): one gate's
/// still-free thresholds swept with every other threshold fixed.
struct CalibrationStage {
  std::string gate;
  std::vector<std::size_t> swept;  // indices into CalibrationResult::thresholds
  std::size_t grid_points = 0;
  std::string how;
  std::optional<RiskCertificate> risk;
};

struct CalibrationResult {
  std::vector<GridPoint> grid;               // GridPoint::thresholds follow `swept`
  std::vector<ThresholdSetting> thresholds;  // every proxy with a threshold, config order
  std::vector<std::size_t> swept;            // indices into thresholds, in grid order
  std::string gate;                          // the gate whose thresholds were swept ("" when none)
  std::string how;                           // "given explicitly", or the rule and its outcome
  /// The threshold of `proxy`, if it has one.
  std::optional<double> value(const std::string& proxy) const {
    for (const auto& t : thresholds)
      if (t.proxy == proxy) return t.value;
    return std::nullopt;
  }
  std::optional<double> always_mae_exec;  // always-execute on the calibration part
  std::size_t frames = 0;
  std::optional<RiskCertificate> risk;   // calibration.method risk only
  std::vector<CalibrationStage> stages;  // the later gates' sweeps (grid, gate, how above: the first)
};

struct ResultRow {
  std::string condition;  // clean, centroid, area, outlier_burst, flip, dropout, occlusion
  double level = 0;       // noise sd, or bursts per second
  std::string gate, policy;
  int trials = 0;
  Summary exec_frac, mae_exec, mae_issued, mean_jerk, mae_pred, rmse_pred;
  Summary p95_issued;  // 95th percentile of the issued command's error, per trial
};

struct TimeSeries {
  std::string condition;
  double level = 0;
  std::vector<std::int64_t> frame;
  std::vector<double> theta_gt, theta_hat;
  std::vector<std::vector<double>> command;  // per policy
  std::vector<int> hold;                     // 1 on HOLD (the series gate)
};

/// A baseline's parameter at one condition and level, chosen on the
/// calibration part perturbed the same way (one trial of its own seed).
struct BaselineChoice {
  std::string condition;  // clean, centroid, area
  double level = 0;
  double value = 0;
  std::optional<double> calibration_jerk, reference_jerk;  // the baseline's at `value`, the reference's
  bool matched = false;                                    // reached the reference's smoothness within its grid
};

/// A baseline as run: always-execute, then a filter on every frame.
struct BaselineResult {
  std::string id, class_name, parameter;
  std::vector<BaselineChoice> choices;  // clean, centroid levels, area levels
  const BaselineChoice* at(const std::string& condition, double level) const {
    for (const auto& c : choices)
      if (c.condition == condition && (condition == "clean" || std::abs(c.level - level) < 1e-12)) return &c;
    return nullptr;
  }
};

/// Which data trained the predictor, and how much of it this evaluation uses.
struct TrainingOverlap {
  bool known = false;                  // the model records its training rows
  std::string predictor, model, data;  // predictor "": theta_hat from the data
  std::uint64_t rows = 0;
  std::size_t calibration = 0, test = 0;  // rows of each part that are training rows
};

/// How often a proxy failed on the clean test part, of its ready frames.
struct ProxyActivity {
  std::string proxy;
  std::size_t frames = 0, ready = 0, failed = 0;
};

/// A gate ready for the field (gates/<gate>.yaml): its proxies with the
/// thresholds as evaluated, and of the configured policies the one with the
/// lowest issued MAE on the clean test part.
struct FieldGate {
  std::string gate, policy;
  core::GateConfig config;
  std::optional<double> clean_mae_issued, clean_exec_frac;
};

struct ExperimentResult {
  std::string data;
  TrainingOverlap training;
  std::vector<BaselineResult> baselines;  // rows: gate baseline_gate, policy = id
  std::string baseline_gate = "always";
  std::string baseline_reference;       // "gate / policy" whose calibration jerk the baselines match
  std::vector<ProxyActivity> activity;  // clean test part, per configured proxy
  std::vector<std::pair<std::string, std::vector<std::string>>> gate_proxies;  // gate id -> its proxy ids
  std::vector<std::vector<std::string>> identical_gates;  // groups of gates deciding alike on every test run
  /// Gates whose frame-by-frame actions differ between policies on some test run
  /// (a policy should shape the command on HOLD, never the decision).
  std::vector<std::string> policy_dependent_gates;
  std::size_t calibration_frames = 0, test_frames = 0, streams = 0;
  CalibrationResult calibration;
  std::vector<std::string> gates, policies;
  std::string series_gate;  // the gate of the time series: the calibration gate, else the last
  std::vector<ResultRow> rows;
  std::vector<TimeSeries> series;
  ClosedLoopResult closed_loop;
  std::vector<FieldGate> field_gates;  // one per gate, in config order
  double seconds = 0;
  unsigned threads = 1;
};

/// progress(done, total) is called from worker threads.
ExperimentResult run_experiment(const ExperimentConfig& config, core::PluginLoader& loader,
                                const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace confgate::evaluation
