// Stability proxy: short-window spread of the predicted heading.
//
// sigma_t = population std of { wrap(p_{t-j} - p_t) : j = 0..k-1 }, for t >= k.
// Measuring deviations from the newest prediction makes the statistic
// continuous across the +-180 seam; for predictions that do not straddle it,
// it equals the plain rolling std (shift invariance).
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/export.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::proxies {

class StabilityProxy final : public sdk::ReliabilityProxy {
 public:
  void configure(const sdk::ParameterSet& parameters) override {
    window_ = static_cast<std::size_t>(parameters.integer("window"));
    tau_sigma_ = parameters.number("tau_sigma");
    history_.assign(window_, 0.0);  // the only allocation, off the hot path
    reset();
  }

  void reset() noexcept override {
    seen_ = 0;
    next_ = 0;
  }

  void evaluate_batch(std::span<const sdk::Observation> in, std::span<sdk::ProxyVerdict> out) noexcept override {
    sdk::evaluate_each(*this, in, out);
  }

  sdk::ProxyVerdict evaluate(const sdk::Observation& observation) noexcept override {
    const double newest = observation.theta_hat;
    history_[next_] = newest;
    next_ = (next_ + 1 == window_) ? 0 : next_ + 1;
    if (seen_ < window_) ++seen_;
    if (seen_ < window_) return {std::numeric_limits<double>::quiet_NaN(), false, false};

    // One pass over the k deviations d_j from the newest prediction. Because
    // d_0 = 0, every |d_j| is bounded by a small multiple of sigma * sqrt(k)
    // whenever sigma is small, so E[d^2] - E[d]^2 cannot cancel
    // catastrophically (this is the shifted-data variance algorithm).
    double sum = 0.0, squares = 0.0;
    for (std::size_t i = 0; i < window_; ++i) {
      const double d = sdk::wrap_deg(history_[i] - newest);
      sum += d;
      squares += d * d;
    }
    const double k = static_cast<double>(window_);
    const double mean = sum / k;
    const double variance = squares / k - mean * mean;
    // Rounding can make a zero variance slightly negative; a NaN (from a
    // non-finite input) must stay NaN so that it fails, never read as 0.
    const double sigma = std::sqrt(variance < 0.0 ? 0.0 : variance);
    return {sigma, true, sigma <= tau_sigma_};
  }

 private:
  std::size_t window_ = 2;
  double tau_sigma_ = 0.0;
  std::vector<double> history_;
  std::size_t seen_ = 0;
  std::size_t next_ = 0;
};

namespace {
const confgate_param_spec kParams[] = {
    {"window", CONFGATE_PARAM_INTEGER, "5", "frames",
     "Number k of most recent predictions in the rolling std (k >= 2); the first k-1 frames of a "
     "stream are not ready and fail. 5 frames is 1/6 s at 30 Hz.",
     2.0, 100000.0, CONFGATE_ROLE_PLAIN},
    {"tau_sigma", CONFGATE_PARAM_NUMBER, "0.256323", "deg",
     "Maximum rolling population std of the predicted heading for a frame to pass; the paper's "
     "calibrated value is the default.",
     0.0, std::numeric_limits<double>::infinity(), CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_BELOW},
};
}  // namespace

}  // namespace confgate::proxies

CONFGATE_EXPORT_PLUGIN(confgate::proxies::StabilityProxy, confgate::sdk::ReliabilityProxy, "confgate/StabilityProxy",
                       "Stability proxy: passes iff the rolling std of the last k predictions is <= tau_sigma.",
                       confgate::proxies::kParams)
