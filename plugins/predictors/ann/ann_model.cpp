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

const char* describe(AnnStopReason reason) noexcept {
  switch (reason) {
    case AnnStopReason::kSinglePass:
      return "one RPROP run on every row ended (the iteration limit, or an iteration improved the error by less than "
             "epsilon)";
    case AnnStopReason::kValidationPlateau:
      return "the held-out heading error stopped improving";
    case AnnStopReason::kIterationLimit:
      return "the iteration limit was reached while the held-out error still improved (raise --iterations)";
  }
  return "unknown";
}

namespace {

// Mean absolute heading error of the network on rows x against headings.
double heading_mae_deg(const cv::Ptr<cv::ml::ANN_MLP>& ann, const cv::Mat& x, const std::vector<double>& headings,
                       double centre_deg) {
  cv::Mat out;
  ann->predict(x, out);
  double sum = 0.0;
  for (int i = 0; i < x.rows; ++i)
    sum += sdk::angular_error_deg(headings[static_cast<std::size_t>(i)], centre_deg + out.at<float>(i, 0));
  return sum / x.rows;
}

std::string serialise(const cv::Ptr<cv::ml::ANN_MLP>& ann) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "ann"
     << "{";
  ann->write(fs);
  fs << "}";
  return fs.releaseAndGetString();
}

cv::Ptr<cv::ml::ANN_MLP> deserialise(const std::string& text) {
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  auto ann = cv::ml::ANN_MLP::create();
  ann->read(fs["ann"]);
  return ann;
}

// RPROP restarts its step sizes at every train() call; a continued round
// starts them small, so the first steps do not throw a fitted net off.
constexpr double kFirstStep = 0.1;
constexpr double kContinuedStep = 1e-3;

}  // namespace

AnnModel AnnModel::train(const std::vector<double>& features, const std::vector<double>& headings,
                         const AnnTrainingOptions& options, AnnTrainingResult* result) {
  const std::size_t n = headings.size();
  if (n < 10 || features.size() != 4 * n)
    throw std::invalid_argument("training needs at least 10 frames with ground truth, got " + std::to_string(n));
  const bool early_stopping = options.validation_fraction > 0.0;
  if (!(options.validation_fraction >= 0.0 && options.validation_fraction <= 0.5))
    throw std::invalid_argument("the validation fraction must be in [0, 0.5], got " +
                                std::to_string(options.validation_fraction));
  if (options.max_iterations < 1) throw std::invalid_argument("the iteration limit must be at least 1");
  if (early_stopping && (options.round_iterations < 1 || options.patience < 1))
    throw std::invalid_argument("early stopping needs rounds of at least 1 iteration and a patience of at least 1");
  // Circular mean of the targets: the network regresses the offset from it.
  double s = 0.0, c = 0.0;
  for (double h : headings) {
    s += std::sin(h * M_PI / 180.0);
    c += std::cos(h * M_PI / 180.0);
  }
  AnnModel model;
  model.centre_deg_ = std::atan2(s, c) * 180.0 / M_PI;
  // Held-out rows: every k-th block of consecutive rows.
  std::vector<bool> held_out(n, false);
  if (early_stopping) {
    const std::size_t block = std::clamp<std::size_t>(n / 100, 1, 200);
    const auto period = static_cast<std::size_t>(std::max(2.0, std::round(1.0 / options.validation_fraction)));
    for (std::size_t i = 0; i < n; ++i) held_out[i] = (i / block) % period == period / 2;
  }
  const auto validation_rows = static_cast<std::size_t>(std::count(held_out.begin(), held_out.end(), true));
  if (early_stopping && (validation_rows == 0 || n - validation_rows < 10))
    throw std::invalid_argument("too few frames (" + std::to_string(n) +
                                ") to hold some out for early stopping; train with validation fraction 0");
  // cv::ml::TrainData takes float samples; the network itself computes in double.
  const int fitted = static_cast<int>(n - validation_rows);
  cv::Mat x(fitted, 4, CV_32F), y(fitted, 1, CV_32F), xv(static_cast<int>(validation_rows), 4, CV_32F);
  std::vector<double> fitted_headings, validation_headings;
  fitted_headings.reserve(static_cast<std::size_t>(fitted));
  validation_headings.reserve(validation_rows);
  for (std::size_t i = 0, a = 0, b = 0; i < n; ++i) {
    cv::Mat& dest = held_out[i] ? xv : x;
    const int row = static_cast<int>(held_out[i] ? b++ : a++);
    for (int j = 0; j < 4; ++j) dest.at<float>(row, j) = static_cast<float>(features[4 * i + j]);
    if (held_out[i]) {
      validation_headings.push_back(headings[i]);
    } else {
      y.at<float>(row, 0) = static_cast<float>(sdk::wrap_deg(headings[i] - model.centre_deg_));
      fitted_headings.push_back(headings[i]);
    }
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
  ann->setTrainMethod(cv::ml::ANN_MLP::RPROP, kFirstStep, FLT_EPSILON);
  const auto data = cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y);
  AnnTrainingResult outcome;
  outcome.validation_rows = validation_rows;
  if (!early_stopping) {
    ann->setTermCriteria({cv::TermCriteria::COUNT + cv::TermCriteria::EPS, options.max_iterations, options.epsilon});
    if (!ann->train(data)) throw std::invalid_argument("cv::ml::ANN_MLP did not train (degenerate data?)");
    outcome.iterations = outcome.best_iteration = options.max_iterations;
    outcome.best_validation_mae_deg = std::nan("");
  } else {
    double best = INFINITY;
    int stale_rounds = 0, flags = 0;
    std::string best_net;
    outcome.reason = AnnStopReason::kIterationLimit;
    while (outcome.iterations < options.max_iterations) {
      const int round = std::min(options.round_iterations, options.max_iterations - outcome.iterations);
      ann->setTermCriteria({cv::TermCriteria::COUNT + cv::TermCriteria::EPS, round, options.epsilon});
      if (!ann->train(data, flags)) throw std::invalid_argument("cv::ml::ANN_MLP did not train (degenerate data?)");
      if (flags == 0) ann->setRpropDW0(kContinuedStep);
      flags = cv::ml::ANN_MLP::UPDATE_WEIGHTS;
      outcome.iterations += round;
      AnnTrainingProgress p;
      p.iteration = outcome.iterations;
      p.validation_mae_deg = heading_mae_deg(ann, xv, validation_headings, model.centre_deg_);
      p.training_mae_deg = heading_mae_deg(ann, x, fitted_headings, model.centre_deg_);
      const bool improved = p.validation_mae_deg < best - options.min_improvement_deg;
      if (p.validation_mae_deg < best) {
        best = p.validation_mae_deg;
        best_net = serialise(ann);
        outcome.best_iteration = outcome.iterations;
        p.best = true;
      }
      if (options.progress) options.progress(p);
      stale_rounds = improved ? 0 : stale_rounds + 1;
      if (stale_rounds >= options.patience) {
        outcome.reason = AnnStopReason::kValidationPlateau;
        break;
      }
    }
    outcome.best_validation_mae_deg = best;
    ann = deserialise(best_net);
  }
  extract(ann, model.layers_, model.weights_, model.in_scale_, model.in_shift_, model.out_scale_, model.out_shift_);
  model.size_scratch();
  model.opencv_node_ = serialise(ann);
  if (result) *result = outcome;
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
  predict_batch_strided(features, 4, n, out, 1, single_precision);
}

void AnnModel::predict_batch_strided(const double* features, std::size_t feature_stride, std::size_t n, double* out,
                                     std::size_t out_stride, bool single_precision) const noexcept {
  if (single_precision) {
    for (std::size_t start = 0; start < n; start += kBatch) {
      const std::size_t rows = std::min(kBatch, n - start);
      float* in = batch_fa_.data();
      float* next = batch_fb_.data();
      for (std::size_t r = 0; r < rows; ++r)
        for (int j = 0; j < 4; ++j)
          in[r * 4 + j] = static_cast<float>(features[(start + r) * feature_stride + j] * in_scale_[j] + in_shift_[j]);
      for (std::size_t l = 1; l < layers_.size(); ++l) {
        detail::dense_layer_f(in, rows, static_cast<std::size_t>(layers_[l - 1]), weights_f_[l - 1].data(),
                              static_cast<std::size_t>(layers_[l]), static_cast<float>(alpha_),
                              static_cast<float>(beta_), next);
        std::swap(in, next);
      }
      for (std::size_t r = 0; r < rows; ++r)
        out[(start + r) * out_stride] =
            sdk::wrap_deg(static_cast<double>(in[r]) * out_scale_ + out_shift_ + centre_deg_);
    }
    return;
  }
  for (std::size_t start = 0; start < n; start += kBatch) {
    const std::size_t rows = std::min(kBatch, n - start);
    double* in = batch_a_.data();
    double* next = batch_b_.data();
    for (std::size_t r = 0; r < rows; ++r)
      for (int j = 0; j < 4; ++j)
        in[r * 4 + j] = features[(start + r) * feature_stride + j] * in_scale_[j] + in_shift_[j];
    for (std::size_t l = 1; l < layers_.size(); ++l) {
      detail::dense_layer(in, rows, static_cast<std::size_t>(layers_[l - 1]), weights_[l - 1].data(),
                          static_cast<std::size_t>(layers_[l]), alpha_, beta_, next);
      std::swap(in, next);
    }
    for (std::size_t r = 0; r < rows; ++r)
      out[(start + r) * out_stride] = sdk::wrap_deg(in[r] * out_scale_ + out_shift_ + centre_deg_);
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
