#include "confgate/core/decision_engine.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "confgate/sdk/angles.hpp"

namespace confgate::core {

DecisionEngine::DecisionEngine(std::vector<ProxySlot> proxies, PluginPtr<sdk::HoldPolicy> policy,
                               std::string policy_class, EngineOptions options)
    : proxies_(std::move(proxies)),
      policy_(std::move(policy)),
      policy_class_(std::move(policy_class)),
      options_(options) {
  if (options_.debounce_frames == 0) throw std::invalid_argument("debounce_frames must be at least 1");
  if (proxies_.size() > kMaxProxies)
    throw std::invalid_argument("a gate takes at most " + std::to_string(kMaxProxies) + " proxies, got " +
                                std::to_string(proxies_.size()));
  if (!policy_) throw std::invalid_argument("a gate needs a hold policy");
  hold_frames_only_ = policy_->scope() == sdk::PolicyScope::kHoldFramesOnly;
  for (auto& slot : proxies_) {
    if (!slot.proxy) throw std::invalid_argument("proxy '" + slot.id + "' has no instance");
    raw_proxies_.push_back(slot.proxy.get());
    readings_.push_back(sdk::ProxyReading{slot.id.c_str()});  // the id strings stay put: proxies_ is never resized
  }
  verdicts_.resize(proxies_.size());
  chunk_verdicts_.resize(proxies_.size() * kChunk);
}

const char* plugin_fault_name(PluginFault fault) noexcept {
  switch (fault) {
    case PluginFault::kNone:
      return "none";
    case PluginFault::kProxyThrew:
      return "proxy threw";
    case PluginFault::kProxyNonFinite:
      return "proxy returned a non-finite value";
    case PluginFault::kPolicyThrew:
      return "hold policy threw";
    case PluginFault::kPolicyNonFinite:
      return "hold policy returned a non-finite heading";
    case PluginFault::kPredictorFailed:
      return "predictor threw or returned no usable heading";
  }
  return "?";
}

std::string DecisionEngine::last_fault() const {
  switch (faults_.last) {
    case PluginFault::kNone:
    case PluginFault::kPredictorFailed:
      return "";
    case PluginFault::kProxyThrew:
    case PluginFault::kProxyNonFinite:
      return "proxy '" + proxies_[faults_.last_proxy].id + "' (" + proxies_[faults_.last_proxy].class_name + ") " +
             (faults_.last == PluginFault::kProxyThrew ? "threw: the frame failed it and it was reset"
                                                       : "returned a non-finite value: the frame failed it");
    case PluginFault::kPolicyThrew:
    case PluginFault::kPolicyNonFinite:
      return "hold policy " + policy_class_ +
             (faults_.last == PluginFault::kPolicyThrew ? " threw" : " returned a non-finite heading") +
             ": the previous command was held";
  }
  return "";
}

void DecisionEngine::isolate_throw(std::size_t i) noexcept {
  note_proxy_fault(i, PluginFault::kProxyThrew);
  raw_proxies_[i]->reset();  // its state may be half updated: start its history again
}

double DecisionEngine::call_policy(const sdk::Observation& observation, double dt, double prediction, Action action,
                                   Reason reason, bool& threw) noexcept {
  sdk::PolicyContext context;
  context.observation = &observation;
  context.dt = dt;
  context.prediction = prediction;
  context.previous_command = previous_command_;
  context.has_previous = has_command_;
  context.action = action;
  context.reason = reason;
  context.hold_count = action == Action::kExecute ? 0 : hold_count_ + 1;
  context.verdicts = readings_;
  try {
    return sdk::wrap_deg(policy_->issue(context));
  } catch (...) {
    threw = true;
    return std::numeric_limits<double>::quiet_NaN();
  }
}

void DecisionEngine::note_policy_fault(PluginFault fault) noexcept {
  ++(fault == PluginFault::kPolicyThrew ? faults_.policy_threw : faults_.policy_non_finite);
  faults_.last = frame_fault_ = fault;
  if (fault == PluginFault::kPolicyThrew) policy_->reset();  // its state may be half updated
}

std::size_t DecisionEngine::judge_batch(sdk::ReliabilityProxy& proxy, std::span<const sdk::Observation> in,
                                        std::span<sdk::ProxyVerdict> out) noexcept {
  std::size_t throws = 0;
  for (std::size_t start = 0; start < in.size(); start += kChunk) {
    const std::size_t count = std::min(kChunk, in.size() - start);
    const auto chunk = in.subspan(start, count);
    const auto verdicts = out.subspan(start, count);
    bool all_in_range = true;
    for (const auto& o : chunk) all_in_range &= (o.theta_hat >= -180.0) & (o.theta_hat < 180.0);
    try {
      if (all_in_range) {
        proxy.evaluate_batch(chunk, verdicts);
      } else {
        for (std::size_t f = 0; f < count; ++f) {
          if (!std::isfinite(chunk[f].theta_hat)) {
            verdicts[f] = sdk::ProxyVerdict{};
            continue;
          }
          sdk::Observation wrapped = chunk[f];
          wrapped.theta_hat = sdk::wrap_deg(wrapped.theta_hat);
          verdicts[f] = proxy.evaluate(wrapped);
        }
      }
    } catch (...) {
      ++throws;
      proxy.reset();
      for (auto& v : verdicts) v = sdk::ProxyVerdict{};
    }
  }
  return throws;
}

void DecisionEngine::reset() noexcept {
  for (auto* proxy : raw_proxies_) proxy->reset();
  policy_->reset();
  previous_command_ = std::numeric_limits<double>::quiet_NaN();
  previous_stamp_ = std::numeric_limits<double>::quiet_NaN();
  hold_count_ = 0;
  passing_run_ = 0;
  has_command_ = false;
}

}  // namespace confgate::core
