// Detector-confidence proxy: a low score means the box itself is doubtful.
#include <cmath>

#include "confgate/sdk/export.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::proxies {

class ScoreProxy final : public sdk::ReliabilityProxy {
 public:
  void configure(const sdk::ParameterSet& parameters) override {
    min_score_ = parameters.number("min_score");
    unknown_score_ = parameters.number("unknown_score");
  }
  void reset() noexcept override {}
  void evaluate_batch(std::span<const sdk::Observation> in, std::span<sdk::ProxyVerdict> out) noexcept override {
    sdk::evaluate_each(*this, in, out);
  }

  sdk::ProxyVerdict evaluate(const sdk::Observation& observation) noexcept override {
    // A detector that reports no score (NaN) gets the configured stand-in, so
    // the verdict is always ready and its value finite.
    const double score = std::isfinite(observation.score) ? observation.score : unknown_score_;
    return {score, true, score >= min_score_};
  }

 private:
  double min_score_ = 0.5;
  double unknown_score_ = 0.0;
};

namespace {
const confgate_param_spec kParams[] = {
    {"min_score", CONFGATE_PARAM_NUMBER, "0.5", "",
     "Minimum detector confidence for a frame to pass (pass iff score >= min_score).", 0.0, 1.0,
     CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_ABOVE},
    {"unknown_score", CONFGATE_PARAM_NUMBER, "0", "",
     "Score assumed when the detector reports none (NaN or infinite): 0 fails such frames (the safe "
     "default), 1 passes them (for data without scores).",
     0.0, 1.0, CONFGATE_ROLE_PLAIN},
};
}  // namespace

}  // namespace confgate::proxies

CONFGATE_EXPORT_PLUGIN(confgate::proxies::ScoreProxy, confgate::sdk::ReliabilityProxy, "confgate/ScoreProxy",
                       "Confidence proxy: passes iff the detector's score is >= min_score.", confgate::proxies::kParams)
