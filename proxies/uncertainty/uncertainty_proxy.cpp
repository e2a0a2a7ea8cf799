// The predictor's own confidence: passes when the standard deviation it
// gives for its heading is at or below max_sigma. A predictor that gives no
// sigma (NaN) leaves the proxy not ready, so the gate holds.
#include <cmath>
#include <limits>

#include "confgate/sdk/export.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::proxies {

class UncertaintyProxy final : public sdk::ReliabilityProxy {
 public:
  void configure(const sdk::ParameterSet& parameters) override { max_sigma_ = parameters.number("max_sigma"); }
  void reset() noexcept override {}
  void evaluate_batch(std::span<const sdk::Observation> in, std::span<sdk::ProxyVerdict> out) noexcept override {
    sdk::evaluate_each(*this, in, out);
  }
  sdk::ProxyVerdict evaluate(const sdk::Observation& observation) noexcept override {
    const double sigma = observation.heading_sigma;
    if (!std::isfinite(sigma)) return {};  // no sigma: cannot judge
    return {sigma, true, sigma <= max_sigma_};
  }

 private:
  double max_sigma_ = 5.0;
};

namespace {
const confgate_param_spec kParams[] = {
    {"max_sigma", CONFGATE_PARAM_NUMBER, "5", "deg",
     "Largest standard deviation of the predicted heading (the predictor's own) that passes", 0.0,
     std::numeric_limits<double>::infinity(), CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_BELOW},
};
}  // namespace

}  // namespace confgate::proxies

CONFGATE_EXPORT_PLUGIN(confgate::proxies::UncertaintyProxy, confgate::sdk::ReliabilityProxy,
                       "confgate/UncertaintyProxy",
                       "Confidence proxy: passes iff the predictor's sigma for the heading is <= max_sigma.",
                       confgate::proxies::kParams)
