// Baseline freeze-HOLD: u_t = u_{t-1} on HOLD, u_t = p_t on EXECUTE.
#include "confgate/sdk/export.hpp"
#include "confgate/sdk/hold_policy.hpp"

namespace confgate::policies {

class FreezeHold final : public sdk::HoldPolicy {
 public:
  void configure(const sdk::ParameterSet&) override {}
  // EXECUTE and the first frame issue p_t (the engine does it without a call).
  sdk::PolicyScope scope() const noexcept override { return sdk::PolicyScope::kHoldFramesOnly; }
  double issue(const sdk::PolicyContext& c) noexcept override {
    return sdk::issues_prediction(c) ? c.prediction : c.previous_command;
  }
};

}  // namespace confgate::policies

CONFGATE_EXPORT_PLUGIN(confgate::policies::FreezeHold, confgate::sdk::HoldPolicy, "confgate/FreezeHold",
                       "Repeats the previous command during HOLD.", confgate::sdk::no_parameters)
