#include "confgate/evaluation/training_record.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <sstream>

#include "confgate/evaluation/split.hpp"
#include "confgate/predictors/ann_model.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::evaluation;
using namespace confgate::io;

std::string rows_csv(int first, int count) {
  std::string csv = "frame,cx,cy,area,aspect_ratio,theta_gt\n";
  for (int i = first; i < first + count; ++i)
    csv += std::to_string(i) + "," + std::to_string(0.3 + 0.001 * i) + ",0.5," + std::to_string(0.01 + 1e-5 * i) +
           ",1.2," + std::to_string(80.0 + 0.01 * i) + "\n";
  return csv;
}

std::vector<std::size_t> all_rows(const ReplayInput& in) {
  std::vector<std::size_t> r(in.rows.size());
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = i;
  return r;
}

// Training, calibration and test rows by row id: the training file's rows
// are found in neither part of a disjoint evaluation file, and exactly the
// calibration half of a file the model was trained on in-sample.
TEST(TrainingRecord, OverlapOfTrainingCalibrationAndTestRows) {
  confgate::test::TempDir dir;
  const ReplayInput training =
      read_replay_input(dir.write("train.csv", rows_csv(0, 100)), {.require_theta_hat = false});
  const ReplayInput evaluation =
      read_replay_input(dir.write("eval.csv", rows_csv(1000, 100)), {.require_theta_hat = false});
  const std::vector<bool> mask = calibration_mask(evaluation, 0.5);
  std::vector<std::size_t> calibration, test;
  for (std::size_t r = 0; r < mask.size(); ++r) (mask[r] ? calibration : test).push_back(r);
  ASSERT_EQ(calibration.size(), 50u);

  const TrainingRecord disjoint = training_record_of(training, all_rows(training));
  EXPECT_EQ(disjoint.rows, 100u);
  EXPECT_EQ(disjoint.data, "train.csv");
  EXPECT_EQ(overlapping_rows(disjoint, evaluation, calibration), 0u);
  EXPECT_EQ(overlapping_rows(disjoint, evaluation, test), 0u);

  const TrainingRecord in_sample = training_record_of(evaluation, calibration);
  EXPECT_EQ(overlapping_rows(in_sample, evaluation, calibration), 50u);
  EXPECT_EQ(overlapping_rows(in_sample, evaluation, test), 0u);
  // A copy of the file under another name is recognised by content.
  const ReplayInput copy = read_replay_input(dir.write("copy.csv", rows_csv(1000, 100)), {.require_theta_hat = false});
  EXPECT_EQ(overlapping_rows(in_sample, copy, calibration), 50u);
}

TEST(TrainingRecord, RoundTripThroughAModelFileAndUnknownWithoutOne) {
  confgate::test::TempDir dir;
  const ReplayInput in = read_replay_input(dir.write("t.csv", rows_csv(0, 40)), {.require_theta_hat = false});
  std::vector<double> features, headings;
  for (std::size_t r = 0; r < in.rows.size(); ++r) {
    features.insert(features.end(), {in.rows[r].cx, in.rows[r].cy, in.rows[r].area, in.rows[r].aspect_ratio});
    headings.push_back(in.theta_gt[r]);
  }
  confgate::predictors::AnnTrainingOptions options;
  options.hidden_layers = {4};
  options.validation_fraction = 0.0;  // a single pass of 20 iterations
  options.max_iterations = 20;
  const auto model = confgate::predictors::AnnModel::train(features, headings, options);
  const auto file = dir.path() / "m.yml";
  model.save(file);
  EXPECT_FALSE(read_training_record(file).known);  // saved without one
  const TrainingRecord record = training_record_of(in, all_rows(in));
  model.save(file, [&](cv::FileStorage& fs) { write_training_record(fs, record); });
  const TrainingRecord back = read_training_record(file);
  ASSERT_TRUE(back.known);
  EXPECT_EQ(back.data, "t.csv");
  EXPECT_EQ(back.rows, 40u);
  EXPECT_EQ(overlapping_rows(back, in, all_rows(in)), 40u);
  EXPECT_NO_THROW(confgate::predictors::AnnModel::load(file));  // the model still loads
  std::stringstream text;
  text << std::ifstream(file).rdbuf();
  // One YAML document (its header's "---" only), so other YAML readers take it too.
  EXPECT_EQ(text.str().find("\n---", text.str().find("\n---") + 1), std::string::npos);
  EXPECT_FALSE(read_training_record(dir.write("m.onnx", "not yaml")).known);
  EXPECT_FALSE(read_training_record(dir.path() / "missing.yml").known);
  EXPECT_FALSE(read_training_record(dir.write("bad.yml", "%YAML:1.0\n: : :\n")).known);
}
}  // namespace

namespace {
// Forged or broken records: never "disjoint", never a garbage count.
TEST(TrainingRecord, EmptyOrInconsistentRecordsAreNotChecked) {
  confgate::test::TempDir dir;
  const auto record_of = [&](const std::string& training) {
    return read_training_record(
        dir.write("m.yml", "%YAML:1.0\n---\nkind: confgate_heading_ann\ntraining:\n" + training));
  };
  const TrainingRecord nan_rows = record_of("   data: t.csv\n   rows: .nan\n   row_fingerprints: []\n");
  EXPECT_FALSE(nan_rows.known);
  EXPECT_EQ(nan_rows.problem, "its training record gives no whole number of rows");
  const TrainingRecord empty = record_of("   data: t.csv\n   rows: 3\n   row_fingerprints: []\n");
  EXPECT_FALSE(empty.known);
  EXPECT_EQ(empty.problem, "its training record lists 0 row fingerprints for 3 rows");
  EXPECT_FALSE(record_of("   data: t.csv\n   rows: 0\n   row_fingerprints: []\n").problem.empty());
  EXPECT_FALSE(record_of("   data: t.csv\n   rows: -2\n   row_fingerprints: [1, 2]\n").problem.empty());
  EXPECT_FALSE(record_of("   data: t.csv\n   rows: 2.5\n   row_fingerprints: [1, 2]\n").problem.empty());
  const TrainingRecord good = record_of("   data: t.csv\n   rows: 2\n   row_fingerprints: [7, 3]\n");
  EXPECT_TRUE(good.known);
  EXPECT_TRUE(good.problem.empty());
  EXPECT_EQ(good.fingerprints, (std::vector<std::uint32_t>{3, 7}));
}
}  // namespace
