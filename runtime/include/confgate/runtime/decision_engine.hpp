// The paper's decision layer for one stream: proxies -> EXECUTE/HOLD ->
// issued command. step() is the hot path: no exception, no allocation.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "confgate/runtime/loader.hpp"
#include "confgate/sdk/hold_policy.hpp"
#include "confgate/sdk/observation.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::runtime {

enum class Action : std::uint8_t { kExecute, kHold };

inline const char* action_name(Action action) noexcept { return action == Action::kExecute ? "EXECUTE" : "HOLD"; }

struct Decision {
  Action action = Action::kHold;
  std::uint32_t hold_count = 0;   // consecutive HOLD frames including this one; 0 on EXECUTE
  double command = 0.0;           // issued heading u_t [deg], in [-180, 180)
  std::uint32_t failed_mask = 0;  // bit i set when proxy i failed (or was not ready)
};

struct ProxySlot {
  std::string id;          // the config's name for this proxy, e.g. "stability"
  std::string class_name;  // plugin class, e.g. "confgate/StabilityProxy"
  PluginPtr<sdk::ReliabilityProxy> proxy;
};

class DecisionEngine {
 public:
  static constexpr std::size_t kMaxProxies = 32;  // failed_mask width

  /// Throws std::invalid_argument for more than kMaxProxies proxies or no policy.
  DecisionEngine(std::vector<ProxySlot> proxies, PluginPtr<sdk::HoldPolicy> policy, std::string policy_class);

  /// Gate: EXECUTE iff every proxy passes (no proxy: always execute). Every
  /// proxy sees every frame, so windowed proxies stay current during HOLD.
  /// u_1 = p_1; afterwards EXECUTE issues p_t and HOLD asks the policy.
  /// A non-finite prediction is held without consulting proxies or policy.
  Decision step(const sdk::Observation& observation) noexcept;

  /// Verdicts of the last step(), one per proxy in configuration order.
  std::span<const sdk::ProxyVerdict> verdicts() const noexcept { return verdicts_; }
  std::size_t proxy_count() const noexcept { return proxies_.size(); }
  const ProxySlot& proxy(std::size_t i) const noexcept { return proxies_[i]; }
  const std::string& policy_class() const noexcept { return policy_class_; }

  /// Start a new stream: history of proxies, policy and command forgotten.
  void reset() noexcept;

 private:
  std::vector<ProxySlot> proxies_;
  std::vector<sdk::ReliabilityProxy*> raw_proxies_;  // hot-path view of proxies_
  PluginPtr<sdk::HoldPolicy> policy_;
  std::string policy_class_;
  std::vector<sdk::ProxyVerdict> verdicts_;
  double previous_command_ = 0.0;
  std::uint32_t hold_count_ = 0;
  bool has_command_ = false;
  std::uint32_t all_proxies_mask_ = 0;
};

}  // namespace confgate::runtime
