// ONNX regressor through OpenCV DNN. The network runtime allocates
// internally on every forward pass; predict_batch() amortises that over many
// frames, which is how replay and evaluation call it.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include <opencv2/dnn.hpp>

#include "bounded_load.hpp"
#include "confgate/sdk/export.hpp"
#include "confgate/sdk/heading_predictor.hpp"
#include "heading_output.hpp"

namespace confgate::predictors {
namespace {
// The network's input row: [cx, cy, area, aspect_ratio] in float.
void pack(float* x, const sdk::BoxFeatures& f) noexcept {
  x[0] = static_cast<float>(f.cx);
  x[1] = static_cast<float>(f.cy);
  x[2] = static_cast<float>(f.area);
  x[3] = static_cast<float>(f.aspect_ratio);
}

}  // namespace

class OnnxPredictor final : public sdk::HeadingPredictor {
  // An output the network did not produce as a heading: a fault (the gate
  // holds PLUGIN_FAULT), not "cannot know" (NaN).
  static constexpr double kFault = std::numeric_limits<double>::infinity();

 public:
  void configure(const sdk::ParameterSet& p) override {
    const std::string& file = p.string("model");
    if (file.empty()) throw sdk::ConfigError("parameter 'model' is empty: name an .onnx file");
    const auto limits = dnn_load::limits_from(p.number("max_load_memory_mb"), p.number("load_timeout_s"));
    const std::string refused = dnn_load::probe_onnx_model(file, limits, [](cv::dnn::Net& net) {
      net.setInput(cv::Mat(1, 4, CV_32F, cv::Scalar(0.5f)));
      (void)net.forward();
    });
    if (!refused.empty()) throw sdk::ConfigError("cannot read ONNX model " + file + ": " + refused);
    try {
      net_ = cv::dnn::readNetFromONNX(file);
    } catch (const cv::Exception& e) {
      throw sdk::ConfigError("cannot read ONNX model " + file + ": " + e.err);
    }
    if (net_.empty()) throw sdk::ConfigError("ONNX model " + file + " is empty");
    net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    // Probe the shape contract now, so a wrong model fails at configure time.
    cv::Mat probe(1, 4, CV_32F, cv::Scalar(0.5f));
    cv::Mat out;
    try {
      net_.setInput(probe);
      out = net_.forward();
    } catch (const cv::Exception& e) {
      throw sdk::ConfigError("ONNX model " + file +
                             " does not accept a 1x4 input [cx, cy, area, aspect_ratio]: " + e.err);
    }
    if (!is_heading_column(out, 1))
      throw sdk::ConfigError("ONNX model " + file + " returns " + std::to_string(out.total()) + " values of type " +
                             cv::typeToString(out.type()) +
                             " for one frame; expected exactly 1 float (the heading in degrees)");
    // Batched only if batches of 2 and 3 come back as 2 and 3 headings; a
    // fixed batch of 1 (or an output that ignores the batch) goes frame by frame.
    batched_ = true;
    for (const int rows : {2, 3}) {
      cv::Mat probe_rows(rows, 4, CV_32F, cv::Scalar(0.5f));
      try {
        net_.setInput(probe_rows);
        batched_ = batched_ && is_heading_column(net_.forward(), static_cast<std::size_t>(rows));
      } catch (const cv::Exception&) {
        batched_ = false;
      }
    }
    input_.create(1, 4, CV_32F);
  }

  sdk::HeadingEstimate predict(const sdk::PredictionContext& frame) noexcept override {
    sdk::HeadingEstimate estimate;  // sigma: the network gives none
    try {
      pack(input_.ptr<float>(), frame.box);
      net_.setInput(input_);
      if (!copy_headings(net_.forward(), 1, &estimate.heading)) estimate.heading = kFault;
    } catch (...) {
      estimate.heading = kFault;
    }
    return estimate;
  }

  void predict_batch(std::span<const sdk::PredictionContext> in,
                     std::span<sdk::HeadingEstimate> out) noexcept override {
    for (auto& e : out) e = {};
    if (!batched_) {
      for (std::size_t i = 0; i < in.size(); ++i) out[i] = OnnxPredictor::predict(in[i]);
      return;
    }
    static_assert(offsetof(sdk::HeadingEstimate, heading) == 0 && sizeof(sdk::HeadingEstimate) == 2 * sizeof(double));
    constexpr std::size_t kChunk = 4096;
    try {
      for (std::size_t s = 0; s < in.size(); s += kChunk) {
        const std::size_t n = std::min(kChunk, in.size() - s);
        batch_.create(static_cast<int>(n), 4, CV_32F);
        for (std::size_t i = 0; i < n; ++i) pack(batch_.ptr<float>(static_cast<int>(i)), in[s + i].box);
        net_.setInput(batch_);
        // Short or oddly shaped: never read, and a fault for every row of the chunk.
        if (!copy_headings(net_.forward(), n, &out[s].heading, 2))
          for (std::size_t i = 0; i < n; ++i) out[s + i].heading = kFault;
      }
    } catch (...) {
      for (auto& e : out) e.heading = kFault;
    }
  }

 private:
  cv::dnn::Net net_;
  cv::Mat input_, batch_;
  bool batched_ = false;
};

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
const confgate_param_spec kParams[] = {
    {"model", CONFGATE_PARAM_STRING, "", "", "ONNX file: input [N, 4] float features, output [N, 1] heading in degrees",
     -kInf, kInf, CONFGATE_ROLE_PLAIN},
    {"max_load_memory_mb", CONFGATE_PARAM_NUMBER, "1024", "MiB",
     "Memory the model's load and first forward pass may add; a model that needs more is refused", 16, 1048576,
     CONFGATE_ROLE_PLAIN},
    {"load_timeout_s", CONFGATE_PARAM_NUMBER, "60", "s", "Time the model's load and first forward pass may take", 0.1,
     86400, CONFGATE_ROLE_PLAIN},
};
}  // namespace

}  // namespace confgate::predictors

CONFGATE_EXPORT_PLUGIN(confgate::predictors::OnnxPredictor, confgate::sdk::HeadingPredictor, "confgate/OnnxPredictor",
                       "ONNX regressor (4 inputs, 1 output) through OpenCV DNN.", confgate::predictors::kParams)
