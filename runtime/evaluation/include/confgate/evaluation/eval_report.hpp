// Writes an experiment's results: results.csv/json, calibration.csv,
// timeseries.csv, tables.md (laid out like the paper's tables), report.md,
// and the PNG figures (scripts/plot_eval.py, matplotlib).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "confgate/evaluation/evaluation.hpp"

namespace confgate::evaluation {

void write_experiment(const ExperimentResult& result, const ExperimentConfig& config, const std::filesystem::path& dir);

/// Runs the plotting script on dir; returns "" on success, else why not.
std::string plot_experiment(const std::filesystem::path& dir);

/// The paper's qualitative claims checked on a result (for report.md and tests).
struct ClaimCheck {
  std::string claim;
  bool holds = false;
  std::string evidence;
};
std::vector<ClaimCheck> check_paper_claims(const ExperimentResult& result);

/// What a careful reader checks before trusting the tables: whether the
/// predictor's training rows overlap calibration or test, proxies that never
/// fail on the clean test part, gates that decide alike, how the baselines
/// were tuned. Warnings and flags start with "**".
std::vector<std::string> protocol_findings(const ExperimentResult& result);

}  // namespace confgate::evaluation
