// ONNX regressor through OpenCV DNN. The network runtime allocates
// internally on every forward pass; predict_batch() amortises that over many
// frames, which is how replay and evaluation call it.
#include <cmath>
#include <limits>
#include <string>

#include <opencv2/dnn.hpp>

#include "confgate/sdk/export.hpp"
#include "confgate/sdk/heading_predictor.hpp"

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
 public:
  void configure(const sdk::ParameterSet& p) override {
    const std::string& file = p.string("model");
    if (file.empty()) throw sdk::ConfigError("parameter 'model' is empty: name an .onnx file");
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
    if (out.total() != 1)
      throw sdk::ConfigError("ONNX model " + file + " returns " + std::to_string(out.total()) +
                             " values for one frame; expected exactly 1 (the heading in degrees)");
    cv::Mat probe2(2, 4, CV_32F, cv::Scalar(0.5f));
    try {
      net_.setInput(probe2);
      batched_ = net_.forward().total() == 2;
    } catch (const cv::Exception&) {
      batched_ = false;  // fixed batch of 1: predict frame by frame
    }
    input_.create(1, 4, CV_32F);
  }

  double predict(const sdk::BoxFeatures& f) noexcept override {
    try {
      pack(input_.ptr<float>(), f);
      net_.setInput(input_);
      const cv::Mat y = net_.forward();
      return static_cast<double>(y.ptr<float>()[0]);
    } catch (...) {
      return std::numeric_limits<double>::quiet_NaN();
    }
  }

  void predict_batch(std::span<const sdk::BoxFeatures> in, std::span<double> out) noexcept override {
    if (!batched_) {
      for (std::size_t i = 0; i < in.size(); ++i) out[i] = OnnxPredictor::predict(in[i]);
      return;
    }
    constexpr std::size_t kChunk = 4096;
    try {
      for (std::size_t s = 0; s < in.size(); s += kChunk) {
        const std::size_t n = std::min(kChunk, in.size() - s);
        batch_.create(static_cast<int>(n), 4, CV_32F);
        for (std::size_t i = 0; i < n; ++i) pack(batch_.ptr<float>(static_cast<int>(i)), in[s + i]);
        net_.setInput(batch_);
        const cv::Mat y = net_.forward();
        const float* v = y.ptr<float>();
        for (std::size_t i = 0; i < n; ++i) out[s + i] = static_cast<double>(v[i]);
      }
    } catch (...) {
      for (std::size_t i = 0; i < in.size(); ++i) out[i] = std::numeric_limits<double>::quiet_NaN();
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
};
}  // namespace

}  // namespace confgate::predictors

CONFGATE_EXPORT_PLUGIN(confgate::predictors::OnnxPredictor, confgate::sdk::HeadingPredictor, "confgate/OnnxPredictor",
                       "ONNX regressor (4 inputs, 1 output) through OpenCV DNN.", confgate::predictors::kParams)
