// The paper's evaluation protocol, for any gate, as a configuration
// (`confgate eval --config`), e.g.
//
//   experiment:
//     data: {calibration: day1.csv, test: day2.csv}
//     proxies: {area: {plugin: confgate/AreaProxy}, score: {plugin: confgate/ScoreProxy}}
//     gates: [{id: always, proxies: []}, {id: mine, proxies: [area, score], debounce_frames: 3}]
//     calibration: {method: risk, error_deg: 1, alpha: 0.1, delta: 0.1}
//
// Every key, with its type, range, unit and default, is in the table the
// reader walks (experiment.cpp), printed by `confgate eval
// --config-reference` and in docs/configuration.md.
//
// A baseline's parameter is chosen on the calibration part: of `values`
// (least smoothing first), the first whose mean jerk is at most the
// calibration gate's under baseline_reference; the last if none is.
//
// A proxy's threshold is the parameter its spec marks as one
// (CONFGATE_ROLE_THRESHOLD_*): the grid spans quantiles of the proxy's
// values on the calibration part, [0, 0.3] for a pass-at-or-above
// threshold, [0.5, 1] for pass-at-or-below, unless calibration.grid says.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "confgate/core/gate_config.hpp"
#include "confgate/evaluation/closed_loop.hpp"
#include "confgate/evaluation/data_source.hpp"
#include "confgate/evaluation/failure_models.hpp"

namespace confgate::evaluation {

/// Quantile range of one proxy's calibration values that its grid spans.
struct GridAxis {
  std::optional<double> from, to;  // unset: by the threshold's direction
  std::optional<int> points;       // unset: CalibrationSettings::points
};

/// One gate under evaluation: proxies (ids from ExperimentConfig::proxies)
/// that must all pass, and the debounce.
struct GateSpec {
  std::string id;
  std::vector<std::string> proxies;
  std::uint32_t debounce_frames = 1;
  std::string where;  // file:line or "built-in default"
};

/// calibration.method risk: the loosest thresholds whose selective risk
/// P(|error| > error_deg | EXECUTE) is at most alpha with probability at
/// least 1 - delta (Learn-then-Test, calibration.hpp).
struct RiskSettings {
  double error_deg = 1.0, alpha = 0.1, delta = 0.1;
  /// Frames of a stream are not independent: one executed frame per block
  /// of this many consecutive frames enters the test (the first of each).
  int block_frames = 30;
  /// The thresholds tested, strict to loose: "last" (the calibration gate's
  /// last free threshold, the others at their loosest) or "diagonal" (all
  /// together).
  std::string path = "last";
};

struct CalibrationSettings {
  std::string method = "pareto";  // pareto (the paper's tables) | risk
  RiskSettings risk;
  int points = 16;                       // per free threshold
  std::map<std::string, GridAxis> grid;  // by proxy id
  std::string gate;                      // empty: the gate with the most free thresholds
  /// staged: the paper's two thresholds on the paper's full gate, then each
  /// other gate's free thresholds on it (gate first); joint: `gate` sweeps all.
  std::string mode = "staged";
  std::string policy = "freeze";  // id from policies
  std::string rule = "max_exec";  // max_exec | knee
  double mae_ratio = 0.95;
};

/// Always-execute followed by a filter, its smoothing chosen on the calibration part.
struct BaselineSpec {
  core::PluginConfig policy;   // run on every frame; `parameter` set from `values`
  std::string parameter;       // swept
  std::vector<double> values;  // least smoothing first
};

/// ema (LowPassHold), rate_limit (RateLimitHold) and median (MedianHold).
std::vector<BaselineSpec> default_baselines();

struct ExperimentConfig {
  std::filesystem::path data;       // empty: embedded default
  std::filesystem::path test_data;  // set: `data` is calibrated on whole and this is the test part
  double calibration_fraction = 0.5;
  std::uint64_t seed = 2026;
  int trials = 50;
  std::vector<double> centroid_levels{0.001, 0.002, 0.005, 0.01, 0.015, 0.02};
  std::vector<double> area_levels{0.02, 0.04, 0.06, 0.08, 0.10};
  std::vector<FailureModel> perturbations = default_failure_models();  // at most one per kind
  std::string predictor = "ann";  // empty: use the data's theta_hat (clean condition only)
  std::string predictor_model;    // empty with ann and the default data: the embedded model
  std::vector<std::string> predictor_params;
  int window = 5;                             // of StabilityProxy proxies that set none
  std::optional<double> tau_area, tau_sigma;  // fix the thresholds of AreaProxy / StabilityProxy proxies
  /// experiment.thresholds' proxy_id.parameter entries: fixed, never calibrated.
  struct FixedParameter {
    std::string proxy, parameter;
    core::ParameterInput value;
  };
  std::vector<FixedParameter> fixed_parameters;
  CalibrationSettings calibration;
  std::vector<core::PluginConfig> proxies;   // id -> plugin; default: area, stability
  std::vector<GateSpec> gates;               // default: always, area, stability, full
  std::vector<core::PluginConfig> policies;  // id = column name in the results
  std::vector<BaselineSpec> baselines = default_baselines();
  std::string baseline_reference = "blend";  // a policy id; absent: the last policy
  ClosedLoopSettings closed_loop;
  SourceSettings sources;  // more data to run the same protocol on, side by side
};

/// Every configured proxy with the experiment-wide settings applied: window
/// on StabilityProxy proxies that set none, thresholds (tau_area, tau_sigma)
/// on AreaProxy / StabilityProxy proxies.
std::vector<core::PluginConfig> resolved_proxies(const ExperimentConfig& config);

/// Defaults: the paper's protocol on the embedded dataset: its four gates, freeze and blend.
ExperimentConfig default_experiment();

/// Reads the YAML; unknown keys and wrong types stop with file:line.
ExperimentConfig read_experiment_config(const std::filesystem::path& file);

/// The experiment config's keys as a Markdown table (the configuration reference).
void write_experiment_config_reference(std::ostream& out);
/// Every key path the reader accepts (`<proxy id>` and the like for user-named keys).
std::vector<std::string> experiment_config_keys();

}  // namespace confgate::evaluation
