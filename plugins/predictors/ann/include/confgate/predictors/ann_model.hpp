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

/// One early-stopping round's figures, handed to AnnTrainingOptions::progress.
struct AnnTrainingProgress {
  int iteration = 0;                // RPROP iterations so far
  double training_mae_deg = 0.0;    // on the rows fitted
  double validation_mae_deg = 0.0;  // on the held-out rows
  bool best = false;                // the best validation error so far (these weights are kept)
};

/// Why training stopped.
enum class AnnStopReason {
  kSinglePass,         // validation_fraction 0: one RPROP run to max_iterations or epsilon
  kValidationPlateau,  // the held-out error did not improve for `patience` rounds
  kIterationLimit,     // max_iterations reached while the held-out error still improved
};

struct AnnTrainingResult {
  AnnStopReason reason = AnnStopReason::kSinglePass;
  int iterations = 0;                    // RPROP iterations run (a single pass: at most max_iterations)
  int best_iteration = 0;                // the iteration whose weights were kept
  double best_validation_mae_deg = 0.0;  // NaN for a single pass
  std::size_t validation_rows = 0;
};

/// Human-readable reason, for reports ("the held-out error stopped improving").
const char* describe(AnnStopReason reason) noexcept;

struct AnnTrainingOptions {
  std::vector<int> hidden_layers{48, 48};
  /// 0 (the default): one RPROP run on every row, to max_iterations or until
  /// an iteration improves the squared error by less than epsilon: the fit
  /// of the embedded model, converged on simulated tours.
  /// Above 0, early stopping: this share of the rows, in blocks of
  /// consecutive rows (neighbouring frames are near copies of each other), is
  /// held out; RPROP runs in rounds of `round_iterations` and stops when the
  /// held-out heading error has not improved by `min_improvement_deg` for
  /// `patience` rounds, keeping the best round's weights. On a tour whose
  /// held-out blocks are poses the rest does not show, it stops earlier than
  /// the single run converges (see docs: training).
  double validation_fraction = 0.0;
  int round_iterations = 500;
  int patience = 4;
  double min_improvement_deg = 1e-3;
  int max_iterations = 15000;
  double epsilon = 1e-10;
  unsigned long long seed = 1;
  /// Called after every round (early stopping only); must not throw.
  std::function<void(const AnnTrainingProgress&)> progress;
};

/// Forward pass of a trained network without OpenCV objects on the hot path.
class AnnModel {
 public:
  /// Trains on features (rows of 4) -> headings [deg]. Throws std::invalid_argument.
  static AnnModel train(const std::vector<double>& features, const std::vector<double>& headings,
                        const AnnTrainingOptions& options, AnnTrainingResult* result = nullptr);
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
  /// The same with row i's features at features[i * feature_stride] (four
  /// doubles in a row) and its heading written to out[i * out_stride].
  void predict_batch_strided(const double* features, std::size_t feature_stride, std::size_t n, double* out,
                             std::size_t out_stride, bool single_precision = false) const noexcept;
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
