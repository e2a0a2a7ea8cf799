#include "confgate/evaluation/training_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <opencv2/core/persistence.hpp>

#include "fnv1a.hpp"

namespace confgate::evaluation {

using namespace confgate::io;

std::uint32_t row_fingerprint(const ReplayInput& input, std::size_t row) noexcept {
  const sdk::Observation& o = input.rows[row];
  const double values[5] = {o.cx, o.cy, o.area, o.aspect_ratio, input.theta_gt[row]};
  const std::uint64_t h = fnv1a(kFnv1aBasis, values, sizeof values);
  return static_cast<std::uint32_t>(h ^ (h >> 32));
}

TrainingRecord training_record_of(const ReplayInput& input, const std::vector<std::size_t>& rows) {
  TrainingRecord r;
  r.known = true;
  r.data = input.file.filename().string();
  r.rows = rows.size();
  r.fingerprints.reserve(rows.size());
  for (std::size_t row : rows) r.fingerprints.push_back(row_fingerprint(input, row));
  std::sort(r.fingerprints.begin(), r.fingerprints.end());
  return r;
}

void write_training_record(cv::FileStorage& fs,
                           const TrainingRecord& record) {  // FileStorage stores ints: the fingerprints' bits as int32.
  std::vector<int> bits(record.fingerprints.size());
  std::memcpy(bits.data(), record.fingerprints.data(), bits.size() * sizeof(int));
  fs << "training"
     << "{"
     << "data" << record.data << "rows" << static_cast<double>(record.rows) << "row_fingerprints" << bits << "}";
}

TrainingRecord read_training_record(const std::filesystem::path& model_file) noexcept {
  TrainingRecord r;
  try {
    const std::string ext = model_file.extension().string();
    if (ext != ".yml" && ext != ".yaml" && ext != ".xml") return r;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(model_file, ec)) return r;
    cv::FileStorage fs(model_file.string(), cv::FileStorage::READ);
    if (!fs.isOpened()) return r;
    const cv::FileNode node = fs["training"];
    if (node.empty() || !node.isMap()) return r;
    std::vector<int> bits;
    node["row_fingerprints"] >> bits;
    r.data = static_cast<std::string>(node["data"]);
    // A count that is not a whole number in range (.nan, -1, 1e300) is a
    // forged or broken record, never a number to print or compare.
    const double rows = node["rows"].isReal() || node["rows"].isInt() ? static_cast<double>(node["rows"]) : -1.0;
    if (!(rows >= 1.0 && rows <= 9007199254740992.0 && rows == std::floor(rows))) {
      r.problem = "its training record gives no whole number of rows";
      return r;
    }
    r.rows = static_cast<std::uint64_t>(rows);
    if (bits.size() != r.rows) {
      r.problem = "its training record lists " + std::to_string(bits.size()) + " row fingerprints for " +
                  std::to_string(r.rows) + " rows";
      return r;
    }
    r.fingerprints.resize(bits.size());
    std::memcpy(r.fingerprints.data(), bits.data(), bits.size() * sizeof(int));
    std::sort(r.fingerprints.begin(), r.fingerprints.end());
    r.known = true;
  } catch (...) {
    r = TrainingRecord{};
  }
  return r;
}

std::size_t overlapping_rows(const TrainingRecord& record, const ReplayInput& input,
                             const std::vector<std::size_t>& rows) {
  std::size_t n = 0;
  for (std::size_t row : rows)
    n += std::binary_search(record.fingerprints.begin(), record.fingerprints.end(), row_fingerprint(input, row));
  return n;
}

}  // namespace confgate::evaluation
