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

/// Why a row was rejected as a sample (the file itself was readable).
enum class SampleRejection : std::uint8_t {
  kNone,
  kNonFinite,        // NaN/Inf in a numeric field
  kArea,             // area outside (0, 1]
  kAspectRatio,      // aspect_ratio <= 0 (zero or negative box size)
  kCentre,           // cx or cy outside [-0.5, 1.5]: far outside the image
  kFrameOrder,       // frame repeated or going back within its stream
  kStampBackwards,   // stamp going back within its stream
  kCount
};
const char* sample_rejection_key(SampleRejection r) noexcept;

struct RejectedRow {
  std::size_t line;
  SampleRejection reason;
  std::string detail;
};

struct ReplayInput {
  std::filesystem::path file;
  std::vector<std::string> streams;          // names in order of first appearance ("" if no stream column)
  std::vector<std::uint32_t> stream_of_row;  // index into streams
  std::vector<sdk::Observation> rows;
  std::vector<double> theta_gt;              // NaN when the file has no theta_gt column
  std::vector<std::size_t> line_of_row;      // source line, for messages
  bool has_ground_truth = false;
  bool has_theta_hat = false;
  /// Per row: kNone, or why the row was rejected (its theta_hat is NaN, so the
  /// engine HOLDs without judging it, and metrics leave it out).
  std::vector<SampleRejection> rejection_of_row;
  std::vector<RejectedRow> first_rejections;  // the first 20, for messages
  std::size_t rejected = 0;
  std::size_t skipped_frames = 0;  // gaps in the frame numbers of a stream (counted, not rejected)
};

struct ReplayInputOptions {
  /// When false, theta_hat is not required (a predictor fills it in later).
  bool require_theta_hat = true;
  /// false: a bad sample stops reading with an InputError (evaluations need
  /// clean data). true: it is rejected and counted (see rejection_of_row).
  bool reject_bad_samples = false;
};

/// Throws InputError naming file, line and column for a missing column, a
/// non-number or a file without rows; and, unless reject_bad_samples, for a
/// bad sample: NaN/Inf, area outside (0, 1], aspect_ratio <= 0, cx/cy outside
/// [-0.5, 1.5], frames not strictly increasing or stamps going back within a stream.
ReplayInput read_replay_input(const std::filesystem::path& file, const ReplayInputOptions& options = {});

}  // namespace confgate::runtime
