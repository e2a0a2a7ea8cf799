// The decision layer for one stream: proxies -> EXECUTE/HOLD (with
// debounce) -> the policy's command. step() is the hot path: no exception, no allocation.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <algorithm>
#include <cmath>

#include "confgate/core/loader.hpp"
#include "confgate/core/reason.hpp"
#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/hold_policy.hpp"
#include "confgate/sdk/observation.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::core {

/// A plugin that misbehaved on this frame (the engine isolated it).
enum class PluginFault : std::uint8_t {
  kNone,
  kProxyThrew,
  kProxyNonFinite,
  kPolicyThrew,
  kPolicyNonFinite,
  kPredictorFailed
};
const char* plugin_fault_name(PluginFault fault) noexcept;

/// Faults isolated so far, for reports and GateStatus.
struct FaultCounts {
  std::uint64_t proxy_threw = 0, proxy_non_finite = 0, policy_threw = 0, policy_non_finite = 0;
  PluginFault last = PluginFault::kNone;
  std::uint32_t last_proxy = 0;  // index of the proxy behind the last proxy fault
  std::uint64_t total() const noexcept { return proxy_threw + proxy_non_finite + policy_threw + policy_non_finite; }
};

struct Decision {
  Action action = Action::kHold;
  PluginFault fault = PluginFault::kNone;  // these four fit in one word: Decision stays 24 bytes
  Reason reason = Reason::kNoCommandYet;
  bool has_command = false;      // false only before the stream's first valid prediction
  std::uint32_t hold_count = 0;  // consecutive non-EXECUTE frames including this one; 0 on EXECUTE
  double command =
      std::numeric_limits<double>::quiet_NaN();  // issued heading u_t [deg] in [-180, 180); NaN iff !has_command
  std::uint32_t failed_mask = 0;                 // bit i set when proxy i failed or was not ready; nothing else
};
static_assert(sizeof(Decision) == 24);

struct ProxySlot {
  std::string id;          // the config's name for this proxy, e.g. "stability"
  std::string class_name;  // plugin class, e.g. "confgate/StabilityProxy"
  PluginPtr<sdk::ReliabilityProxy> proxy;
};

/// How the verdicts become EXECUTE/HOLD, beyond "every proxy passes".
struct EngineOptions {
  /// After a HOLD, EXECUTE resumes only on the debounce_frames-th passing
  /// frame in a row (earlier ones HOLD as DEBOUNCING). 1 = the paper.
  std::uint32_t debounce_frames = 1;
};

class DecisionEngine {
 public:
  static constexpr std::size_t kMaxProxies = 32;  // failed_mask width

  /// Throws std::invalid_argument for more than kMaxProxies proxies, no
  /// policy or debounce_frames 0.
  DecisionEngine(std::vector<ProxySlot> proxies, PluginPtr<sdk::HoldPolicy> policy, std::string policy_class,
                 EngineOptions options = {});

  /// Gate: EXECUTE iff every proxy passes (no proxy: always execute) and the
  /// debounce is satisfied. Every proxy sees every frame, so windowed
  /// proxies stay current during HOLD. The prediction is wrapped to
  /// [-180, 180) before any proxy or policy sees it, so no difference of
  /// predictions can overflow. The policy then issues the command from the
  /// frame's context (every frame with a prediction). A non-finite
  /// prediction is never judged: it is hold_without_prediction(kRejectedInput).
  Decision step(const sdk::Observation& observation) noexcept;

  /// step() over consecutive frames of this stream, with identical results:
  /// each proxy judges a chunk of frames per virtual call. When
  /// verdicts_out is not empty it receives in.size() x proxy_count()
  /// verdicts, row-major. out.size() must equal in.size().
  void step_batch(std::span<const sdk::Observation> in, std::span<Decision> out,
                  std::span<sdk::ProxyVerdict> verdicts_out = {}) noexcept;

  /// The fast path for running many gates on the same frames (the
  /// evaluation): step_batch() with each proxy's verdicts judged once,
  /// elsewhere, by judge_batch() on an instance configured like the
  /// engine's proxy i; columns[i] points at its in.size() verdicts. The
  /// engine's own proxies are not consulted; the gate logic, debounce,
  /// policy and fault handling are step_batch()'s, so the results are too
  /// (except that a proxy's throw is reported by judge_batch, not here). A
  /// proxy whose column is missing (columns shorter than the engine's
  /// proxies, or null) fails on every frame, not ready.
  void decide_batch(std::span<const sdk::Observation> in, std::span<const sdk::ProxyVerdict* const> columns,
                    std::span<Decision> out) noexcept;

  /// One proxy's verdicts on consecutive frames of a stream, as step() would
  /// obtain them: non-finite predictions are not shown to it (a default,
  /// failing verdict), others are wrapped first; a throw fails the chunk
  /// and resets the proxy. Returns the number of throws.
  static std::size_t judge_batch(sdk::ReliabilityProxy& proxy, std::span<const sdk::Observation> in,
                                 std::span<sdk::ProxyVerdict> out) noexcept;

  /// A HOLD without a new prediction to judge (stale stream, rejected
  /// sample, predictor fault, plugin timeout): the last command is repeated
  /// and the hold count goes on; the policy is not asked. Before any
  /// command exists there is nothing to repeat: reason NO_COMMAND_YET, no command.
  Decision hold_without_prediction(Reason reason) noexcept;

  /// Verdicts of the last step(), one per proxy in configuration order.
  std::span<const sdk::ProxyVerdict> verdicts() const noexcept { return verdicts_; }
  std::size_t proxy_count() const noexcept { return proxies_.size(); }
  const ProxySlot& proxy(std::size_t i) const noexcept { return proxies_[i]; }
  const std::string& policy_class() const noexcept { return policy_class_; }
  const EngineOptions& options() const noexcept { return options_; }
  const FaultCounts& faults() const noexcept { return faults_; }
  /// "proxy 'area' threw" etc.; empty before any fault. Not for the hot path.
  std::string last_fault() const;

  /// Start a new stream: history of proxies, policy and command forgotten.
  void reset() noexcept;

 private:
  std::vector<ProxySlot> proxies_;
  std::vector<sdk::ReliabilityProxy*> raw_proxies_;  // hot-path view of proxies_
  PluginPtr<sdk::HoldPolicy> policy_;
  std::string policy_class_;
  EngineOptions options_;
  bool hold_frames_only_ = false;  // the policy's scope() is kHoldFramesOnly
  std::vector<sdk::ProxyVerdict> verdicts_;
  std::vector<sdk::ProxyReading> readings_;  // the policy's view of the frame's verdicts
  double previous_command_ = std::numeric_limits<double>::quiet_NaN();
  double previous_stamp_ = std::numeric_limits<double>::quiet_NaN();  // of the last frame given to the policy
  std::uint32_t hold_count_ = 0;
  std::uint32_t passing_run_ = 0;  // consecutive frames every proxy passed
  bool has_command_ = false;
  static constexpr std::size_t kChunk = 256;
  std::vector<sdk::ProxyVerdict> chunk_verdicts_;  // kChunk per proxy, proxy-major
  FaultCounts faults_;
  PluginFault frame_fault_ = PluginFault::kNone;  // of the frame being decided

  // prediction is finite and wrapped; readings_ hold the frame's verdicts;
  // not_ready marks proxies without a ready verdict.
  // fill_readings() copies the frame's verdicts into readings_; called only
  // when the policy is (most frames of the paper's policies need no call).
  template <typename FillReadings>
  Decision decide(const sdk::Observation& observation, double prediction, std::uint32_t failed, std::uint32_t not_ready,
                  FillReadings&& fill_readings) noexcept;
  void set_reading(std::size_t i, const sdk::ProxyVerdict& v) noexcept {
    readings_[i].value = v.value;
    readings_[i].ready = v.ready;
    readings_[i].pass = v.pass;
  }
  // Isolation: a throw or a ready non-finite value fails the proxy for the frame.
  sdk::ProxyVerdict guarded_evaluate(std::size_t i, const sdk::Observation& o) noexcept;
  void guarded_evaluate_batch(std::size_t i, std::span<const sdk::Observation> in,
                              std::span<sdk::ProxyVerdict> out) noexcept;
  void note_proxy_fault(std::size_t i, PluginFault fault) noexcept;
  // Out of line and cold: the catch blocks stay small in the hot loops.
  [[gnu::cold, gnu::noinline]] void isolate_throw(std::size_t i) noexcept;
  [[gnu::cold, gnu::noinline]] void note_policy_fault(PluginFault fault) noexcept;
  // step() on a finite prediction already in [-180, 180).
  Decision step_in_range(const sdk::Observation& observation) noexcept;
  // step() on a prediction outside [-180, 180): a wrapped copy is judged.
  // Out of line, so the common path builds no copy.
  [[gnu::noinline]] Decision step_wrapped(const sdk::Observation& observation, double prediction) noexcept {
    sdk::Observation wrapped = observation;
    wrapped.theta_hat = prediction;
    return step_in_range(wrapped);
  }
  // Out of line: keeps decide() small where the paper's policies need no call.
  [[gnu::noinline]] double call_policy(const sdk::Observation& observation, double dt, double prediction, Action action,
                                       Reason reason, bool& threw) noexcept;
  bool check_verdict(std::size_t i, sdk::ProxyVerdict& v) noexcept {
    if (!v.ready || std::isfinite(v.value)) return true;
    v.pass = false;
    note_proxy_fault(i, PluginFault::kProxyNonFinite);
    return false;
  }
};

// Defined inline: the per-frame path is a few virtual calls, and letting the
// caller inline the rest keeps the plugin overhead small.
inline Decision DecisionEngine::step(const sdk::Observation& observation) noexcept {
  const double raw = observation.theta_hat;
  if (!std::isfinite(raw)) [[unlikely]] {
    for (auto& v : verdicts_) v = sdk::ProxyVerdict{};
    return hold_without_prediction(Reason::kRejectedInput);
  }
  const double prediction = sdk::wrap_deg(raw);
  if (prediction != raw) [[unlikely]]
    return step_wrapped(observation, prediction);
  return step_in_range(observation);
}

inline Decision DecisionEngine::step_in_range(const sdk::Observation& observation) noexcept {
  std::uint32_t failed = 0, not_ready = 0;
  const std::size_t n = raw_proxies_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const sdk::ProxyVerdict verdict = guarded_evaluate(i, observation);
    verdicts_[i] = verdict;
    failed |= static_cast<std::uint32_t>(!(verdict.ready && verdict.pass)) << i;
    not_ready |= static_cast<std::uint32_t>(!verdict.ready) << i;
  }
  return decide(observation, observation.theta_hat, failed, not_ready, [this] {
    for (std::size_t i = 0; i < verdicts_.size(); ++i) set_reading(i, verdicts_[i]);
  });
}

inline Decision DecisionEngine::hold_without_prediction(Reason reason) noexcept {
  Decision decision;
  decision.action = Action::kHold;
  decision.hold_count = ++hold_count_;
  passing_run_ = 0;
  if (has_command_) {
    decision.reason = reason;
    decision.has_command = true;
    decision.command = previous_command_;
  }  // else: the defaults say NO_COMMAND_YET, no command
  return decision;
}

inline void DecisionEngine::note_proxy_fault(std::size_t i, PluginFault fault) noexcept {
  (fault == PluginFault::kProxyThrew ? faults_.proxy_threw : faults_.proxy_non_finite) += 1;
  faults_.last = fault;
  faults_.last_proxy = static_cast<std::uint32_t>(i);
  frame_fault_ = fault;
}

inline sdk::ProxyVerdict DecisionEngine::guarded_evaluate(std::size_t i, const sdk::Observation& o) noexcept {
  sdk::ProxyVerdict v;
  try {
    v = raw_proxies_[i]->evaluate(o);
  } catch (...) {
    isolate_throw(i);
    return sdk::ProxyVerdict{};
  }
  if (v.ready && !((v.value - v.value) == 0.0)) [[unlikely]]
    check_verdict(i, v);
  return v;
}

inline void DecisionEngine::guarded_evaluate_batch(std::size_t i, std::span<const sdk::Observation> in,
                                                   std::span<sdk::ProxyVerdict> out) noexcept {
  try {
    raw_proxies_[i]->evaluate_batch(in, out);
  } catch (...) {
    // Which frame threw is unknown: the whole chunk fails this proxy.
    isolate_throw(i);
    for (auto& v : out) v = sdk::ProxyVerdict{};
  }
}

template <typename FillReadings>
inline Decision DecisionEngine::decide(const sdk::Observation& observation, double prediction, std::uint32_t failed,
                                       std::uint32_t not_ready, FillReadings&& fill_readings) noexcept {
  Decision decision;
  decision.failed_mask = failed;
  Action action;
  Reason reason;
  if (failed == 0) {
    ++passing_run_;
    const bool resumed = hold_count_ == 0 || passing_run_ >= options_.debounce_frames;
    action = resumed ? Action::kExecute : Action::kHold;
    reason = resumed ? Reason::kExecuted : Reason::kDebouncing;
  } else {
    passing_run_ = 0;
    action = Action::kHold;
    reason = (failed & ~not_ready) != 0 ? Reason::kProxyFailed : Reason::kNotReady;
  }
  const double previous_stamp = previous_stamp_;
  previous_stamp_ = observation.stamp;

  double command;
  bool has_command = true;
  if (hold_frames_only_ && (action == Action::kExecute || !has_command_)) {
    command = prediction;  // the policy's promise (PolicyScope::kHoldFramesOnly): no call needed
  } else {
    fill_readings();
    bool threw = false;
    // dt: NaN when either stamp is unknown.
    command = call_policy(observation, observation.stamp - previous_stamp, prediction, action, reason, threw);
    if (!std::isfinite(command)) [[unlikely]] {
      // A misbehaving policy never yields NaN: HOLD on the previous command
      // (none before the stream's first: NO_COMMAND_YET).
      note_policy_fault(threw ? PluginFault::kPolicyThrew : PluginFault::kPolicyNonFinite);
      action = Action::kHold;
      command = previous_command_;
      has_command = has_command_;
      if (!has_command) reason = Reason::kNoCommandYet;
    }
  }
  hold_count_ = action == Action::kExecute ? 0 : hold_count_ + 1;
  if (frame_fault_ != PluginFault::kNone) [[unlikely]] {
    if (has_command) reason = Reason::kPluginFault;
  }
  decision.action = action;
  decision.reason = reason;
  decision.fault = frame_fault_;
  frame_fault_ = PluginFault::kNone;
  decision.hold_count = hold_count_;
  decision.command = command;
  decision.has_command = has_command;
  if (has_command) {
    previous_command_ = command;
    has_command_ = true;
  }
  return decision;
}

inline void DecisionEngine::step_batch(std::span<const sdk::Observation> in, std::span<Decision> out,
                                       std::span<sdk::ProxyVerdict> verdicts_out) noexcept {
  const std::size_t n = raw_proxies_.size();
  for (std::size_t start = 0; start < in.size(); start += kChunk) {
    const std::size_t count = std::min(kChunk, in.size() - start);
    const auto chunk = in.subspan(start, count);
    bool all_in_range = true;  // finite and already wrapped (false for NaN)
    for (const auto& o : chunk) all_in_range &= (o.theta_hat >= -180.0) & (o.theta_hat < 180.0);
    if (!all_in_range) {
      // Rare: step() wraps and keeps non-finite predictions from the proxies.
      for (std::size_t f = 0; f < count; ++f) {
        out[start + f] = step(chunk[f]);
        if (!verdicts_out.empty())
          for (std::size_t i = 0; i < n; ++i) verdicts_out[(start + f) * n + i] = verdicts_[i];
      }
      continue;
    }
    std::uint32_t chunk_threw = 0;  // proxies whose whole chunk failed by a throw
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t before = faults_.proxy_threw;
      guarded_evaluate_batch(i, chunk, std::span(chunk_verdicts_.data() + i * kChunk, count));
      chunk_threw |= static_cast<std::uint32_t>(faults_.proxy_threw != before) << i;
    }
    frame_fault_ = PluginFault::kNone;
    // The next chunk's frames come into the cache while this one is decided,
    // a frame's prefetch per decided frame: faster in interleaved A/B runs of
    // bench_decision than the whole next chunk prefetched at once before the
    // proxies run (docs/measurement-log.md).
    const std::size_t ahead = std::min(kChunk, in.size() - std::min(in.size(), start + kChunk));
    for (std::size_t f = 0; f < count; ++f) {
      if (f < ahead) __builtin_prefetch(&in[start + kChunk + f].theta_hat);
      std::uint32_t failed = 0, not_ready = 0;
      for (std::size_t i = 0; i < n; ++i) {
        sdk::ProxyVerdict& v = chunk_verdicts_[i * kChunk + f];
        const bool finite = (v.value - v.value) == 0.0;  // false for NaN and +-Inf, without a branch
        failed |= static_cast<std::uint32_t>(!(v.ready && v.pass && finite)) << i;
        not_ready |= static_cast<std::uint32_t>(!v.ready) << i;
        if (v.ready && !finite) [[unlikely]]
          check_verdict(i, v);
      }
      if (chunk_threw) frame_fault_ = PluginFault::kProxyThrew;
      out[start + f] = decide(chunk[f], chunk[f].theta_hat, failed, not_ready, [this, f, n] {
        for (std::size_t i = 0; i < n; ++i) set_reading(i, chunk_verdicts_[i * kChunk + f]);
      });
    }
    if (!verdicts_out.empty())
      for (std::size_t f = 0; f < count; ++f)
        for (std::size_t i = 0; i < n; ++i) verdicts_out[(start + f) * n + i] = chunk_verdicts_[i * kChunk + f];
    for (std::size_t i = 0; i < n; ++i) verdicts_[i] = chunk_verdicts_[i * kChunk + count - 1];
  }
}

inline void DecisionEngine::decide_batch(std::span<const sdk::Observation> in,
                                         std::span<const sdk::ProxyVerdict* const> columns,
                                         std::span<Decision> out) noexcept {
  const std::size_t n = raw_proxies_.size();
  // A proxy without a verdict column (a short or null input) fails, not ready:
  // a verdict nobody judged must never let a frame EXECUTE.
  std::uint32_t missing = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (i >= columns.size() || columns[i] == nullptr) missing |= std::uint32_t{1} << i;
  const sdk::ProxyVerdict unjudged{};
  for (std::size_t f = 0; f < in.size(); ++f) {
    const double raw = in[f].theta_hat;
    if (!std::isfinite(raw)) [[unlikely]] {
      out[f] = hold_without_prediction(Reason::kRejectedInput);
      continue;
    }
    std::uint32_t failed = 0, not_ready = 0, non_finite = 0;
    for (std::size_t i = 0; i < n; ++i) {
      sdk::ProxyVerdict v = (missing >> i & 1u) ? unjudged : columns[i][f];
      const bool finite = (v.value - v.value) == 0.0;
      failed |= static_cast<std::uint32_t>(!(v.ready && v.pass && finite)) << i;
      not_ready |= static_cast<std::uint32_t>(!v.ready) << i;
      if (v.ready && !finite) [[unlikely]] {
        check_verdict(i, v);
        non_finite |= std::uint32_t{1} << i;
      }
    }
    // The policy sees a non-finite ready verdict as failing, as step_batch shows it.
    const auto fill = [this, &columns, &unjudged, f, n, non_finite, missing] {
      for (std::size_t i = 0; i < n; ++i) {
        sdk::ProxyVerdict v = (missing >> i & 1u) ? unjudged : columns[i][f];
        if (non_finite >> i & 1u) v.pass = false;
        set_reading(i, v);
      }
    };
    const double prediction = sdk::wrap_deg(raw);
    if (prediction != raw) [[unlikely]] {
      sdk::Observation wrapped = in[f];
      wrapped.theta_hat = prediction;
      out[f] = decide(wrapped, prediction, failed, not_ready, fill);
    } else {
      out[f] = decide(in[f], prediction, failed, not_ready, fill);
    }
  }
}

}  // namespace confgate::core
