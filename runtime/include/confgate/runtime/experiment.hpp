// The paper's evaluation protocol as a configuration (`confgate eval --config`).
//
//   experiment:
//     data: my.csv                    # default: the embedded default dataset
//     calibration_fraction: 0.5       # ordered split, per stream
//     seed: 2026
//     trials: 50                      # Monte Carlo trials per noise level
//     centroid_levels: [0.001, 0.002, 0.005, 0.01, 0.015, 0.02]
//     area_levels: [0.02, 0.04, 0.06, 0.08, 0.10]
//     predictor: {name: ann, model: model.yml}   # re-run on perturbed features
//     window: 5                       # stability window k
//     thresholds: {tau_area: 0.025583, tau_sigma: 0.256323}  # skip calibration
//     calibration:
//       area_quantiles: 16            # grid of tau_area: quantiles 0..0.3 of calibration areas
//       sigma_quantiles: 16           # grid of tau_sigma: quantiles 0.5..1 of calibration sigmas
//       policy: freeze                # policy whose jerk scores the grid
//       rule: max_exec                # or knee
//       mae_ratio: 0.95               # max_exec: mae_exec <= mae_ratio x always-execute's
//     policies:                       # HOLD policies compared on the same decisions
//       - {id: freeze, plugin: confgate/FreezeHold}
//       - {id: blend, plugin: confgate/BoundedBlendHold, alpha: 0.1, rho: 0.3, max_hold: 15}
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "confgate/runtime/gate_config.hpp"

namespace confgate::runtime {

struct CalibrationSettings {
  int area_quantiles = 16;
  int sigma_quantiles = 16;
  std::string policy = "freeze";  // id from policies
  std::string rule = "max_exec";  // max_exec | knee
  double mae_ratio = 0.95;
};

struct ExperimentConfig {
  std::filesystem::path data;  // empty: embedded default
  double calibration_fraction = 0.5;
  std::uint64_t seed = 2026;
  int trials = 50;
  std::vector<double> centroid_levels{0.001, 0.002, 0.005, 0.01, 0.015, 0.02};
  std::vector<double> area_levels{0.02, 0.04, 0.06, 0.08, 0.10};
  std::string predictor = "ann";  // empty: use the data's theta_hat (clean condition only)
  std::string predictor_model;    // empty with ann and the default data: the embedded model
  std::vector<std::string> predictor_params;
  int window = 5;
  std::optional<double> tau_area, tau_sigma;  // both set: no calibration
  CalibrationSettings calibration;
  std::vector<PluginConfig> policies;  // id = column name in the results
};

/// Defaults: the paper's protocol on the embedded dataset, freeze and blend.
ExperimentConfig default_experiment();

/// Reads the YAML; unknown keys and wrong types stop with file:line.
ExperimentConfig read_experiment_config(const std::filesystem::path& file);

}  // namespace confgate::runtime
