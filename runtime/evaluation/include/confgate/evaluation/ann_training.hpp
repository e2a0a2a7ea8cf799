// Fitting the `ann` predictor on chosen rows of a replay input, as
// `confgate train` and eval's own data sources do, with the record of those
// rows written into the model file (training_record.hpp).
#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

#include "confgate/io/replay_input.hpp"
#include "confgate/predictors/ann_model.hpp"

namespace confgate::evaluation {

/// Fits features -> theta_gt on `rows` of `input` and saves the model with
/// its training record to `model_file` (an OpenCV YAML file name). Throws
/// std::invalid_argument when there is nothing to fit.
predictors::AnnModel train_ann_model(const io::ReplayInput& input, const std::vector<std::size_t>& rows,
                                     const predictors::AnnTrainingOptions& options,
                                     const std::filesystem::path& model_file,
                                     predictors::AnnTrainingResult* result = nullptr);

}  // namespace confgate::evaluation
