#include "confgate/runtime/decision_engine.hpp"

#include <cmath>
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
  all_proxies_mask_ = proxies_.size() == kMaxProxies ? ~0u : (1u << proxies_.size()) - 1u;
}

void DecisionEngine::reset() noexcept {
  for (auto* proxy : raw_proxies_) proxy->reset();
  policy_->reset();
  previous_command_ = 0.0;
  hold_count_ = 0;
  has_command_ = false;
}

}  // namespace confgate::runtime
