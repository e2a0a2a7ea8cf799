// Loading a heading predictor by short or class name and running it over a
// table, one predictor per stream (predictors keep per-stream state).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "confgate/core/loader.hpp"
#include "confgate/io/replay_input.hpp"
#include "confgate/sdk/heading_predictor.hpp"

namespace confgate::io {

/// "ann", "onnx", "pinhole", "motion", "oriented", "fusion" -> their
/// confgate/ class; anything else is taken as a class name.
std::string predictor_class(const std::string& name);

/// Makes a configured predictor; each call a new instance (a stream's).
using PredictorFactory = std::function<core::PluginPtr<sdk::HeadingPredictor>()>;

/// `model` (may be empty) becomes the "model" parameter; `settings` are
/// "key=value" strings. One instance is made at once, so a bad class,
/// parameter or model fails here with std::runtime_error naming it.
PredictorFactory predictor_factory(core::PluginLoader& loader, const std::string& name, const std::string& model,
                                   const std::vector<std::string>& settings);

/// One instance (predictor_factory(...)()).
core::PluginPtr<sdk::HeadingPredictor> load_predictor(core::PluginLoader& loader, const std::string& name,
                                                      const std::string& model,
                                                      const std::vector<std::string>& settings);

/// A predictor per stream of a replay, made on the stream's first row and
/// kept across chunks, with the time of the stream's last predicted row
/// (for PredictionContext::dt).
class StreamPredictors {
 public:
  explicit StreamPredictors(PredictorFactory factory);
  ~StreamPredictors();
  StreamPredictors(StreamPredictors&&) noexcept;
  StreamPredictors& operator=(StreamPredictors&&) noexcept;

  /// Fills theta_hat and heading_sigma of every row the gate would not
  /// reject for its content, stream by stream in order (rows of one stream
  /// go to its predictor in batches). A row whose heading the predictor
  /// cannot know (NaN) is marked in input.no_heading; a fault (an infinite
  /// heading, a throw) is an InputError naming the row's line.
  void predict_into(ReplayInput& input);
  std::size_t streams() const noexcept;

 private:
  struct Stream;
  PredictorFactory factory_;
  std::vector<std::unique_ptr<Stream>> streams_;
};

}  // namespace confgate::io
