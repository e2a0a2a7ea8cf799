// Running median of the last `window` predictions, the outlier-robust
// smoothing baseline: u_t = p_t + median_i wrap(p_i - p_t) over the window
// (offsets from the newest prediction, so the median is taken on the circle
// without a seam at +-180). On every frame (on_hold: filter, the gate's
// verdict ignored) or on EXECUTE frames only, freezing while the gate holds.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <string>

#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/hold_policy.hpp"

namespace confgate::policies {

class MedianHold final : public sdk::HoldPolicy {
 public:
  static constexpr std::size_t kMaxWindow = 101;

  void configure(const sdk::ParameterSet& p) override {
    window_ = static_cast<std::size_t>(p.integer("window"));
    const std::string& on_hold = p.string("on_hold");
    if (on_hold != "filter" && on_hold != "freeze")
      throw sdk::ConfigError("on_hold must be filter or freeze, got '" + on_hold + "'");
    freeze_on_hold_ = on_hold == "freeze";
  }

  void reset() noexcept override { count_ = next_ = 0; }

  double issue(const sdk::PolicyContext& c) noexcept override {
    if (freeze_on_hold_ && c.has_previous && c.action != sdk::Action::kExecute) return c.previous_command;
    history_[next_] = c.prediction;
    next_ = (next_ + 1) % window_;
    count_ = std::min(count_ + 1, window_);
    // Offsets from the newest prediction; an even count averages the middle two.
    for (std::size_t i = 0; i < count_; ++i) offsets_[i] = sdk::wrap_deg(history_[i] - c.prediction);
    const auto mid = offsets_.begin() + static_cast<std::ptrdiff_t>(count_ / 2);
    std::nth_element(offsets_.begin(), mid, offsets_.begin() + static_cast<std::ptrdiff_t>(count_));
    double median = *mid;
    if (count_ % 2 == 0) median = 0.5 * (median + *std::max_element(offsets_.begin(), mid));
    return sdk::wrap_deg(c.prediction + median);
  }

 private:
  std::array<double, kMaxWindow> history_{}, offsets_{};
  std::size_t window_ = 5, count_ = 0, next_ = 0;
  bool freeze_on_hold_ = false;
};

}  // namespace confgate::policies
