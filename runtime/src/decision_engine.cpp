#include "confgate/runtime/decision_engine.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "confgate/sdk/angles.hpp"

namespace confgate::runtime {

DecisionEngine::DecisionEngine(std::vector<ProxySlot> proxies, PluginPtr<sdk::HoldPolicy> policy,
                               std::string policy_class)
    : proxies_(std::move(proxies)), policy_(std::move(policy)), policy_class_(std::move(policy_class)) {
  if (proxies_.size() > kMaxProxies)
    throw std::invalid_argument("a gate takes at most " + std::to_string(kMaxProxies) + " proxies, got " +
                                std::to_string(proxies_.size()));
  if (!policy_) throw std::invalid_argument("a gate needs a hold policy");
  for (auto& slot : proxies_) {
    if (!slot.proxy) throw std::invalid_argument("proxy '" + slot.id + "' has no instance");
    raw_proxies_.push_back(slot.proxy.get());
  }
  verdicts_.resize(proxies_.size());
  chunk_verdicts_.resize(proxies_.size() * kChunk);
}

const char* plugin_fault_name(PluginFault fault) noexcept {
  switch (fault) {
    case PluginFault::kNone: return "none";
    case PluginFault::kProxyThrew: return "proxy threw";
    case PluginFault::kProxyNonFinite: return "proxy returned a non-finite value";
    case PluginFault::kPolicyThrew: return "hold policy threw";
    case PluginFault::kPolicyNonFinite: return "hold policy returned a non-finite heading";
    case PluginFault::kPredictorFailed: return "predictor threw or returned no usable heading";
  }
  return "?";
}

std::string DecisionEngine::last_fault() const {
  switch (faults_.last) {
    case PluginFault::kNone:
    case PluginFault::kPredictorFailed: return "";
    case PluginFault::kProxyThrew:
    case PluginFault::kProxyNonFinite:
      return "proxy '" + proxies_[faults_.last_proxy].id + "' (" + proxies_[faults_.last_proxy].class_name + ") " +
             (faults_.last == PluginFault::kProxyThrew ? "threw: the frame failed it and it was reset"
                                                       : "returned a non-finite value: the frame failed it");
    case PluginFault::kPolicyThrew:
    case PluginFault::kPolicyNonFinite:
      return "hold policy " + policy_class_ +
             (faults_.last == PluginFault::kPolicyThrew ? " threw" : " returned a non-finite heading") +
             ": the previous command was repeated";
  }
  return "";
}

void DecisionEngine::isolate_throw(std::size_t i) noexcept {
  note_proxy_fault(i, PluginFault::kProxyThrew);
  raw_proxies_[i]->reset();  // its state may be half updated: start its history again
}

void DecisionEngine::reset() noexcept {
  for (auto* proxy : raw_proxies_) proxy->reset();
  policy_->reset();
  previous_command_ = std::numeric_limits<double>::quiet_NaN();
  hold_count_ = 0;
  has_command_ = false;
}

}  // namespace confgate::runtime
