#include "confgate/core/gate_core.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "confgate/core/text.hpp"

namespace confgate::core {

GateCore::GateCore(DecisionEngine engine, PluginPtr<sdk::HeadingPredictor> predictor, GateCoreOptions options)
    : engine_(std::move(engine)),
      predictor_(std::move(predictor)),
      batch_observations_(kBatchFrames),
      batch_decisions_(kBatchFrames),
      options_(options) {
  stale_events_.reserve(64);
  resume_events_.reserve(64);
}

void GateCore::reset() noexcept {
  engine_.reset();
  if (predictor_) predictor_->reset();
  order_ = StreamOrder{};
  rejected_numbers_size_ = 0;
  rejected_numbers_dropped_ = 0;
  last_accepted_steady_ = std::numeric_limits<double>::quiet_NaN();
  stale_ = false;
  counters_ = GateCounters{};
  last_error_.clear();
  stale_events_.clear();
  resume_events_.clear();
}

bool GateCore::stale_at(double steady_now) const noexcept {
  return order_.seen && steady_now - last_accepted_steady_ > options_.stale_timeout_s;  // false for NaN times
}

void GateCore::note_error(std::string message) noexcept {
  try {
    last_error_ = std::move(message);
  } catch (...) {  // out of memory for a message: the counters still tell
  }
}

GateOutput GateCore::reject(const SampleCheck& check, const Sample& sample) noexcept {
  ++counters_.rejected;
  if (check.reason != SampleRejection::kSequenceJump) {  // a forged number is no frame the source sent: no gap's
    if (rejected_numbers_size_ < rejected_numbers_.size())
      rejected_numbers_[rejected_numbers_size_++] = sample.sequence;
    else
      ++rejected_numbers_dropped_;
  }
  ++counters_.rejected_by[static_cast<std::size_t>(check.reason)];
  try {
    note_error(std::string(sample_field_name(check.field, options_.naming)) + ": " +
               describe_rejection(check, sample, order_, options_.limits, options_.naming));
  } catch (...) {
  }
  GateOutput out;
  out.decision = engine_.hold_without_prediction(Reason::kRejectedInput);
  out.sequence = order_.last_sequence;
  out.stamp_ns = order_.last_stamp_ns;
  out.rejection = check;
  return out;
}

void GateCore::note_sequence(std::uint64_t sequence, bool was_stale) noexcept {
  const bool restart = order_.seen && was_stale && sequence <= order_.last_sequence;
  const bool start = !order_.seen || restart;
  if (!order_.seen) counters_.first_sequence = sequence;
  if (restart) ++counters_.source_restarts;
  // Rejected frames were heard: at a start the lowest number heard counts,
  // and a gap is only the numbers neither accepted nor rejected. Rejected
  // numbers beyond this one stay for the next gap.
  const std::uint64_t previous = start ? 0 : order_.last_sequence;
  std::uint64_t first_heard = sequence, heard_in_gap = 0;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < rejected_numbers_size_; ++i) {
    const std::uint64_t number = rejected_numbers_[i];
    if (number > sequence) {
      rejected_numbers_[kept++] = number;
      continue;
    }
    if (number == 0) continue;
    first_heard = std::min(first_heard, number);
    if (number > previous && number < sequence) ++heard_in_gap;  // a repeated rejected number may count twice: clamped
  }
  rejected_numbers_size_ = kept;
  if (start && first_heard > 1) counters_.unheard_at_start += first_heard - 1;
  // After a stale spell without a restart the gap is what the outage lost.
  if (!start && sequence > order_.last_sequence + 1) {
    const std::uint64_t gap = sequence - order_.last_sequence - 1;
    heard_in_gap += rejected_numbers_dropped_;
    counters_.skipped_sequences += gap - std::min(gap, heard_in_gap);
  }
  rejected_numbers_dropped_ = 0;
}

void GateCore::accept(const Sample& sample, const GateClock& now) noexcept {
  if (stale_) {
    stale_ = false;
    try {
      resume_events_.push_back(now.wall);
    } catch (...) {
    }
  }
  order_.advance(sample);
  last_accepted_steady_ = now.steady;
  ++counters_.accepted;
}

GateOutput GateCore::on_no_detection(std::uint64_t sequence, double stamp, const GateClock& now,
                                     std::int64_t stamp_ns) noexcept {
  ++counters_.received;
  // Placeholder features that pass: only the stamp and the sequence are the frame's.
  Sample frame;
  frame.sequence = sequence;
  frame.stamp = stamp;
  frame.stamp_ns = stamp_ns;
  frame.cx = frame.cy = 0.5;
  frame.area = 0.5;
  frame.aspect_ratio = 1.0;
  SampleCheck check = check_sample_content(frame, options_.limits, now.wall);
  const bool was_stale = stale_at(now.steady);
  if (check.ok() && !was_stale) check = check_order(frame, order_, options_.limits.max_sequence_jump);
  if (!check.ok()) return reject(check, frame);
  note_sequence(sequence, was_stale);
  accept(frame, now);
  ++counters_.no_detection;
  GateOutput out;
  out.sequence = sequence;
  out.stamp = stamp;
  out.stamp_ns = stamp_ns;
  out.new_sample = true;
  out.decision = engine_.hold_without_prediction(Reason::kNoDetection);
  return out;
}

GateOutput GateCore::on_sample(const Sample& sample, const GateClock& now) noexcept {
  ++counters_.received;
  SampleCheck check = check_sample_content(sample, options_.limits, now.wall);
  // A stale stream accepts any sequence number and stamp: its source may have
  // restarted (counting from 1 again), and that must resume without a restart here.
  const bool was_stale = stale_at(now.steady);
  if (check.ok() && !was_stale) check = check_order(sample, order_, options_.limits.max_sequence_jump);
  const bool predict = std::isnan(sample.prediction) && !sample.heading_unknown;
  if (check.ok() && predict && (options_.prediction_required || !predictor_))
    check = {options_.prediction_required ? SampleRejection::kNonFinite : SampleRejection::kNoPrediction,
             SampleField::kPrediction};
  if (!check.ok()) return reject(check, sample);

  const std::uint64_t restarts_before = counters_.source_restarts;
  const StreamOrder previous = order_;
  note_sequence(sample.sequence, was_stale);
  accept(sample, now);

  GateOutput out;
  out.sequence = sample.sequence;
  out.stamp = sample.stamp;
  out.stamp_ns = sample.stamp_ns;
  out.new_sample = true;
  double prediction = sample.prediction;
  double sigma = sample.prediction_sigma;
  if (sample.heading_unknown && std::isnan(prediction)) {
    out.decision = engine_.hold_without_prediction(Reason::kNoHeading);
    return out;
  }
  if (predict) {
    // A restarted source is a new track: the predictor's history is not its.
    if (counters_.source_restarts != restarts_before) predictor_->reset();
    const bool continues = previous.seen && counters_.source_restarts == restarts_before;
    sdk::PredictionContext frame = prediction_context_of(sample);
    frame.frame = static_cast<std::int64_t>(sample.sequence);
    if (continues) frame.dt = seconds_between(previous, sample);
    std::string error;
    const sdk::HeadingEstimate estimate = guarded_predict(*predictor_, frame, &error);
    prediction = estimate.heading;
    sigma = estimate.sigma;
    if (std::isnan(prediction) && error.empty()) {  // the predictor cannot know: no fault
      out.decision = engine_.hold_without_prediction(Reason::kNoHeading);
      return out;
    }
    if (!check_prediction(prediction, options_.limits).ok() || std::isinf(sigma) || sigma < 0.0) {
      ++counters_.predictor_faults;
      try {
        note_error(error.empty() ? "predictor returned " + format_double(prediction) + ", not a heading within +-" +
                                       format_double(options_.limits.prediction_limit_deg) + " deg: frame held"
                                 : error);
      } catch (...) {
      }
      out.decision = engine_.hold_without_prediction(Reason::kPluginFault);
      out.decision.fault = PluginFault::kPredictorFailed;
      return out;
    }
  }
  out.decision = engine_.step(observation_of(sample, prediction, sigma));
  out.prediction = sdk::wrap_deg(prediction);
  out.judged = true;
  if (out.decision.fault != PluginFault::kNone) [[unlikely]] {
    ++counters_.fault_frames;
    try {
      note_error(engine_.last_fault());
    } catch (...) {
    }
  }
  return out;
}

sdk::Observation GateCore::observation_of(const Sample& sample, double prediction, double sigma) const noexcept {
  return observation_of_sample(sample, prediction, sigma, options_.naming);
}

std::size_t GateCore::on_samples(std::span<const Sample> samples, std::span<const GateClock> clocks,
                                 std::span<GateOutput> out, std::span<sdk::ProxyVerdict> verdicts) noexcept {
  return run_samples(samples, clocks, out, verdicts, {});
}

std::size_t GateCore::on_judged_samples(std::span<const Sample> samples, std::span<const GateClock> clocks,
                                        std::span<const sdk::ProxyVerdict* const> columns,
                                        std::span<GateOutput> out) noexcept {
  // Without a column a proxy fails every frame: an empty span would mean "judge here".
  static constexpr const sdk::ProxyVerdict* kNone[1] = {nullptr};
  return run_samples(samples, clocks, out, {},
                     columns.empty() ? std::span<const sdk::ProxyVerdict* const>(kNone) : columns);
}

std::size_t GateCore::run_samples(std::span<const Sample> samples, std::span<const GateClock> clocks,
                                  std::span<GateOutput> out, std::span<sdk::ProxyVerdict> verdicts,
                                  std::span<const sdk::ProxyVerdict* const> columns) noexcept {
  const std::size_t proxies = engine_.proxy_count();
  const bool with_verdicts = !verdicts.empty();
  const bool judged_elsewhere = !columns.empty();
  std::size_t first = 0, pending = 0;  // out[first, first + pending) accepted, waiting for the engine
  // The engine decides the waiting run, in order, before anything else may touch it.
  const auto judge_pending = [&] {
    if (pending == 0) return;
    const std::span<const sdk::Observation> run(batch_observations_.data(), pending);
    const std::span<Decision> decided(batch_decisions_.data(), pending);
    if (judged_elsewhere) {
      std::array<const sdk::ProxyVerdict*, DecisionEngine::kMaxProxies> rows{};
      const std::size_t n = std::min(columns.size(), rows.size());
      for (std::size_t i = 0; i < n; ++i) rows[i] = columns[i] ? columns[i] + first : nullptr;
      engine_.decide_batch(run, std::span<const sdk::ProxyVerdict* const>(rows.data(), n), decided);
    } else {
      engine_.step_batch(
          run, decided,
          with_verdicts ? verdicts.subspan(first * proxies, pending * proxies) : std::span<sdk::ProxyVerdict>{});
    }
    for (std::size_t k = 0; k < pending; ++k) {
      out[first + k].decision = batch_decisions_[k];
      if (batch_decisions_[k].fault != PluginFault::kNone) [[unlikely]] {
        ++counters_.fault_frames;
        try {
          note_error(engine_.last_fault());
        } catch (...) {
        }
      }
    }
    pending = 0;
  };
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& sample = samples[i];
    const GateClock& now = clocks[i];
    if (!std::isfinite(sample.prediction)) {  // a prediction to make, an unknown heading or a bad value
      judge_pending();
      out[i] = on_sample(sample, now);
      if (!out[i].rejection.ok()) return i + 1;
      if (with_verdicts && out[i].judged)
        std::copy(engine_.verdicts().begin(), engine_.verdicts().end(), verdicts.begin() + i * proxies);
      continue;
    }
    // on_sample's checks and bookkeeping, which never look at the engine.
    ++counters_.received;
    SampleCheck check = check_sample_content(sample, options_.limits, now.wall);
    const bool was_stale = stale_at(now.steady);
    if (check.ok() && !was_stale) check = check_order(sample, order_, options_.limits.max_sequence_jump);
    if (!check.ok()) {
      judge_pending();
      out[i] = reject(check, sample);
      return i + 1;
    }
    note_sequence(sample.sequence, was_stale);
    accept(sample, now);
    GateOutput& o = out[i];
    o = GateOutput{};
    o.sequence = sample.sequence;
    o.stamp = sample.stamp;
    o.stamp_ns = sample.stamp_ns;
    o.new_sample = true;
    o.prediction = sdk::wrap_deg(sample.prediction);
    o.judged = true;
    if (pending == kBatchFrames) judge_pending();
    if (pending == 0) first = i;
    batch_observations_[pending++] = observation_of(sample, sample.prediction, sample.prediction_sigma);
  }
  judge_pending();
  return samples.size();
}

std::optional<GateOutput> GateCore::on_idle(const GateClock& now) noexcept {
  if (!stale_at(now.steady)) return std::nullopt;
  if (!stale_) {
    stale_ = true;
    try {
      stale_events_.push_back(now.wall);
    } catch (...) {
    }
  }
  ++counters_.stale_outputs;
  GateOutput out;
  out.decision = engine_.hold_without_prediction(Reason::kStale);
  out.sequence = order_.last_sequence;
  out.stamp_ns = order_.last_stamp_ns;
  out.condition_since = last_accepted_steady_;
  return out;
}

sdk::PredictionContext prediction_context_of(const Sample& sample) noexcept {
  sdk::PredictionContext frame;
  frame.box = {sample.cx, sample.cy, sample.area, sample.aspect_ratio};
  frame.box_angle = sample.box_angle;
  frame.box_elongation = sample.box_elongation;
  frame.score = sample.score;
  frame.stamp_ns = sample.stamp_ns;
  return frame;
}

double seconds_between(const StreamOrder& previous, const Sample& sample) noexcept {
  std::int64_t difference = 0;
  if (previous.last_stamp_ns != kNoStamp && sample.stamp_ns != kNoStamp &&
      !__builtin_sub_overflow(sample.stamp_ns, previous.last_stamp_ns, &difference))  // hostile stamps may overflow
    return static_cast<double>(difference) * 1e-9;
  return sample.stamp - previous.last_stamp;  // NaN when either is unknown
}

sdk::HeadingEstimate guarded_predict(sdk::HeadingPredictor& predictor, const sdk::PredictionContext& frame,
                                     std::string* error) noexcept {
  try {
    return predictor.predict(frame);
  } catch (const std::exception& e) {
    try {
      if (error) *error = std::string("predictor threw: ") + e.what();
    } catch (...) {
    }
  } catch (...) {
    try {
      if (error) *error = "predictor threw a non-standard exception";
    } catch (...) {
    }
  }
  if (error && error->empty()) *error = "predictor threw";  // a fault, never 'cannot know'
  return {};
}

}  // namespace confgate::core
