#include <cstddef>
#include <limits>
#include <optional>

#include "confgate/predictors/ann_model.hpp"
#include "confgate/sdk/export.hpp"
#include "confgate/sdk/heading_predictor.hpp"

namespace confgate::predictors {

class AnnPredictor final : public sdk::HeadingPredictor {
  static constexpr double kNoSigma = std::numeric_limits<double>::quiet_NaN();

 public:
  void configure(const sdk::ParameterSet& p) override {
    const std::string& file = p.string("model");
    if (file.empty()) throw sdk::ConfigError("parameter 'model' is empty: name a model file made by `confgate train`");
    const std::string& precision = p.string("precision");
    if (precision != "single" && precision != "double")
      throw sdk::ConfigError("precision must be 'single' or 'double', got '" + precision + "'");
    single_ = precision == "single";
    try {
      model_.emplace(AnnModel::load(file));
    } catch (const std::exception& e) {
      throw sdk::ConfigError(e.what());
    }
  }
  sdk::HeadingEstimate predict(const sdk::PredictionContext& frame) noexcept override {
    const auto& f = frame.box;
    const double x[4] = {f.cx, f.cy, f.area, f.aspect_ratio};
    return {model_->predict(x), kNoSigma};
  }
  void predict_batch(std::span<const sdk::PredictionContext> in,
                     std::span<sdk::HeadingEstimate> out) noexcept override {
    // Each context starts with its four features in the model's input order.
    static_assert(offsetof(sdk::PredictionContext, box) == 0 && sizeof(sdk::BoxFeatures) == 4 * sizeof(double));
    static_assert(sizeof(sdk::PredictionContext) % sizeof(double) == 0);
    static_assert(offsetof(sdk::HeadingEstimate, heading) == 0 && sizeof(sdk::HeadingEstimate) == 2 * sizeof(double));
    if (in.empty()) return;
    for (auto& e : out) e.sigma = kNoSigma;
    model_->predict_batch_strided(&in.data()->box.cx, sizeof(sdk::PredictionContext) / sizeof(double), in.size(),
                                  &out.data()->heading, 2, single_);
  }

 private:
  std::optional<AnnModel> model_;
  bool single_ = true;
};

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
const confgate_param_spec kParams[] = {
    {"model", CONFGATE_PARAM_STRING, "", "", "Model file written by `confgate train` (OpenCV FileStorage YAML)", -kInf,
     kInf, CONFGATE_ROLE_PLAIN},
    {"precision", CONFGATE_PARAM_STRING, "single", "",
     "Arithmetic of batch prediction: single (float32, twice as fast, within ~1e-4 deg of double) or double; "
     "frame-by-frame prediction is always double",
     -kInf, kInf, CONFGATE_ROLE_PLAIN},
};
}  // namespace

}  // namespace confgate::predictors

CONFGATE_EXPORT_PLUGIN(confgate::predictors::AnnPredictor, confgate::sdk::HeadingPredictor, "confgate/AnnPredictor",
                       "Feed-forward ANN heading predictor (cv::ml::ANN_MLP weights).", confgate::predictors::kParams)
