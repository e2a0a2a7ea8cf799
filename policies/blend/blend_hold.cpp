// Bounded-blend HOLD: u_t = wrap(u_{t-1} + b * wrap(p_t - u_{t-1})) on HOLD,
// b = alpha while h_t <= max_hold, rho afterwards; u_t = p_t on EXECUTE.
#include <cstdint>

#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/export.hpp"
#include "confgate/sdk/hold_policy.hpp"

namespace confgate::policies {

class BoundedBlendHold final : public sdk::HoldPolicy {
 public:
  void configure(const sdk::ParameterSet& parameters) override {
    alpha_ = parameters.number("alpha");
    rho_ = parameters.number("rho");
    max_hold_ = static_cast<std::uint32_t>(parameters.integer("max_hold"));
  }

  // EXECUTE and the first frame issue p_t (the engine does it without a call).
  sdk::PolicyScope scope() const noexcept override { return sdk::PolicyScope::kHoldFramesOnly; }
  double issue(const sdk::PolicyContext& c) noexcept override {
    if (sdk::issues_prediction(c)) return c.prediction;
    const double b = c.hold_count <= max_hold_ ? alpha_ : rho_;
    return sdk::wrap_deg(c.previous_command + b * sdk::wrap_deg(c.prediction - c.previous_command));
  }

 private:
  double alpha_ = 0.1;
  double rho_ = 0.3;
  std::uint32_t max_hold_ = 15;
};

namespace {
const confgate_param_spec kParams[] = {
    {"alpha", CONFGATE_PARAM_NUMBER, "0.1", "",
     "Blend factor for short holds (h <= max_hold): the command moves this fraction of the way to "
     "the prediction each held frame. Small, because a held prediction failed a reliability check.",
     0.0, 1.0, CONFGATE_ROLE_PLAIN},
    {"rho", CONFGATE_PARAM_NUMBER, "0.3", "",
     "Recovery blend factor once h > max_hold: larger than alpha so a long hold cannot leave the "
     "command stale.",
     0.0, 1.0, CONFGATE_ROLE_PLAIN},
    {"max_hold", CONFGATE_PARAM_INTEGER, "15", "frames",
     "Held frames blended with alpha before switching to rho (15 frames = 0.5 s at 30 Hz).", 0.0, 4294967295.0,
     CONFGATE_ROLE_PLAIN},
};
}  // namespace

}  // namespace confgate::policies

CONFGATE_EXPORT_PLUGIN(confgate::policies::BoundedBlendHold, confgate::sdk::HoldPolicy, "confgate/BoundedBlendHold",
                       "Blends towards the prediction during HOLD: alpha for short holds, rho after max_hold.",
                       confgate::policies::kParams)
