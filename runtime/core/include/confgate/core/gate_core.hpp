// The gate of one stream without any transport: validation, ordering,
// staleness, prediction, the decision engine and the typed reason. A sample
// and the time go in; the command to publish comes out. `confgate replay`
// and the DDS gate node run this same code (the node adds threads, a
// watchdog and writers around it; see escalation.hpp for the rule applied
// where commands are published).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "confgate/core/decision_engine.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/core/reason.hpp"
#include "confgate/core/sample_validation.hpp"
#include "confgate/sdk/heading_predictor.hpp"

namespace confgate::core {

/// Seconds on two clocks: steady for liveness, wall (system) for comparing
/// with capture stamps. NaN: not known (replay has no receive clock).
struct GateClock {
  double steady = std::numeric_limits<double>::quiet_NaN();
  double wall = std::numeric_limits<double>::quiet_NaN();
};

struct GateCoreOptions {
  SampleLimits limits{};
  /// No accepted sample for this long (steady clock): the stream is stale.
  double stale_timeout_s = std::numeric_limits<double>::infinity();
  FieldNaming naming = FieldNaming::kDetectionMessage;  // field names in messages
  /// Every sample carries its prediction (replay): a NaN one is a
  /// non-finite field, not a request to predict.
  bool prediction_required = false;
};

/// What the gate publishes for one event.
struct GateOutput {
  Decision decision;
  std::uint64_t sequence = 0;  // the sample's; the last accepted one's when it answers no new sample
  double stamp = std::numeric_limits<double>::quiet_NaN();  // capture time; NaN: stamp it when published
  /// The capture stamp to publish, exactly as the detection carried it: the
  /// sample's for its own answer; the last accepted sample's for a rejected,
  /// stale, timed-out or escalated output; kNoStamp before any (the
  /// publisher stamps those with its clock).
  std::int64_t stamp_ns = kNoStamp;
  double prediction = std::numeric_limits<double>::quiet_NaN();  // wrapped prediction decided on; NaN if none
  /// Steady time at which the condition behind a HOLD began (stale: the
  /// last sample's arrival); NaN: the moment it is published.
  double condition_since = std::numeric_limits<double>::quiet_NaN();
  SampleCheck rejection;    // why the sample was rejected, when it was
  bool judged = false;      // the proxies judged this frame: engine().verdicts() are its verdicts
  bool new_sample = false;  // answers a newly accepted sample (false: stale, rejected, timeout)
};

struct GateCounters {
  std::uint64_t received = 0, accepted = 0, rejected = 0, skipped_sequences = 0, source_restarts = 0;
  std::uint64_t predictor_faults = 0, fault_frames = 0, stale_outputs = 0;
  std::uint64_t no_detection = 0;  // frames accepted without the tracked object in them
  std::array<std::uint64_t, static_cast<std::size_t>(SampleRejection::kCount)> rejected_by{};
  std::uint64_t first_sequence = 0;
  /// Frames a source numbered before the first one heard from it (at start
  /// and after each restart): a best-effort reader only hears a writer once
  /// its own side of discovery has finished.
  std::uint64_t unheard_at_start = 0;
};

class GateCore {
 public:
  /// predictor may be null: then every sample must carry its prediction.
  GateCore(DecisionEngine engine, PluginPtr<sdk::HeadingPredictor> predictor, GateCoreOptions options);

  /// A sample arrived at `now`. Never throws.
  GateOutput on_sample(const Sample& sample, const GateClock& now) noexcept;
  /// on_sample() over consecutive samples of this stream, each at its own
  /// clock, with identical outputs and state: runs of samples that carry a
  /// finite prediction are judged by the engine's step_batch (each proxy a
  /// chunk of frames per call); any other sample takes on_sample's path.
  /// verdicts, when not empty, receives samples.size() x proxy_count()
  /// verdicts, row-major (a row that was not judged is left as it was).
  /// clocks and out are as long as samples. Returns how many samples it
  /// handled: all, or up to and including the first rejected one, so that
  /// last_error() still tells that rejection. Never throws or allocates.
  [[nodiscard]] std::size_t on_samples(std::span<const Sample> samples, std::span<const GateClock> clocks,
                                       std::span<GateOutput> out, std::span<sdk::ProxyVerdict> verdicts = {}) noexcept;
  /// on_samples() with the proxies' verdicts judged elsewhere, once for
  /// every gate that runs on the same frames (the evaluation runs each gate
  /// x policy on one stream): columns[i][k] is proxy i's verdict on
  /// samples[k], judged (DecisionEngine::judge_batch) on exactly the frames
  /// this gate judges, in order: the accepted samples with a finite
  /// prediction, which are the same for every gate with these options
  /// (out[k].judged of any of them, e.g. a gate without proxies). Rows of
  /// other frames are not read; a missing column fails its proxy. The core
  /// must have no predictor: samples carry their predictions. Same return
  /// as on_samples(). Never throws or allocates.
  [[nodiscard]] std::size_t on_judged_samples(std::span<const Sample> samples, std::span<const GateClock> clocks,
                                              std::span<const sdk::ProxyVerdict* const> columns,
                                              std::span<GateOutput> out) noexcept;
  /// A frame arrived without the tracked object in it (a detector's empty
  /// result): only its stamp and sequence are checked. The stream is alive,
  /// nothing is judged, the last command is held with reason NO_DETECTION.
  /// Never throws.
  GateOutput on_no_detection(std::uint64_t sequence, double stamp, const GateClock& now,
                             std::int64_t stamp_ns = kNoStamp) noexcept;
  /// No sample: a STALE hold when the stream is stale at `now` (after its
  /// first sample); nothing otherwise.
  std::optional<GateOutput> on_idle(const GateClock& now) noexcept;
  bool stale_at(double steady_now) const noexcept;
  /// A new stream: engine history, ordering, staleness and counters forgotten.
  void reset() noexcept;
  bool marked_stale() const noexcept { return stale_; }

  DecisionEngine& engine() noexcept { return engine_; }
  const DecisionEngine& engine() const noexcept { return engine_; }
  const GateCounters& counters() const noexcept { return counters_; }
  const GateCoreOptions& options() const noexcept { return options_; }
  /// The last rejection or fault, for status and reports; empty before any.
  const std::string& last_error() const noexcept { return last_error_; }
  /// Wall times at which the stream went stale and resumed.
  const std::vector<double>& stale_events() const noexcept { return stale_events_; }
  const std::vector<double>& resume_events() const noexcept { return resume_events_; }

 private:
  GateOutput reject(const SampleCheck& check, const Sample& sample) noexcept;
  // The stream is alive with this sample: order, staleness, counters.
  void accept(const Sample& sample, const GateClock& now) noexcept;
  // Counts first, restarted, skipped and unheard sequence numbers; before accept().
  void note_sequence(std::uint64_t sequence, bool was_stale) noexcept;
  void note_error(std::string message) noexcept;

  // on_samples() and on_judged_samples(): the engine's own proxies judge
  // unless columns is not empty.
  std::size_t run_samples(std::span<const Sample> samples, std::span<const GateClock> clocks, std::span<GateOutput> out,
                          std::span<sdk::ProxyVerdict> verdicts,
                          std::span<const sdk::ProxyVerdict* const> columns) noexcept;

  // A sample as the engine judges it, with the prediction it carries or was given.
  sdk::Observation observation_of(const Sample& sample, double prediction, double sigma) const noexcept;

  DecisionEngine engine_;
  PluginPtr<sdk::HeadingPredictor> predictor_;
  // on_samples' run of accepted frames, judged together (sized once, at construction).
  static constexpr std::size_t kBatchFrames = 256;
  std::vector<sdk::Observation> batch_observations_;
  std::vector<Decision> batch_decisions_;
  GateCoreOptions options_;
  StreamOrder order_;
  // Sequence numbers rejected since the last accepted sample: those frames
  // were heard, so they are neither unheard at a start nor skipped in a gap.
  // Kept in a fixed array (no allocation); beyond it only counted, and
  // counted as inside the next gap.
  static constexpr std::size_t kRejectedNumbersKept = 16;
  std::array<std::uint64_t, kRejectedNumbersKept> rejected_numbers_{};
  std::size_t rejected_numbers_size_ = 0;
  std::uint64_t rejected_numbers_dropped_ = 0;
  double last_accepted_steady_ = std::numeric_limits<double>::quiet_NaN();
  bool stale_ = false;
  GateCounters counters_;
  std::string last_error_;
  std::vector<double> stale_events_, resume_events_;
};

/// A predictor that throws is a fault: the estimate is NaN and, when error
/// is not null, *error says why (never empty then; only a fault allocates).
sdk::HeadingEstimate guarded_predict(sdk::HeadingPredictor& predictor, const sdk::PredictionContext& frame,
                                     std::string* error) noexcept;

/// What a predictor sees of a sample: box, oriented box, score, stamp (the
/// caller sets frame, dt and stream).
sdk::PredictionContext prediction_context_of(const Sample& sample) noexcept;

/// Seconds from the stream's last accepted sample to this one: by the
/// integer stamps when both have them, else by the double ones; NaN when
/// either is unknown.
double seconds_between(const StreamOrder& previous, const Sample& sample) noexcept;

}  // namespace confgate::core
