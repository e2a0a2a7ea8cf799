// The library's one entry point: both example classes and their parameters.
#include <limits>

#include <confgate/sdk/export.hpp>

#include "centroid_jump_proxy.hpp"
#include "slew_limit_hold.hpp"

namespace example {
namespace {
const confgate_param_spec kJumpParams[] = {
    // Declared as the proxy's threshold: `confgate eval` can calibrate it.
    {"max_jump", CONFGATE_PARAM_NUMBER, "0.05", "image widths",
     "Largest centroid displacement between consecutive frames that still passes.", 0.0,
     std::numeric_limits<double>::infinity(), CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_BELOW},
};
const confgate_param_spec kSlewParams[] = {
    {"max_rate_deg_s", CONFGATE_PARAM_NUMBER, "60", "deg/s", "Fastest the command may turn.", 1e-6,
     std::numeric_limits<double>::infinity(), CONFGATE_ROLE_PLAIN},
};
}  // namespace
}  // namespace example

CONFGATE_EXPORT_PLUGINS(
    CONFGATE_PLUGIN_CLASS(example::CentroidJumpProxy, confgate::sdk::ReliabilityProxy, "example/CentroidJumpProxy",
                          "Fails frames whose centroid jumped more than max_jump since the previous frame.",
                          example::kJumpParams),
    CONFGATE_PLUGIN_CLASS(example::SlewLimitHold, confgate::sdk::HoldPolicy, "example/SlewLimitHold",
                          "Turns the command at most max_rate_deg_s towards the prediction (EXECUTE) or the "
                          "previous command (HOLD).",
                          example::kSlewParams))
