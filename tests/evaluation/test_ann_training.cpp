#include "confgate/evaluation/ann_training.hpp"

#include <gtest/gtest.h>

#include "confgate/evaluation/training_record.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::evaluation;
using namespace confgate::io;

// The saved model is the returned one, and it records exactly the rows it was fitted on.
TEST(TrainAnnModel, SavesTheModelWithTheRowsItWasFittedOn) {
  confgate::test::TempDir dir;
  std::string csv = "frame,cx,cy,area,aspect_ratio,theta_gt\n";
  for (int i = 0; i < 60; ++i)
    csv +=
        std::to_string(i) + "," + std::to_string(0.2 + 0.01 * i) + ",0.5,0.02,1.1," + std::to_string(40.0 + i) + "\n";
  const ReplayInput input = read_replay_input(dir.write("d.csv", csv), {.require_theta_hat = false});
  std::vector<std::size_t> even, odd;
  for (std::size_t r = 0; r < input.rows.size(); ++r) (r % 2 ? odd : even).push_back(r);
  confgate::predictors::AnnTrainingOptions options;
  options.hidden_layers = {8};
  options.validation_fraction = 0.0;  // a single pass of 50 iterations
  options.max_iterations = 50;
  const auto file = dir.path() / "m.yml";
  const auto model = train_ann_model(input, even, options, file);
  const auto loaded = confgate::predictors::AnnModel::load(file);
  const double f[4] = {0.33, 0.5, 0.02, 1.1};
  EXPECT_EQ(model.predict(f), loaded.predict(f));
  const TrainingRecord record = read_training_record(file);
  ASSERT_TRUE(record.known);
  EXPECT_EQ(record.rows, even.size());
  EXPECT_EQ(overlapping_rows(record, input, even), even.size());
  EXPECT_EQ(overlapping_rows(record, input, odd), 0u);
  EXPECT_THROW(train_ann_model(input, {}, options, file), std::invalid_argument);
}

}  // namespace
