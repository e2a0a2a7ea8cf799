// Offline replay of a recorded sequence through a gate.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "confgate/core/decision_engine.hpp"
#include "confgate/core/escalation.hpp"
#include "confgate/core/gate_config.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/core/metrics.hpp"
#include "confgate/io/output_file.hpp"
#include "confgate/io/replay_input.hpp"

namespace confgate::io {

struct RejectedRow {
  std::size_t line;
  core::SampleRejection reason;
  std::string detail;
};

struct ReplayOptions {
  core::SampleLimits limits{};
  /// Off by default (the paper has no escalation); with stamps it runs as in a node.
  core::EscalationOptions escalation{std::numeric_limits<double>::infinity(), true, 5};
  /// false: metrics only, nothing per row is kept (ReplayRows stays empty).
  bool keep_rows = true;
};

/// Per row of what was replayed (one chunk, or the whole input).
struct ReplayRows {
  std::vector<core::Decision> decisions;                // one per input row, in input order
  std::vector<double> proxy_values;                     // row-major rows x proxies; NaN while not ready
  std::vector<core::SampleRejection> rejection_of_row;  // kNone for accepted rows
};

/// What a whole replay adds up to.
struct ReplaySummary {
  std::vector<std::string> streams;  // names in order of first appearance
  bool has_ground_truth = false;
  std::vector<std::string> proxy_ids;
  std::vector<std::string> proxy_classes;
  std::string policy_class;
  core::Metrics metrics;  // all streams pooled; rejected rows and rows without a command left out
  std::vector<core::Metrics> stream_metrics;
  std::vector<RejectedRow> first_rejections;  // the first 20, in input order, for messages
  std::size_t rejected = 0;
  std::array<std::size_t, static_cast<std::size_t>(core::SampleRejection::kCount)> rejected_by_reason{};
  std::size_t skipped_frames = 0;  // gaps in the frame numbers of a stream (counted, not rejected)
  std::size_t rows = 0;
};

struct ReplayOutcome : ReplayRows, ReplaySummary {};

/// Replays chunk after chunk (ReplayInputReader) with memory independent of
/// the input's length. Each stream gets its own core::GateCore (own
/// windows, hold counts, commands), built when the stream first appears and
/// fed row by row as a gate node is fed detection by detection; metrics
/// accumulate in the same pass.
class ReplayRunner {
 public:
  ReplayRunner(core::PluginLoader& loader, const core::GateConfig& config, const ReplayOptions& options,
               bool has_ground_truth);
  ~ReplayRunner();
  ReplayRunner(const ReplayRunner&) = delete;
  ReplayRunner& operator=(const ReplayRunner&) = delete;

  const std::vector<std::string>& proxy_ids() const noexcept;
  const std::vector<std::string>& proxy_classes() const noexcept;
  /// Decides every row of `chunk` into `rows` (resized to the chunk).
  void run(const ReplayInput& chunk, ReplayRows& rows);
  /// Metrics and counts of everything run so far.
  ReplaySummary summary() const;

 private:
  struct Stream;
  core::PluginLoader& loader_;
  core::GateConfig config_;
  ReplayOptions options_;
  core::GateCoreOptions core_options_;
  std::vector<std::unique_ptr<Stream>> streams_;
  ReplaySummary summary_;
  // One run of a stream's consecutive rows, gated together (GateCore::on_samples).
  std::vector<core::Sample> run_samples_;
  std::vector<core::GateClock> run_clocks_;
  std::vector<core::GateOutput> run_outputs_;
  std::vector<sdk::ProxyVerdict> run_verdicts_;
};

/// The whole input at once (tests, small files): a ReplayRunner over one chunk.
ReplayOutcome run_replay(const ReplayInput& input, core::PluginLoader& loader, const core::GateConfig& config,
                         const ReplayOptions& options = {});

/// Writes the decisions CSV chunk by chunk, numbers formatted with to_chars
/// into one reused buffer: frame,theta_hat,theta_gt,area,sigma,action,
/// hold_count,u, then stream, failed (ids of failing proxies joined by '|'),
/// reason (EXECUTED, PROXY_FAILED, ...), rejection (why the sample was
/// rejected) and one proxy.<id> column per proxy. u is empty before the
/// stream's first valid prediction (no command yet). "-" writes to standard
/// output; a file appears only at commit().
class JobThread;

class DecisionsWriter {
 public:
  /// with_stamp: a `stamp` column after `frame`, each row's capture stamp
  /// as the input gave it (exact decimal seconds; for an input with stamps).
  DecisionsWriter(const std::filesystem::path& file, const std::vector<std::string>& proxy_ids,
                  const std::vector<std::string>& proxy_classes, bool with_stamp = false);
  ~DecisionsWriter();
  DecisionsWriter(const DecisionsWriter&) = delete;
  DecisionsWriter& operator=(const DecisionsWriter&) = delete;

  void write(const ReplayInput& chunk, const ReplayRows& rows);
  /// Formats and writes on a thread of its own while the caller decides the
  /// next chunk: swaps `chunk` and `rows` with the writer's (the caller gets
  /// back an earlier pair to refill). Errors surface at the next call or at
  /// commit().
  void write_async(ReplayInput& chunk, ReplayRows& rows);
  void commit();

 private:
  void append_failed_field(std::string& out, std::uint32_t failed_mask) const;

  OutputFile writer_;
  std::vector<std::string> proxy_ids_;
  std::size_t sigma_index_;
  bool with_stamp_;
  std::string buffer_, failed_;
  // Each stream's field once, control bytes as \xHH (a `cat` runs no escape), quoted as CSV needs.
  std::vector<std::string> stream_fields_;
  std::vector<std::string> failed_fields_;  // the failed column, by mask
  // write_async's hand-over: one chunk in flight.
  ReplayInput pending_chunk_;
  ReplayRows pending_rows_;
  std::unique_ptr<JobThread> writing_;  // last: stopped before what it writes goes
};

void write_decisions_csv(const std::filesystem::path& file, const ReplayInput& input, const ReplayOutcome& outcome);

/// {"frames","exec_frac","mae_exec","mae_issued","mean_jerk","mae_pred","rmse_pred"}; null where undefined.
void write_metrics_json(const std::filesystem::path& file, const core::Metrics& metrics);
std::string metrics_json(const core::Metrics& metrics);

/// Human-readable table for stdout; `file` names the input in messages.
std::string format_metrics_table(const std::filesystem::path& file, const ReplaySummary& summary);

}  // namespace confgate::io
