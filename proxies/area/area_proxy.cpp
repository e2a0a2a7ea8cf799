// Visibility proxy: a small box means weak visual evidence.
#include <limits>

#include "confgate/sdk/export.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::proxies {

class AreaProxy final : public sdk::ReliabilityProxy {
 public:
  void configure(const sdk::ParameterSet& parameters) override { tau_area_ = parameters.number("tau_area"); }
  void reset() noexcept override {}
  void evaluate_batch(std::span<const sdk::Observation> in, std::span<sdk::ProxyVerdict> out) noexcept override {
    sdk::evaluate_each(*this, in, out);
  }

  sdk::ProxyVerdict evaluate(const sdk::Observation& observation) noexcept override {
    // Written as a negated "less than" would let NaN pass; this form fails it.
    return {observation.area, true, observation.area >= tau_area_};
  }

 private:
  double tau_area_ = 0.0;
};

namespace {
const confgate_param_spec kParams[] = {
    {"tau_area", CONFGATE_PARAM_NUMBER, "0.025583", "fraction of image area",
     "Minimum normalised box area (box area / image area) for a frame to pass; the paper's "
     "calibrated value is the default.",
     0.0, 1.0, CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_ABOVE},
};
}  // namespace

}  // namespace confgate::proxies

CONFGATE_EXPORT_PLUGIN(confgate::proxies::AreaProxy, confgate::sdk::ReliabilityProxy, "confgate/AreaProxy",
                       "Visibility proxy: passes iff area >= tau_area.", confgate::proxies::kParams)
