// One library, three command-shaping policies (CONFGATE_EXPORT_PLUGINS).
#include <limits>

#include "confgate/sdk/export.hpp"
#include "low_pass_hold.hpp"
#include "median_hold.hpp"
#include "rate_limit_hold.hpp"

namespace confgate::policies {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
const confgate_param_spec kRateLimitParams[] = {
    {"max_rate_deg_s", CONFGATE_PARAM_NUMBER, "90", "deg/s",
     "Largest change of the command per second, on EXECUTE and HOLD frames alike.", 1e-6, kInf, CONFGATE_ROLE_PLAIN},
    {"hold", CONFGATE_PARAM_STRING, "freeze", "",
     "Target while the gate holds: freeze (the previous command) or blend (bounded blend towards the "
     "prediction with alpha, rho, max_hold).",
     0.0, 0.0, CONFGATE_ROLE_PLAIN},
    {"alpha", CONFGATE_PARAM_NUMBER, "0.1", "", "hold: blend factor for holds of up to max_hold frames.", 0.0, 1.0,
     CONFGATE_ROLE_PLAIN},
    {"rho", CONFGATE_PARAM_NUMBER, "0.3", "", "hold: blend factor for longer holds.", 0.0, 1.0, CONFGATE_ROLE_PLAIN},
    {"max_hold", CONFGATE_PARAM_INTEGER, "15", "frames", "hold: held frames blended with alpha.", 0.0, 4294967295.0,
     CONFGATE_ROLE_PLAIN},
    {"nominal_dt_s", CONFGATE_PARAM_NUMBER, "0.0333333", "s",
     "Frame interval used when a frame has no stamp or no earlier stamped frame (30 Hz).", 1e-6, 10.0,
     CONFGATE_ROLE_PLAIN},
};
const confgate_param_spec kLowPassParams[] = {
    {"time_constant_s", CONFGATE_PARAM_NUMBER, "0.2", "s",
     "Time constant tau of the filter: beta = 1 - exp(-dt / tau) per frame (0: no filtering).", 0.0, 3600.0,
     CONFGATE_ROLE_PLAIN},
    {"on_hold", CONFGATE_PARAM_STRING, "filter", "",
     "filter: the same filter on every frame, whatever the gate says (the plain low-pass baseline); "
     "freeze: repeat the previous command while the gate holds.",
     0.0, 0.0, CONFGATE_ROLE_PLAIN},
    {"nominal_dt_s", CONFGATE_PARAM_NUMBER, "0.0333333", "s",
     "Frame interval used when a frame has no stamp or no earlier stamped frame (30 Hz).", 1e-6, 10.0,
     CONFGATE_ROLE_PLAIN},
};
const confgate_param_spec kMedianParams[] = {
    {"window", CONFGATE_PARAM_INTEGER, "5", "frames", "Predictions the median is taken over (the last ones).", 1.0,
     static_cast<double>(MedianHold::kMaxWindow), CONFGATE_ROLE_PLAIN},
    {"on_hold", CONFGATE_PARAM_STRING, "filter", "",
     "filter: the median on every frame, whatever the gate says (the plain median baseline); "
     "freeze: repeat the previous command while the gate holds.",
     0.0, 0.0, CONFGATE_ROLE_PLAIN},
};
}  // namespace
}  // namespace confgate::policies

CONFGATE_EXPORT_PLUGINS(
    CONFGATE_PLUGIN_CLASS(confgate::policies::RateLimitHold, confgate::sdk::HoldPolicy, "confgate/RateLimitHold",
                          "Limits the command's rate of change (deg/s from stamps) on every frame; freeze or blend "
                          "target while holding.",
                          confgate::policies::kRateLimitParams),
    CONFGATE_PLUGIN_CLASS(confgate::policies::LowPassHold, confgate::sdk::HoldPolicy, "confgate/LowPassHold",
                          "Exponential low-pass of the prediction with a time constant, on every frame or "
                          "freezing during HOLD.",
                          confgate::policies::kLowPassParams),
    CONFGATE_PLUGIN_CLASS(confgate::policies::MedianHold, confgate::sdk::HoldPolicy, "confgate/MedianHold",
                          "Running median of the last `window` predictions (on the circle), on every frame or "
                          "freezing during HOLD.",
                          confgate::policies::kMedianParams))
