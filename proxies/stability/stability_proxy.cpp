// Stability proxy: short-window spread of the predicted heading.
//
// sigma_t = population std of { wrap(p_{t-j} - p_t) : j = 0..k-1 }, for t >= k.
// Measuring deviations from the newest prediction makes the statistic
// continuous across the +-180 seam; for predictions that do not straddle it,
// it equals the plain rolling std (shift invariance).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/export.hpp"
#include "confgate/sdk/reliability_proxy.hpp"
#include "window_spread.hpp"

namespace confgate::proxies {

class StabilityProxy final : public sdk::ReliabilityProxy {
 public:
  void configure(const sdk::ParameterSet& parameters) override {
    window_ = static_cast<std::size_t>(parameters.integer("window"));
    tau_sigma_ = parameters.number("tau_sigma");
    history_.assign(window_, 0.0);  // the allocations, off the hot path
    by_block_ = window_ <= kMaxBlockWindow && WindowSpread::vectorised();
    if (by_block_) {
      spread_.configure(window_);
      before_.assign(window_ - 1, 0.0);
    }
    reset();
  }

  void reset() noexcept override {
    seen_ = 0;
    next_ = 0;
  }

  // Frame by frame until the window is full, then blocks through
  // WindowSpread (the same verdicts, four frames per instruction).
  void evaluate_batch(std::span<const sdk::Observation> in, std::span<sdk::ProxyVerdict> out) noexcept override {
    if (!by_block_) return sdk::evaluate_each(*this, in, out);
    std::size_t f = 0;
    for (; f < in.size() && seen_ + 1 < window_; ++f) out[f] = StabilityProxy::evaluate(in[f]);
    while (f < in.size()) {
      const std::size_t count = std::min(WindowSpread::kBlock, in.size() - f);
      const auto block_in = in.subspan(f, count);
      const auto block_out = out.subspan(f, count);
      if (!spread_block(block_in, block_out)) sdk::evaluate_each(*this, block_in, block_out);
      f += count;
    }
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
  // Beyond this the per-frame work is long anyway, and few frames share a phase.
  static constexpr std::size_t kMaxBlockWindow = 64;

  // The window is full (seen_ >= window_ - 1 before the block). False, with
  // nothing changed, when a prediction in the block or the window before it
  // lies outside [-180, 180) (or is NaN): evaluate() wraps those itself.
  bool spread_block(std::span<const sdk::Observation> in, std::span<sdk::ProxyVerdict> out) noexcept {
    const std::size_t k = window_, count = in.size();
    for (std::size_t age = k - 1; age >= 1; --age)  // the k-1 predictions before the block, oldest first
      before_[k - 1 - age] = history_[next_ >= age ? next_ - age : next_ + k - age];
    if (!spread_.load(before_.data(), in.data(), count)) return false;
    spread_.spread(next_, tau_sigma_, out.data());
    // The ring as evaluate() would have left it.
    for (std::size_t f = count > k ? count - k : 0; f < count; ++f) history_[(next_ + f) % k] = in[f].theta_hat;
    next_ = (next_ + count) % k;
    seen_ = k;
    return true;
  }

  std::size_t window_ = 2;
  double tau_sigma_ = 0.0;
  std::vector<double> history_;
  std::size_t seen_ = 0;
  std::size_t next_ = 0;
  bool by_block_ = false;  // evaluate_batch() goes through spread_
  WindowSpread spread_;
  std::vector<double> before_;  // the k-1 predictions before a block, oldest first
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
