// Example proxy: a centroid jump. A box centre that moves more than
// max_jump (in normalised image units) between consecutive frames suggests a
// detector glitch or a switch to another object, so the heading predicted
// from it should not be executed.
#pragma once

#include <cmath>
#include <limits>

#include <confgate/sdk/reliability_proxy.hpp>

namespace example {

class CentroidJumpProxy final : public confgate::sdk::ReliabilityProxy {
 public:
  // Off the hot path: read the already validated parameters.
  void configure(const confgate::sdk::ParameterSet& parameters) override { max_jump_ = parameters.number("max_jump"); }

  void reset() noexcept override { has_previous_ = false; }

  // Hot path: no allocation, no exception.
  confgate::sdk::ProxyVerdict evaluate(const confgate::sdk::Observation& o) noexcept override {
    if (!has_previous_) {
      remember(o);
      return {std::numeric_limits<double>::quiet_NaN(), false, false};  // not ready on the first frame
    }
    const double jump = std::hypot(o.cx - previous_cx_, o.cy - previous_cy_);
    remember(o);
    return {jump, true, jump <= max_jump_};
  }

 private:
  void remember(const confgate::sdk::Observation& o) noexcept {
    previous_cx_ = o.cx;
    previous_cy_ = o.cy;
    has_previous_ = true;
  }
  double max_jump_ = 0.05;
  double previous_cx_ = 0.0;
  double previous_cy_ = 0.0;
  bool has_previous_ = false;
};

}  // namespace example
