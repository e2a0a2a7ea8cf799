// Heading from the track's motion: the box centre, mapped to the ground, is
// tracked by a constant-velocity Kalman filter (ground_track.hpp); the
// heading is the filtered velocity's direction, its sigma the first-order
// spread of that direction. A vehicle slower than min_speed gets no heading
// (NaN: the gate holds NO_HEADING) rather than the direction of noise.
#include "confgate/predictors/track_headings.hpp"
#include "confgate/sdk/export.hpp"

namespace confgate::predictors {

class MotionHeadingPredictor final : public sdk::HeadingPredictor {
 public:
  void configure(const sdk::ParameterSet& p) override { track_.configure(p, false); }
  void reset() noexcept override { track_.reset(); }
  sdk::HeadingEstimate predict(const sdk::PredictionContext& frame) noexcept override {
    if (!track_.update(frame)) return {};  // beyond the horizon: no heading
    return track_.motion();
  }

 private:
  TrackHeadings track_;
};

namespace {
const confgate_param_spec kParams[] = {CONFGATE_GROUND_MAP_PARAMS, CONFGATE_GROUND_TRACK_PARAMS,
                                       CONFGATE_MIN_SPEED_PARAM};
}  // namespace

}  // namespace confgate::predictors

CONFGATE_EXPORT_PLUGIN(confgate::predictors::MotionHeadingPredictor, confgate::sdk::HeadingPredictor,
                       "confgate/MotionHeadingPredictor",
                       "Heading from the box centre's motion (constant-velocity Kalman filter on the ground).",
                       confgate::predictors::kParams)
