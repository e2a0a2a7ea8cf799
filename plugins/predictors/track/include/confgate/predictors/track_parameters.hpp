// The parameters every ground-track user declares alike (the motion and
// oriented-box predictors, the fusion predictor, the speed proxy), and how
// they become a GroundMap and GroundTrack::Settings.
#pragma once

#include <limits>

#include "confgate/predictors/ground_track.hpp"
#include "confgate/sdk/abi.hpp"

namespace confgate::predictors {

inline constexpr double kTrackInf = std::numeric_limits<double>::infinity();

#define CONFGATE_GROUND_MAP_PARAMS                                                                             \
  {"image_width",                                                                                              \
   CONFGATE_PARAM_NUMBER,                                                                                      \
   "1",                                                                                                        \
   "px",                                                                                                       \
   "Image width: cx is multiplied by it before the homography (1: work in normalised image units)",            \
   1e-9,                                                                                                       \
   1e9,                                                                                                        \
   CONFGATE_ROLE_PLAIN},                                                                                       \
      {"image_height",     CONFGATE_PARAM_NUMBER, "1", "px", "Image height (as image_width)", 1e-9, 1e9,       \
       CONFGATE_ROLE_PLAIN},                                                                                   \
  {                                                                                                            \
    "homography", CONFGATE_PARAM_STRING, "1 0 0 0 1 0 0 0 1", "",                                              \
        "Image [px] to ground, 9 numbers row-major; identity reads headings in image axes (x right, y down), " \
        "as for a camera looking straight down. Its units are the ground unit of the speeds below",            \
        -::confgate::predictors::kTrackInf, ::confgate::predictors::kTrackInf, CONFGATE_ROLE_PLAIN             \
  }

#define CONFGATE_GROUND_TRACK_PARAMS                                                                         \
  {"accel_std",                                                                                              \
   CONFGATE_PARAM_NUMBER,                                                                                    \
   "0.5",                                                                                                    \
   "unit/s^2",                                                                                               \
   "Track filter: white acceleration noise density (how hard the vehicle may speed up or turn)",             \
   1e-9,                                                                                                     \
   1e9,                                                                                                      \
   CONFGATE_ROLE_PLAIN},                                                                                     \
      {"measurement_std",                                                                                    \
       CONFGATE_PARAM_NUMBER,                                                                                \
       "0.05",                                                                                               \
       "unit",                                                                                               \
       "Track filter: noise of a measured box centre on the ground",                                         \
       1e-9,                                                                                                 \
       1e9,                                                                                                  \
       CONFGATE_ROLE_PLAIN},                                                                                 \
      {"initial_speed_std",                                                                                  \
       CONFGATE_PARAM_NUMBER,                                                                                \
       "5",                                                                                                  \
       "unit/s",                                                                                             \
       "Track filter: prior spread of a new track's velocity",                                               \
       1e-9,                                                                                                 \
       1e9,                                                                                                  \
       CONFGATE_ROLE_PLAIN},                                                                                 \
      {"nominal_dt",                                                                                         \
       CONFGATE_PARAM_NUMBER,                                                                                \
       "0.0333333",                                                                                          \
       "s",                                                                                                  \
       "Time between frames assumed when frames carry no stamps",                                            \
       1e-6,                                                                                                 \
       1e3,                                                                                                  \
       CONFGATE_ROLE_PLAIN},                                                                                 \
  {                                                                                                          \
    "max_gap", CONFGATE_PARAM_NUMBER, "1", "s", "A longer gap between frames restarts the track", 1e-6, 1e6, \
        CONFGATE_ROLE_PLAIN                                                                                  \
  }

inline GroundMap ground_map_of(const sdk::ParameterSet& p) {
  return GroundMap::parse(p.string("homography"), p.number("image_width"), p.number("image_height"));
}

inline GroundTrack::Settings track_settings_of(const sdk::ParameterSet& p) {
  GroundTrack::Settings s;
  s.accel_std = p.number("accel_std");
  s.measurement_std = p.number("measurement_std");
  s.initial_speed_std = p.number("initial_speed_std");
  s.nominal_dt = p.number("nominal_dt");
  s.max_gap = p.number("max_gap");
  return s;
}

}  // namespace confgate::predictors
