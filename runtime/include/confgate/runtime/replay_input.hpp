// The replay CSV: one row per frame, validated in full before any decision.
//   required: frame,cx,cy,area,aspect_ratio,theta_hat
//   optional: theta_gt, stream, stamp, score (extra columns are ignored)
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "confgate/sdk/observation.hpp"

namespace confgate::runtime {

struct ReplayInput {
  std::filesystem::path file;
  std::vector<std::string> streams;          // names in order of first appearance ("" if no stream column)
  std::vector<std::uint32_t> stream_of_row;  // index into streams
  std::vector<sdk::Observation> rows;
  std::vector<double> theta_gt;              // NaN when the file has no theta_gt column
  std::vector<std::size_t> line_of_row;      // source line, for messages
  bool has_ground_truth = false;
  bool has_theta_hat = false;
};

struct ReplayInputOptions {
  /// When false, theta_hat is not required (a predictor fills it in later).
  bool require_theta_hat = true;
};

/// Throws InputError naming file, line and column for a missing column, a
/// non-number, NaN/Inf, area outside (0, 1], aspect_ratio <= 0, or frames
/// not strictly increasing within a stream.
ReplayInput read_replay_input(const std::filesystem::path& file, const ReplayInputOptions& options = {});

}  // namespace confgate::runtime
