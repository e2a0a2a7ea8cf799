// Which data a predictor was fitted on, kept in its model file, so an
// evaluation can tell whether its calibration or test rows were among them.
// A row's fingerprint hashes its features and ground truth (the bits the CSV
// reader produced), so a copy of the training file is recognised too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "confgate/io/replay_input.hpp"

namespace cv {
class FileStorage;
}  // namespace cv

namespace confgate::evaluation {

struct TrainingRecord {
  bool known = false;                       // false: the model file records no training data
  std::string data;                         // the training file's name, as given to `confgate train`
  std::uint64_t rows = 0;                   // rows fitted on
  std::vector<std::uint32_t> fingerprints;  // sorted, one per training row
  /// Non-empty when the file holds a training record that cannot be trusted
  /// (no rows, a count that is not a whole number, fingerprints that do not
  /// match the count): known is then false, "not checked", and an evaluation
  /// refuses the model with this message.
  std::string problem;
};

/// 32 bits of FNV-1a over cx, cy, area, aspect_ratio and theta_gt.
std::uint32_t row_fingerprint(const io::ReplayInput& input, std::size_t row) noexcept;

/// The record of `rows` of `input` (indices into input.rows).
TrainingRecord training_record_of(const io::ReplayInput& input, const std::vector<std::size_t>& rows);

/// Writes the record as the top-level key `training` of an OpenCV model
/// file being written (AnnModel::save's `extra`).
void write_training_record(cv::FileStorage& fs, const TrainingRecord& record);

/// The record in a model file; known = false when the file has none or is
/// not an OpenCV YAML/XML file (an ONNX model, say), and with `problem` set
/// when its record is empty or inconsistent. Never throws.
TrainingRecord read_training_record(const std::filesystem::path& model_file) noexcept;

/// Rows among `rows` of `input` whose fingerprint is a training row's.
std::size_t overlapping_rows(const TrainingRecord& record, const io::ReplayInput& input,
                             const std::vector<std::size_t>& rows);

}  // namespace confgate::evaluation
