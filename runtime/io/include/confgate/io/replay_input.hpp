// The replay CSV: one row per frame. Parse errors always stop reading; bad
// samples (sample_validation.hpp) stop it in strict mode and are otherwise
// left to the gate, which rejects them exactly as a gate node would.
//   required: frame,cx,cy,area,aspect_ratio,theta_hat
//   optional: theta_gt, stream, stamp, score (extra columns are ignored)
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "confgate/core/sample_validation.hpp"
#include "confgate/sdk/observation.hpp"

namespace confgate::io {

struct ReplayInput {
  std::filesystem::path file;
  std::vector<std::string> streams;          // names in order of first appearance ("" if no stream column)
  std::vector<std::uint32_t> stream_of_row;  // index into streams
  std::vector<sdk::Observation> rows;
  std::vector<double> theta_gt;          // NaN when the file has no theta_gt column
  std::vector<std::size_t> line_of_row;  // source line (a bag: message number), for messages
  /// Each row's stamp in integer nanoseconds, exactly as written (a CSV's
  /// decimal text, a bag's sec/nanosec); kNoStamp where a row has none or
  /// its text is not a plain decimal. Empty when the input has no stamps.
  std::vector<std::int64_t> stamp_ns;
  /// 1: a frame without the tracked object (a bag's empty Detection2DArray):
  /// gated as NO_DETECTION. Empty: no such rows.
  std::vector<std::uint8_t> no_detection;
  /// 1: the predictor said it cannot know this row's heading (theta_hat
  /// NaN): gated as NO_HEADING. Empty: no such rows.
  std::vector<std::uint8_t> no_heading;
  bool has_ground_truth = false;
  bool has_theta_hat = false;
  bool has_stamp = false;
  /// Empty, or what the reader had to work around (a bag cut short) and the user should know.
  std::string warning;
};

/// Row r as the gate sees it.
core::Sample sample_of_row(const ReplayInput& input, std::size_t r) noexcept;

/// Distinct streams one replay input may hold: each has a gate of its own
/// (a few KB), so a file of made-up stream ids must not grow memory without
/// bound. Beyond it, reading stops with an InputError naming the line.
inline constexpr std::size_t kMaxReplayStreams = 10'000;

struct ReplayInputOptions {
  /// When false, theta_hat is not required (a predictor fills it in later).
  bool require_theta_hat = true;
  /// true (strict): a bad sample stops reading with an InputError
  /// (evaluations need clean data). false: bad samples are read as they are
  /// and the gate rejects them.
  bool validate_samples = true;
  core::SampleLimits limits{};
  /// Threads that read and parse ahead of the caller, beside its own
  /// (ReplayInputReader only; 0: all on the caller's thread).
  std::size_t parse_threads = 0;
};

/// Reads a replay CSV in chunks of rows, so a file of any length is replayed
/// in bounded memory. Each chunk is a ReplayInput holding that chunk's rows;
/// its `streams` lists every stream seen so far (stream_of_row indexes it)
/// and its flags are the file's. Errors as read_replay_input's, at the chunk
/// that holds the bad line.
class ReplayInputReader {
 public:
  ReplayInputReader(const std::filesystem::path& file, const ReplayInputOptions& options = {});
  ~ReplayInputReader();
  ReplayInputReader(const ReplayInputReader&) = delete;
  ReplayInputReader& operator=(const ReplayInputReader&) = delete;

  /// Replaces chunk's rows with up to max_rows next rows; false (chunk
  /// empty) at the end. Throws InputError for a file without any row.
  bool next(ReplayInput& chunk, std::size_t max_rows);
  std::size_t rows_read() const noexcept;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// The whole file at once. Throws InputError naming file, line and column
/// for a missing or repeated column, a non-number, an over-long line or a
/// file without rows; and, when validate_samples, for the first bad sample
/// (check_sample_content and check_order per stream).
ReplayInput read_replay_input(const std::filesystem::path& file, const ReplayInputOptions& options = {});

}  // namespace confgate::io
