// The `ann` predictor's model: a small MLP on [cx, cy, area, aspect_ratio]
// trained with cv::ml::ANN_MLP and stored with cv::FileStorage.
//
// Headings are circular, a regression target is not: the model learns
// wrap(theta - centre) where centre is the circular mean of the training
// headings, and adds the centre back, so data around the +-180 seam trains
// as well as data around 0.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace cv {
class FileStorage;
}  // namespace cv

namespace confgate::predictors {

struct AnnTrainingOptions {
  std::vector<int> hidden_layers{48, 48};
  int max_iterations = 10000;
  double epsilon = 1e-7;
  unsigned long long seed = 1;
};

/// Forward pass of a trained network without OpenCV objects on the hot path.
class AnnModel {
 public:
  /// Trains on features (rows of 4) -> headings [deg]. Throws std::invalid_argument.
  static AnnModel train(const std::vector<double>& features, const std::vector<double>& headings,
                        const AnnTrainingOptions& options);
  /// Throws std::runtime_error naming the file and what is wrong with it.
  static AnnModel load(const std::filesystem::path& file);
  /// `extra` writes more top-level keys into the same file (e.g. which rows trained it).
  void save(const std::filesystem::path& file, const std::function<void(cv::FileStorage&)>& extra = {}) const;

  /// Heading [deg] for one feature vector; allocation-free.
  double predict(const double features[4]) const noexcept;
  /// Headings for n feature vectors (rows of 4), in chunks through a
  /// vectorised kernel; allocation-free. In double precision it equals
  /// predict() to ~1e-12 deg; in single precision (twice as fast) to ~1e-4 deg.
  void predict_batch(const double* features, std::size_t n, double* out, bool single_precision = false) const noexcept;
  const std::vector<int>& layer_sizes() const noexcept { return layers_; }
  double centre_deg() const noexcept { return centre_deg_; }
  /// Reference evaluation through cv::ml::ANN_MLP::predict (tests compare).
  double predict_with_opencv(const double features[4]) const;

 private:
  std::vector<int> layers_;
  std::vector<std::vector<double>> weights_;  // per layer: (n_in + 1) x n_out, row-major, last row bias
  double in_scale_[4] = {1, 1, 1, 1}, in_shift_[4] = {0, 0, 0, 0};
  double out_scale_ = 1.0, out_shift_ = 0.0;
  double alpha_ = 1.0, beta_ = 1.0;  // SIGMOID_SYM: beta (1 - e^{-alpha x}) / (1 + e^{-alpha x})
  double centre_deg_ = 0.0;
  std::string opencv_node_;  // the serialised cv::ml::ANN_MLP, for predict_with_opencv
  void size_scratch();       // buffers sized once, so predict() never allocates
  static constexpr std::size_t kBatch = 256;
  mutable std::vector<double> scratch_a_, scratch_b_;  // one row
  mutable std::vector<double> batch_a_, batch_b_;      // kBatch rows
  std::vector<std::vector<float>> weights_f_;          // weights_ in single precision
  mutable std::vector<float> batch_fa_, batch_fb_;
};

}  // namespace confgate::predictors
