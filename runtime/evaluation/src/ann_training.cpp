#include "confgate/evaluation/ann_training.hpp"

#include <stdexcept>

#include "confgate/evaluation/training_record.hpp"

namespace confgate::evaluation {

using namespace confgate::io;

predictors::AnnModel train_ann_model(const ReplayInput& input, const std::vector<std::size_t>& rows,
                                     const predictors::AnnTrainingOptions& options,
                                     const std::filesystem::path& model_file, predictors::AnnTrainingResult* result) {
  if (rows.empty()) throw std::invalid_argument(input.file.string() + ": no rows to train the ann predictor on");
  std::vector<double> features, headings;
  features.reserve(rows.size() * 4);
  headings.reserve(rows.size());
  for (std::size_t r : rows) {
    const auto& x = input.rows[r];
    features.insert(features.end(), {x.cx, x.cy, x.area, x.aspect_ratio});
    headings.push_back(input.theta_gt[r]);
  }
  predictors::AnnModel model = predictors::AnnModel::train(features, headings, options, result);
  // Which rows trained it, so `confgate eval` can warn when it evaluates on them.
  const TrainingRecord record = training_record_of(input, rows);
  model.save(model_file, [&](cv::FileStorage& fs) { write_training_record(fs, record); });
  return model;
}

}  // namespace confgate::evaluation
