// The same protocol on several data sources (sim geometric, sim vision, DUT,
// or a user's), side by side: sources.md and sources.csv.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "confgate/evaluation/evaluation.hpp"

namespace confgate::evaluation {

struct SourceRun {
  std::string id;             // the output subfolder ("" for the primary run in the top folder)
  std::string title;          // "sim geometric (embedded default)"
  std::string training_rule;  // how the predictor's training rows were kept apart
  bool from_cache = false;
  double prepare_seconds = 0;
  ExperimentResult result;
};

/// sources.md (data, predictor error, the clean / highest-noise tables with
/// every gate x policy and baseline, the paper's claims, the protocol flags)
/// and sources.csv (every result row, with a `source` column) into `dir`.
void write_source_comparison(const std::vector<SourceRun>& runs, const std::filesystem::path& dir);

}  // namespace confgate::evaluation
