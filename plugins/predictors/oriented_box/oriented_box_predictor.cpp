// Heading from the oriented box: its long axis gives the heading up to 180
// degrees. Which end is the front is taken from the track's motion (the
// direction nearer the filtered velocity) when the vehicle moves at
// min_speed or more, else from continuity with the last heading; until
// either has happened the heading is unknown (NaN). sigma = angle_std *
// e / (e - 1) for elongation e (long / short side): the axis of a nearly
// square box is nearly arbitrary.
#include "confgate/predictors/track_headings.hpp"
#include "confgate/sdk/export.hpp"

namespace confgate::predictors {

class OrientedBoxPredictor final : public sdk::HeadingPredictor {
 public:
  void configure(const sdk::ParameterSet& p) override { track_.configure(p, true); }
  void reset() noexcept override { track_.reset(); }
  sdk::HeadingEstimate predict(const sdk::PredictionContext& frame) noexcept override {
    track_.update(frame);
    return track_.oriented(frame);
  }

 private:
  TrackHeadings track_;
};

namespace {
const confgate_param_spec kParams[] = {CONFGATE_GROUND_MAP_PARAMS, CONFGATE_GROUND_TRACK_PARAMS,
                                       CONFGATE_MIN_SPEED_PARAM, CONFGATE_ORIENTED_BOX_PARAMS};
}  // namespace

}  // namespace confgate::predictors

CONFGATE_EXPORT_PLUGIN(confgate::predictors::OrientedBoxPredictor, confgate::sdk::HeadingPredictor,
                       "confgate/OrientedBoxPredictor",
                       "Heading from the oriented box's long axis, front and back told apart by the track's motion.",
                       confgate::predictors::kParams)
