// Fuses the headings of several sources on the circle, weighting each by its
// own sigma (track_headings.hpp: fuse_on_circle): the track's motion, the
// oriented box and the paper's ANN (whose sigma is the configured ann_sigma,
// e.g. its validation MAE x 1.25). Sources that cannot know on a frame are
// left out; with none left the heading is unknown (NaN).
#include <array>
#include <optional>
#include <sstream>
#include <string>

#include "confgate/predictors/ann_model.hpp"
#include "confgate/predictors/track_headings.hpp"
#include "confgate/sdk/export.hpp"

namespace confgate::predictors {

class FusionHeadingPredictor final : public sdk::HeadingPredictor {
 public:
  void configure(const sdk::ParameterSet& p) override {
    std::string list = p.string("sources");
    for (char& c : list)
      if (c == ',') c = ' ';
    std::istringstream in(list);
    use_motion_ = use_oriented_ = use_ann_ = false;
    for (std::string s; in >> s;) {
      if (s == "motion") {
        use_motion_ = true;
      } else if (s == "oriented") {
        use_oriented_ = true;
      } else if (s == "ann") {
        use_ann_ = true;
      } else {
        throw sdk::ConfigError("sources: unknown source '" + s + "' (motion, oriented, ann)");
      }
    }
    if (!use_motion_ && !use_oriented_ && !use_ann_)
      throw sdk::ConfigError("sources is empty: name at least one of motion, oriented, ann");
    track_.configure(p, true);
    ann_sigma_ = p.number("ann_sigma");
    if (use_ann_) {
      const std::string& file = p.string("model");
      if (file.empty()) throw sdk::ConfigError("sources has ann: parameter 'model' names the model file");
      try {
        ann_.emplace(AnnModel::load(file));
      } catch (const std::exception& e) {
        throw sdk::ConfigError(e.what());
      }
    }
  }
  void reset() noexcept override { track_.reset(); }

  sdk::HeadingEstimate predict(const sdk::PredictionContext& frame) noexcept override {
    track_.update(frame);
    std::array<sdk::HeadingEstimate, 3> parts{};
    std::size_t n = 0;
    if (use_motion_) parts[n++] = track_.motion();
    if (use_oriented_) parts[n++] = track_.oriented(frame);
    if (use_ann_) {
      const double x[4] = {frame.box.cx, frame.box.cy, frame.box.area, frame.box.aspect_ratio};
      parts[n++] = {ann_->predict(x), ann_sigma_};
    }
    return fuse_on_circle(parts.data(), n);
  }

 private:
  TrackHeadings track_;
  std::optional<AnnModel> ann_;
  double ann_sigma_ = 10.0;
  bool use_motion_ = true, use_oriented_ = true, use_ann_ = false;
};

namespace {
const confgate_param_spec kParams[] = {
    {"sources", CONFGATE_PARAM_STRING, "motion,oriented", "",
     "What to fuse, comma-separated: motion (the track's velocity), oriented (the oriented box's axis), ann "
     "(the paper's four-feature ANN, needs model)",
     -kTrackInf, kTrackInf, CONFGATE_ROLE_PLAIN},
    {"model", CONFGATE_PARAM_STRING, "", "", "ANN model file (`confgate train`), for sources with ann", -kTrackInf,
     kTrackInf, CONFGATE_ROLE_PLAIN},
    {"ann_sigma", CONFGATE_PARAM_NUMBER, "10", "deg",
     "The ANN's sigma in the fusion (it gives none of its own): about its validation MAE x 1.25", 1e-9, 1e6,
     CONFGATE_ROLE_PLAIN},
    CONFGATE_GROUND_MAP_PARAMS,
    CONFGATE_GROUND_TRACK_PARAMS,
    CONFGATE_MIN_SPEED_PARAM,
    CONFGATE_ORIENTED_BOX_PARAMS,
};
}  // namespace

}  // namespace confgate::predictors

CONFGATE_EXPORT_PLUGIN(confgate::predictors::FusionHeadingPredictor, confgate::sdk::HeadingPredictor,
                       "confgate/FusionHeadingPredictor",
                       "Fuses motion, oriented-box and ANN headings on the circle, weighted by their sigmas.",
                       confgate::predictors::kParams)
