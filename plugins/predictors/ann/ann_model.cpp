#include "confgate/predictors/ann_model.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "ann_batch_kernel.hpp"
#include "confgate/sdk/angles.hpp"

namespace confgate::predictors {
namespace {

constexpr const char* kKind = "confgate_heading_ann";
constexpr int kFormatVersion = 1;

void extract(const cv::Ptr<cv::ml::ANN_MLP>& ann, std::vector<int>& layers, std::vector<std::vector<double>>& weights,
             double* in_scale, double* in_shift, double& out_scale, double& out_shift) {
  const cv::Mat sizes = ann->getLayerSizes();
  layers.assign(sizes.begin<int>(), sizes.end<int>());
  const int n = static_cast<int>(layers.size());
  const cv::Mat input = ann->getWeights(0);
  for (int j = 0; j < 4; ++j) {
    in_scale[j] = input.at<double>(0, 2 * j);
    in_shift[j] = input.at<double>(0, 2 * j + 1);
  }
  weights.clear();
  for (int l = 1; l < n; ++l) {
    const cv::Mat w = ann->getWeights(l);
    weights.emplace_back(w.begin<double>(), w.end<double>());
  }
  const cv::Mat output = ann->getWeights(n);
  out_scale = output.at<double>(0, 0);
  out_shift = output.at<double>(0, 1);
}

}  // namespace

AnnModel AnnModel::train(const std::vector<double>& features, const std::vector<double>& headings,
                         const AnnTrainingOptions& options) {
  const std::size_t n = headings.size();
  if (n < 10 || features.size() != 4 * n)
    throw std::invalid_argument("training needs at least 10 frames with ground truth, got " + std::to_string(n));
  // Circular mean of the targets: the network regresses the offset from it.
  double s = 0.0, c = 0.0;
  for (double h : headings) {
    s += std::sin(h * M_PI / 180.0);
    c += std::cos(h * M_PI / 180.0);
  }
  AnnModel model;
  model.centre_deg_ = std::atan2(s, c) * 180.0 / M_PI;
  // cv::ml::TrainData takes float samples; the network itself computes in double.
  cv::Mat x(static_cast<int>(n), 4, CV_32F), y(static_cast<int>(n), 1, CV_32F);
  for (std::size_t i = 0; i < n; ++i) {
    for (int j = 0; j < 4; ++j) x.at<float>(static_cast<int>(i), j) = static_cast<float>(features[4 * i + j]);
    y.at<float>(static_cast<int>(i), 0) = static_cast<float>(sdk::wrap_deg(headings[i] - model.centre_deg_));
  }
  std::vector<int> layers{4};
  layers.insert(layers.end(), options.hidden_layers.begin(), options.hidden_layers.end());
  layers.push_back(1);
  cv::theRNG().state = options.seed;
  auto ann = cv::ml::ANN_MLP::create();
  ann->setLayerSizes(layers);
  model.alpha_ = 1.0;
  model.beta_ = 1.0;
  ann->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, model.alpha_, model.beta_);
  ann->setTrainMethod(cv::ml::ANN_MLP::RPROP, 0.1, FLT_EPSILON);
  ann->setTermCriteria({cv::TermCriteria::COUNT + cv::TermCriteria::EPS, options.max_iterations, options.epsilon});
  if (!ann->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y)))
    throw std::invalid_argument("cv::ml::ANN_MLP did not train (degenerate data?)");
  extract(ann, model.layers_, model.weights_, model.in_scale_, model.in_shift_, model.out_scale_, model.out_shift_);
  model.size_scratch();
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "ann"
     << "{";
  ann->write(fs);
  fs << "}";
  model.opencv_node_ = fs.releaseAndGetString();
  return model;
}

void AnnModel::save(const std::filesystem::path& file, const std::function<void(cv::FileStorage&)>& extra) const {
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw std::runtime_error("cannot write model file " + file.string());
  fs << "kind" << kKind << "format_version" << kFormatVersion;
  fs << "features"
     << "["
     << "cx"
     << "cy"
     << "area"
     << "aspect_ratio"
     << "]";
  fs << "centre_deg" << centre_deg_ << "activation_alpha" << alpha_ << "activation_beta" << beta_;
  cv::FileStorage in(opencv_node_, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  auto ann = cv::ml::ANN_MLP::create();
  ann->read(in["ann"]);
  fs << "ann"
     << "{";
  ann->write(fs);
  fs << "}";
  if (extra) extra(fs);
}

AnnModel AnnModel::load(const std::filesystem::path& file) {
  const std::string name = file.string();
  cv::FileStorage fs;
  try {
    if (!fs.open(name, cv::FileStorage::READ)) throw std::runtime_error("cannot open");
  } catch (const std::exception&) {
    throw std::runtime_error("cannot read model file " + name + " (missing, or not an OpenCV YAML/XML file)");
  }
  if (static_cast<std::string>(fs["kind"]) != kKind)
    throw std::runtime_error("model file " + name + " is not a confgate ANN model (kind is '" +
                             static_cast<std::string>(fs["kind"]) + "', expected '" + kKind +
                             "'); train one with `confgate train`");
  if (static_cast<int>(fs["format_version"]) != kFormatVersion)
    throw std::runtime_error("model file " + name + " has format_version " +
                             std::to_string(static_cast<int>(fs["format_version"])) + ", this build reads " +
                             std::to_string(kFormatVersion));
  AnnModel model;
  model.centre_deg_ = static_cast<double>(fs["centre_deg"]);
  model.alpha_ = static_cast<double>(fs["activation_alpha"]);
  model.beta_ = static_cast<double>(fs["activation_beta"]);
  auto ann = cv::ml::ANN_MLP::create();
  try {
    ann->read(fs["ann"]);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("model file " + name + ": the 'ann' network is unreadable: " + e.err);
  }
  if (ann->getLayerSizes().empty())
    throw std::runtime_error("model file " + name + " has no trained network under 'ann'");
  extract(ann, model.layers_, model.weights_, model.in_scale_, model.in_shift_, model.out_scale_, model.out_shift_);
  if (model.layers_.front() != 4 || model.layers_.back() != 1)
    throw std::runtime_error("model file " + name + " has " + std::to_string(model.layers_.front()) + " inputs and " +
                             std::to_string(model.layers_.back()) +
                             " outputs; a heading model takes 4 features and returns 1 heading");
  for (std::size_t l = 1; l < model.layers_.size(); ++l)
    if (model.weights_[l - 1].size() != static_cast<std::size_t>((model.layers_[l - 1] + 1) * model.layers_[l]))
      throw std::runtime_error("model file " + name + ": weights of layer " + std::to_string(l) +
                               " do not match the layer sizes");
  model.size_scratch();
  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  out << "ann"
      << "{";
  ann->write(out);
  out << "}";
  model.opencv_node_ = out.releaseAndGetString();
  return model;
}

void AnnModel::size_scratch() {
  const int widest = *std::max_element(layers_.begin(), layers_.end());
  scratch_a_.assign(static_cast<std::size_t>(widest), 0.0);
  scratch_b_.assign(static_cast<std::size_t>(widest), 0.0);
  batch_a_.assign(kBatch * static_cast<std::size_t>(widest), 0.0);
  batch_b_.assign(kBatch * static_cast<std::size_t>(widest), 0.0);
  batch_fa_.assign(kBatch * static_cast<std::size_t>(widest), 0.0f);
  batch_fb_.assign(kBatch * static_cast<std::size_t>(widest), 0.0f);
  weights_f_.clear();
  for (const auto& w : weights_) weights_f_.emplace_back(w.begin(), w.end());
}

void AnnModel::predict_batch(const double* features, std::size_t n, double* out, bool single_precision) const noexcept {
  if (single_precision) {
    for (std::size_t start = 0; start < n; start += kBatch) {
      const std::size_t rows = std::min(kBatch, n - start);
      float* in = batch_fa_.data();
      float* next = batch_fb_.data();
      for (std::size_t r = 0; r < rows; ++r)
        for (int j = 0; j < 4; ++j)
          in[r * 4 + j] = static_cast<float>(features[(start + r) * 4 + j] * in_scale_[j] + in_shift_[j]);
      for (std::size_t l = 1; l < layers_.size(); ++l) {
        detail::dense_layer_f(in, rows, static_cast<std::size_t>(layers_[l - 1]), weights_f_[l - 1].data(),
                              static_cast<std::size_t>(layers_[l]), static_cast<float>(alpha_),
                              static_cast<float>(beta_), next);
        std::swap(in, next);
      }
      for (std::size_t r = 0; r < rows; ++r)
        out[start + r] = sdk::wrap_deg(static_cast<double>(in[r]) * out_scale_ + out_shift_ + centre_deg_);
    }
    return;
  }
  for (std::size_t start = 0; start < n; start += kBatch) {
    const std::size_t rows = std::min(kBatch, n - start);
    double* in = batch_a_.data();
    double* next = batch_b_.data();
    for (std::size_t r = 0; r < rows; ++r)
      for (int j = 0; j < 4; ++j) in[r * 4 + j] = features[(start + r) * 4 + j] * in_scale_[j] + in_shift_[j];
    for (std::size_t l = 1; l < layers_.size(); ++l) {
      detail::dense_layer(in, rows, static_cast<std::size_t>(layers_[l - 1]), weights_[l - 1].data(),
                          static_cast<std::size_t>(layers_[l]), alpha_, beta_, next);
      std::swap(in, next);
    }
    for (std::size_t r = 0; r < rows; ++r)
      out[start + r] = sdk::wrap_deg(in[r] * out_scale_ + out_shift_ + centre_deg_);
  }
}

double AnnModel::predict(const double features[4]) const noexcept {
  double* in = scratch_a_.data();
  double* out = scratch_b_.data();
  for (int j = 0; j < 4; ++j) in[j] = features[j] * in_scale_[j] + in_shift_[j];
  for (std::size_t l = 1; l < layers_.size(); ++l) {
    const int n_in = layers_[l - 1], n_out = layers_[l];
    const double* w = weights_[l - 1].data();
    for (int k = 0; k < n_out; ++k) {
      double sum = w[n_in * n_out + k];  // bias row
      for (int i = 0; i < n_in; ++i) sum += in[i] * w[i * n_out + k];
      const double e = std::exp(-alpha_ * sum);
      out[k] = std::isinf(e) ? -beta_ : beta_ * (1.0 - e) / (1.0 + e);
    }
    std::swap(in, out);
  }
  return sdk::wrap_deg(in[0] * out_scale_ + out_shift_ + centre_deg_);
}

double AnnModel::predict_with_opencv(const double features[4]) const {
  cv::FileStorage in(opencv_node_, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  auto ann = cv::ml::ANN_MLP::create();
  ann->read(in["ann"]);
  cv::Mat x(1, 4, CV_64F), y;
  for (int j = 0; j < 4; ++j) x.at<double>(0, j) = features[j];
  ann->predict(x, y);
  return sdk::wrap_deg(y.at<double>(0, 0) + centre_deg_);
}

}  // namespace confgate::predictors
