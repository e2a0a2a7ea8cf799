// Baseline freeze-HOLD: u_t = u_{t-1}.
#include "confgate/sdk/export.hpp"
#include "confgate/sdk/hold_policy.hpp"

namespace confgate::policies {

class FreezeHold final : public sdk::HoldPolicy {
 public:
  void configure(const sdk::ParameterSet&) override {}
  double hold(double previous_command, double, std::uint32_t) noexcept override { return previous_command; }
};

}  // namespace confgate::policies

CONFGATE_EXPORT_PLUGIN(confgate::policies::FreezeHold, confgate::sdk::HoldPolicy, "confgate/FreezeHold",
                       "Repeats the previous command during HOLD.", confgate::sdk::no_parameters)
