// Example policy (SDK v2): the command turns at most max_rate_deg_s, on
// EXECUTE and HOLD frames alike, towards the prediction when the gate
// executes and towards the previous command (freeze) when it holds. The
// context gives dt from the stamps, so the limit is a rate, not a per-frame step.
#pragma once

#include <algorithm>
#include <cmath>

#include <confgate/sdk/angles.hpp>
#include <confgate/sdk/hold_policy.hpp>

namespace example {

class SlewLimitHold final : public confgate::sdk::HoldPolicy {
 public:
  void configure(const confgate::sdk::ParameterSet& parameters) override {
    max_rate_ = parameters.number("max_rate_deg_s");
  }

  // Hot path: no allocation, no exception.
  double issue(const confgate::sdk::PolicyContext& c) noexcept override {
    if (!c.has_previous) return c.prediction;  // the stream's first command
    const double target = c.action == confgate::sdk::Action::kExecute ? c.prediction : c.previous_command;
    const double dt = std::isfinite(c.dt) && c.dt > 0.0 ? c.dt : 1.0 / 30.0;  // no stamps: assume 30 Hz
    const double limit = max_rate_ * dt;
    return confgate::sdk::wrap_deg(c.previous_command +
                                   std::clamp(confgate::sdk::wrap_deg(target - c.previous_command), -limit, limit));
  }

 private:
  double max_rate_ = 60.0;
};

}  // namespace example
