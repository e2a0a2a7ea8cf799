#include "confgate/io/predictor_runner.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "confgate/core/gate_core.hpp"
#include "confgate/core/input_error.hpp"
#include "confgate/core/stamp.hpp"

namespace confgate::io {

using namespace confgate::core;

std::string predictor_class(const std::string& name) {
  if (name == "ann") return "confgate/AnnPredictor";
  if (name == "onnx") return "confgate/OnnxPredictor";
  if (name == "pinhole") return "confgate/PinholePredictor";
  if (name == "motion") return "confgate/MotionHeadingPredictor";
  if (name == "oriented") return "confgate/OrientedBoxPredictor";
  if (name == "fusion") return "confgate/FusionHeadingPredictor";
  return name;
}

PredictorFactory predictor_factory(PluginLoader& loader, const std::string& name, const std::string& model,
                                   const std::vector<std::string>& settings) {
  ParameterInputs params;
  if (!model.empty()) {
    // A FIFO or device would block the load (and the process with it) until someone writes.
    std::error_code ec;
    const auto status = std::filesystem::status(model, ec);
    if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
      throw std::invalid_argument("--model " + model + " is not a regular file (a FIFO, device or directory)");
    params["model"] = ParameterInput{model, "--model"};
  }
  for (const auto& s : settings) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--param expects key=value, got '" + s + "'");
    params[s.substr(0, eq)] = ParameterInput{s.substr(eq + 1), "--param " + s};
  }
  const std::string cls = predictor_class(name);
  PredictorFactory make = [&loader, cls, params, name] {
    try {
      return loader.create<sdk::HeadingPredictor>(cls, params);
    } catch (const PluginError& e) {
      throw std::runtime_error("predictor '" + name + "' (" + cls + "): " + e.what());
    }
  };
  (void)make();  // errors now, not at the first row
  return make;
}

PluginPtr<sdk::HeadingPredictor> load_predictor(PluginLoader& loader, const std::string& name, const std::string& model,
                                                const std::vector<std::string>& settings) {
  return predictor_factory(loader, name, model, settings)();
}

struct StreamPredictors::Stream {
  PluginPtr<sdk::HeadingPredictor> predictor;
  bool seen = false;
  std::int64_t last_stamp_ns = kNoStamp;
  double last_stamp = std::numeric_limits<double>::quiet_NaN();
};

StreamPredictors::StreamPredictors(PredictorFactory factory) : factory_(std::move(factory)) {}
StreamPredictors::~StreamPredictors() = default;
StreamPredictors::StreamPredictors(StreamPredictors&&) noexcept = default;
StreamPredictors& StreamPredictors::operator=(StreamPredictors&&) noexcept = default;
std::size_t StreamPredictors::streams() const noexcept { return streams_.size(); }

void StreamPredictors::predict_into(ReplayInput& input) {
  const std::size_t n = input.rows.size();
  while (streams_.size() < input.streams.size()) {
    streams_.push_back(std::make_unique<Stream>());
    streams_.back()->predictor = factory_();
  }
  // The rows each predictor sees: content the gate accepts (garbage must not
  // reach a track filter), in the file's order.
  std::vector<std::size_t> rows;
  rows.reserve(n);
  std::vector<sdk::PredictionContext> contexts;
  contexts.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Sample sample = sample_of_row(input, i);
    if (!check_sample_content(sample, SampleLimits{}, std::numeric_limits<double>::quiet_NaN()).ok()) continue;
    Stream& s = *streams_[input.stream_of_row[i]];
    sdk::PredictionContext c = prediction_context_of(sample);
    c.frame = input.rows[i].frame;
    c.stream = input.streams[input.stream_of_row[i]];
    if (s.seen) {
      StreamOrder previous;
      previous.last_stamp_ns = s.last_stamp_ns;
      previous.last_stamp = s.last_stamp;
      c.dt = seconds_between(previous, sample);
    }
    s.seen = true;
    s.last_stamp_ns = sample.stamp_ns;
    s.last_stamp = sample.stamp;
    rows.push_back(i);
    contexts.push_back(c);
  }
  std::vector<sdk::HeadingEstimate> estimates(contexts.size());
  for (std::size_t start = 0; start < rows.size();) {
    const std::uint32_t stream = input.stream_of_row[rows[start]];
    std::size_t end = start + 1;
    while (end < rows.size() && input.stream_of_row[rows[end]] == stream) ++end;
    try {
      streams_[stream]->predictor->predict_batch(std::span(contexts).subspan(start, end - start),
                                                 std::span(estimates).subspan(start, end - start));
    } catch (const std::exception& e) {
      throw InputError(input.file, input.line_of_row[rows[start]], "",
                       std::string("the predictor threw while predicting the rows: ") + e.what());
    }
    start = end;
  }
  input.no_heading.assign(n, 0);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::size_t i = rows[k];
    const sdk::HeadingEstimate& e = estimates[k];
    if (std::isnan(e.heading)) {
      input.no_heading[i] = 1;  // the predictor cannot know: the gate holds NO_HEADING
    } else if (!std::isfinite(e.heading) || std::isinf(e.sigma) || e.sigma < 0.0) {
      throw InputError(input.file, input.line_of_row[i], "",
                       "the predictor returned no finite heading (or a negative or infinite sigma) for this row");
    }
    input.rows[i].theta_hat = e.heading;
    input.rows[i].heading_sigma = e.sigma;
  }
  input.has_theta_hat = true;
}

}  // namespace confgate::io
