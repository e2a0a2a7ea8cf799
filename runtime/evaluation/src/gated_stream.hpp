// The evaluation decides through GateCore, the code replay and the gate node
// run (validation, ordering, engine, typed reason), on samples that carry
// their prediction: what is evaluated is what runs.
#pragma once

#include <cmath>
#include <span>
#include <vector>

#include "confgate/core/decision_engine.hpp"
#include "confgate/core/gate_core.hpp"
#include "confgate/core/sample_validation.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::evaluation {

/// A gate for evaluated streams: no predictor (the evaluation predicts once
/// per perturbed trial), no clocks (samples carry their stamps), replay's
/// frame numbering.
inline core::GateCore evaluation_gate(core::DecisionEngine engine) {
  core::GateCoreOptions options;
  options.naming = core::FieldNaming::kReplayCsv;
  return core::GateCore(std::move(engine), nullptr, options);
}

/// One stream's frames as samples, and a gate's decisions on them.
class GatedStream {
 public:
  /// The frames to gate: a NaN prediction is a frame whose heading is
  /// unknown (a missed detection or a predictor that failed): it HOLDs.
  void load(std::span<const sdk::Observation> frames) {
    samples_.resize(frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      samples_[i] = core::sample_of_observation(frames[i]);
      samples_[i].heading_unknown = std::isnan(frames[i].theta_hat);
    }
    clocks_.assign(frames.size(), core::GateClock{});
    outputs_.resize(frames.size());
  }

  /// `gate` on every loaded frame, from a reset; its own proxies judge.
  void run(core::GateCore& gate, std::span<core::Decision> decisions) { run_impl(gate, decisions, nullptr); }
  /// The same with verdicts judged once elsewhere (GateCore::on_judged_samples):
  /// columns[i][k] is proxy i's verdict on frame k.
  void run_judged(core::GateCore& gate, std::span<const sdk::ProxyVerdict* const> columns,
                  std::span<core::Decision> decisions) {
    run_impl(gate, decisions, &columns);
  }

  std::size_t size() const noexcept { return samples_.size(); }
  /// After a run: whether frame k was judged (accepted with a prediction).
  bool judged(std::size_t k) const noexcept { return outputs_[k].judged; }

 private:
  void run_impl(core::GateCore& gate, std::span<core::Decision> decisions,
                const std::span<const sdk::ProxyVerdict* const>* columns) {
    gate.reset();
    const std::size_t n = samples_.size();
    const std::span<const core::Sample> samples(samples_);
    const std::span<const core::GateClock> clocks(clocks_);
    const std::span<core::GateOutput> outputs(outputs_);
    // A rejected sample ends a call (GateCore keeps its message); the next call goes on after it.
    for (std::size_t k = 0; k < n;) {
      if (columns) {
        shifted_.assign(columns->begin(), columns->end());
        for (auto& c : shifted_) c = c ? c + k : nullptr;
        k += gate.on_judged_samples(samples.subspan(k), clocks.subspan(k), shifted_, outputs.subspan(k));
      } else {
        k += gate.on_samples(samples.subspan(k), clocks.subspan(k), outputs.subspan(k));
      }
    }
    for (std::size_t k = 0; k < n; ++k) decisions[k] = outputs_[k].decision;
  }

  std::vector<core::Sample> samples_;
  std::vector<core::GateClock> clocks_;
  std::vector<core::GateOutput> outputs_;
  std::vector<const sdk::ProxyVerdict*> shifted_;
};

}  // namespace confgate::evaluation
