// Example plugin: a centroid-jump proxy. A box centre that moves more than
// max_jump (in normalised image units) between consecutive frames suggests a
// detector glitch or a switch to another object, so the heading predicted
// from it should not be executed.
#include <cmath>
#include <limits>

#include <confgate/sdk/export.hpp>
#include <confgate/sdk/reliability_proxy.hpp>

namespace example {

class CentroidJumpProxy final : public confgate::sdk::ReliabilityProxy {
 public:
  // Off the hot path: read the already validated parameters.
  void configure(const confgate::sdk::ParameterSet& parameters) override {
    max_jump_ = parameters.number("max_jump");
  }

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

namespace {
const confgate_param_spec kParams[] = {
    {"max_jump", CONFGATE_PARAM_NUMBER, "0.05", "image widths",
     "Largest centroid displacement between consecutive frames that still passes.", 0.0,
     std::numeric_limits<double>::infinity()},
};
}  // namespace

}  // namespace example

CONFGATE_EXPORT_PLUGIN(example::CentroidJumpProxy, confgate::sdk::ReliabilityProxy, "example/CentroidJumpProxy",
                       "Fails frames whose centroid jumped more than max_jump since the previous frame.",
                       example::kParams)
