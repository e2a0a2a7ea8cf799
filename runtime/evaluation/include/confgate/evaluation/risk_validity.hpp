// Does a risk certificate hold? The paper's full gate is calibrated with
// calibration.method risk on one simulated tour and tested on another (a
// different seed), pair after pair, with Gaussian noise on the box centre
// and the embedded ANN re-run on the noisy boxes. A certificate at level
// (alpha, delta) should see the test tour's selective risk exceed alpha in
// at most a delta share of the pairs. Beside each pair's executed fraction:
// the hindsight bound, the largest fraction of the test tour the stability
// score alone could execute at risk alpha, chosen on the test tour itself.
// Beside the whole study: the population oracle, the full gate's loosest
// thresholds chosen knowing every test tour at once, which bounds what any
// calibration on one tour could reach.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "confgate/core/loader.hpp"
#include "confgate/evaluation/experiment.hpp"

namespace confgate::evaluation {

struct RiskValiditySettings {
  int pairs = 50;
  int frames = 6000;          // per tour
  double centroid_sd = 0.01;  // Gaussian noise on cx and cy (fraction of the image)
  std::uint64_t seed = 7001;  // pair k: calibration seed seed + 2k, test seed seed + 2k + 1
  RiskSettings risk{1.0, 0.1, 0.1, 30, "last"};
};

struct RiskValidityPair {
  std::uint64_t calibration_seed = 0, test_seed = 0;
  bool certified = false;
  double tau_area = 0, tau_sigma = 0, bound = 1;
  std::optional<double> test_risk;  // none when the gate executed nothing
  double test_exec_frac = 0, hindsight_exec_frac = 0;
  double ann_over_error = 0;  // fraction of the test tour's predictions more than error_deg off
};

/// One tour as the population oracle sees it: per frame, the area and
/// stability values (NaN while a proxy is not ready: that frame holds) and
/// whether the prediction is more than error_deg off.
struct OracleTour {
  std::vector<double> area, sigma;
  std::vector<bool> miss;
};

/// The full gate's thresholds on a grid of the pooled tours' quantiles
/// (area from 0 to 1, stability from 0 to 1, `points` each) with the largest
/// mean executed fraction among those whose selective risk exceeds alpha on
/// at most a delta share of the tours (a tour that executes nothing does not
/// exceed). found is false when no grid point qualifies.
struct PopulationOracle {
  bool found = false;
  double tau_area = 0, tau_sigma = 0;
  double mean_exec = 0, exceed_frac = 0;
  double least_exceed_frac = 1;  // over every grid point that executes something
};

[[nodiscard]] PopulationOracle population_oracle(const std::vector<OracleTour>& tours, double alpha, double delta,
                                                 int points);

struct RiskValidityResult {
  RiskValiditySettings settings;
  std::vector<RiskValidityPair> pairs;
  std::size_t exceeded = 0;                              // pairs whose test risk exceeds alpha
  double exceed_frac = 0, exceed_lo = 0, exceed_hi = 0;  // with its 95% Clopper-Pearson interval
  double mean_exec = 0, mean_hindsight = 0, mean_over_error = 0;
  PopulationOracle oracle;  // over the test tours
  double seconds = 0;
};

RiskValidityResult run_risk_validity(core::PluginLoader& loader, const RiskValiditySettings& settings,
                                     const std::function<void(int done, int total)>& progress = {});

/// OUT_DIR/risk_validity.csv (a row per pair) and risk_validity.md (the summary).
void write_risk_validity(const RiskValidityResult& result, const std::filesystem::path& out_dir);

}  // namespace confgate::evaluation
