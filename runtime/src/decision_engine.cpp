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
  all_proxies_mask_ = proxies_.size() == kMaxProxies ? ~0u : (1u << proxies_.size()) - 1u;
}

void DecisionEngine::reset() noexcept {
  for (auto* proxy : raw_proxies_) proxy->reset();
  policy_->reset();
  previous_command_ = 0.0;
  hold_count_ = 0;
  has_command_ = false;
}

Decision DecisionEngine::step(const sdk::Observation& observation) noexcept {
  Decision decision;
  const double prediction = observation.theta_hat;
  if (!std::isfinite(prediction)) {
    // Nothing trustworthy to judge or blend towards: hold the last command.
    decision.failed_mask = all_proxies_mask_;
    hold_count_ += 1;
    decision.hold_count = hold_count_;
    decision.command = previous_command_;
    for (auto& v : verdicts_) v = sdk::ProxyVerdict{};
    return decision;
  }

  std::uint32_t failed = 0;
  const std::size_t n = raw_proxies_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const sdk::ProxyVerdict verdict = raw_proxies_[i]->evaluate(observation);
    verdicts_[i] = verdict;
    failed |= static_cast<std::uint32_t>(!(verdict.ready && verdict.pass)) << i;
  }
  decision.failed_mask = failed;

  double command;
  if (failed == 0) {
    decision.action = Action::kExecute;
    hold_count_ = 0;
    command = sdk::wrap_deg(prediction);
  } else {
    decision.action = Action::kHold;
    hold_count_ += 1;
    if (!has_command_) {
      command = sdk::wrap_deg(prediction);  // u_1 = p_1: there is no earlier command to hold
    } else {
      command = sdk::wrap_deg(policy_->hold(previous_command_, prediction, hold_count_));
      if (!std::isfinite(command)) command = previous_command_;  // a misbehaving policy never yields NaN
    }
  }
  decision.hold_count = hold_count_;
  decision.command = command;
  previous_command_ = command;
  has_command_ = true;
  return decision;
}

}  // namespace confgate::runtime
