// Slew-rate-limited command: on every frame the command moves towards its
// target by at most max_rate_deg_s * dt (dt from the stamps). The target is
// the prediction on EXECUTE; while holding, the previous command (freeze)
// or the bounded blend towards the prediction (blend).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/hold_policy.hpp"

namespace confgate::policies {

class RateLimitHold final : public sdk::HoldPolicy {
 public:
  void configure(const sdk::ParameterSet& p) override {
    max_rate_ = p.number("max_rate_deg_s");
    const std::string& hold = p.string("hold");
    if (hold != "freeze" && hold != "blend") throw sdk::ConfigError("hold must be freeze or blend, got '" + hold + "'");
    blend_ = hold == "blend";
    alpha_ = p.number("alpha");
    rho_ = p.number("rho");
    max_hold_ = static_cast<std::uint32_t>(p.integer("max_hold"));
    nominal_dt_ = p.number("nominal_dt_s");
  }

  double issue(const sdk::PolicyContext& c) noexcept override {
    if (!c.has_previous) return c.prediction;  // nothing to limit against: u_1 = p_1
    const double u = c.previous_command;
    double target = c.prediction;
    if (c.action != sdk::Action::kExecute) {
      const double b = c.hold_count <= max_hold_ ? alpha_ : rho_;
      target = blend_ ? sdk::wrap_deg(u + b * sdk::wrap_deg(c.prediction - u)) : u;
    }
    // A missing or non-increasing stamp falls back to the nominal frame time.
    const double dt = c.dt > 0.0 && std::isfinite(c.dt) ? c.dt : nominal_dt_;
    const double limit = max_rate_ * dt;
    return sdk::wrap_deg(u + std::clamp(sdk::wrap_deg(target - u), -limit, limit));
  }

 private:
  double max_rate_ = 90.0, alpha_ = 0.1, rho_ = 0.3, nominal_dt_ = 1.0 / 30.0;
  std::uint32_t max_hold_ = 15;
  bool blend_ = false;
};

}  // namespace confgate::policies
