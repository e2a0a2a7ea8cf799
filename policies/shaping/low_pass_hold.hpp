// First-order low-pass command, the smoothing baseline for bounded blend:
//   u_t = u_{t-1} + beta * wrap(p_t - u_{t-1}),  beta = 1 - exp(-dt / tau)
// on every frame (on_hold: filter, the gate's verdict ignored) or on EXECUTE
// frames only, freezing while the gate holds (on_hold: freeze).
#pragma once

#include <cmath>
#include <string>

#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/hold_policy.hpp"

namespace confgate::policies {

class LowPassHold final : public sdk::HoldPolicy {
 public:
  void configure(const sdk::ParameterSet& p) override {
    tau_ = p.number("time_constant_s");
    const std::string& on_hold = p.string("on_hold");
    if (on_hold != "filter" && on_hold != "freeze")
      throw sdk::ConfigError("on_hold must be filter or freeze, got '" + on_hold + "'");
    freeze_on_hold_ = on_hold == "freeze";
    nominal_dt_ = p.number("nominal_dt_s");
    nominal_beta_ = beta(nominal_dt_);
  }

  double issue(const sdk::PolicyContext& c) noexcept override {
    if (!c.has_previous) return c.prediction;
    const double u = c.previous_command;
    if (freeze_on_hold_ && c.action != sdk::Action::kExecute) return u;
    const double b = c.dt > 0.0 && std::isfinite(c.dt) ? beta(c.dt) : nominal_beta_;
    return sdk::wrap_deg(u + b * sdk::wrap_deg(c.prediction - u));
  }

 private:
  double beta(double dt) const noexcept { return tau_ > 0.0 ? -std::expm1(-dt / tau_) : 1.0; }
  double tau_ = 0.2, nominal_dt_ = 1.0 / 30.0, nominal_beta_ = 0.0;
  bool freeze_on_hold_ = false;
};

}  // namespace confgate::policies
