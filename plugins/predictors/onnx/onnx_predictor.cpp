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

// The output a batch of n rows must come back as: n float headings, one per
// row ([n], [n, 1] or [n, 1, 1, ...]), in one block. Anything else (a model
// that lies about its batch, another type) is never read.
bool is_heading_column(const cv::Mat& y, std::size_t n) noexcept {
  if (y.empty() || y.depth() != CV_32F || y.channels() != 1 || !y.isContinuous() || y.total() != n) return false;
  if (y.dims < 1 || static_cast<std::size_t>(y.size[0]) != n) return n == 1 && y.total() == 1;
  return true;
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

  double predict(const sdk::BoxFeatures& f) noexcept override {
    try {
      pack(input_.ptr<float>(), f);
      net_.setInput(input_);
      const cv::Mat y = net_.forward();
      if (!is_heading_column(y, 1)) return std::numeric_limits<double>::quiet_NaN();  // a fault, held by the gate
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
        if (!is_heading_column(y, n)) {  // short or oddly shaped: no row of this chunk is read from it
          for (std::size_t i = 0; i < n; ++i) out[s + i] = std::numeric_limits<double>::quiet_NaN();
          continue;
        }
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
