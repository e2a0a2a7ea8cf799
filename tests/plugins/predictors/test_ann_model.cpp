#include "confgate/predictors/ann_model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "confgate/sdk/angles.hpp"
#include "test_support.hpp"

namespace {
using confgate::predictors::AnnModel;
using confgate::predictors::AnnTrainingOptions;

// A smooth synthetic mapping around the seam: heading = 175 + 30 (cx - 0.5) + 5 cy.
void synthetic(std::vector<double>& x, std::vector<double>& y, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    const double cx = u(rng), cy = u(rng), area = 0.01 + 0.05 * u(rng), ar = 0.5 + u(rng);
    x.insert(x.end(), {cx, cy, area, ar});
    y.push_back(confgate::sdk::wrap_deg(175.0 + 30.0 * (cx - 0.5) + 5.0 * cy));
  }
}

AnnModel small_model() {
  std::vector<double> x, y;
  synthetic(x, y, 2000, 1);
  AnnTrainingOptions o;
  o.hidden_layers = {16, 16};
  o.validation_fraction = 0.0;  // a single pass
  o.max_iterations = 2000;
  o.epsilon = 1e-7;
  return AnnModel::train(x, y, o);
}

TEST(AnnModel, ForwardPassEqualsOpenCvPredict) {
  const AnnModel m = small_model();
  std::vector<double> x, y;
  synthetic(x, y, 200, 7);
  for (int i = 0; i < 200; ++i) EXPECT_NEAR(m.predict(&x[4 * i]), m.predict_with_opencv(&x[4 * i]), 1e-9);
}

TEST(AnnModel, LearnsAMappingAcrossTheSeam) {
  const AnnModel m = small_model();
  std::vector<double> x, y;
  synthetic(x, y, 500, 9);
  double mae = 0.0;
  for (int i = 0; i < 500; ++i) mae += confgate::sdk::angular_error_deg(m.predict(&x[4 * i]), y[i]) / 500.0;
  EXPECT_LT(mae, 0.5);  // targets span 160..195 deg, i.e. they cross +-180
  EXPECT_NEAR(std::fabs(m.centre_deg()), 177.5, 3.0);
}

TEST(AnnModel, SaveLoadRoundTrips) {
  const AnnModel m = small_model();
  confgate::test::TempDir dir;
  const auto file = dir.path() / "m.yml";
  m.save(file);
  const AnnModel loaded = AnnModel::load(file);
  EXPECT_EQ(loaded.layer_sizes(), m.layer_sizes());
  const double f[4] = {0.3, 0.6, 0.03, 1.1};
  EXPECT_DOUBLE_EQ(loaded.predict(f), m.predict(f));
}

TEST(AnnModel, BadFilesAreNamed) {
  confgate::test::TempDir dir;
  using ::testing::HasSubstr;
  const auto msg = [](const std::filesystem::path& p) {
    return confgate::test::message_of<std::runtime_error>([&] { AnnModel::load(p); });
  };
  EXPECT_THAT(msg(dir.path() / "absent.yml"), HasSubstr("absent.yml"));
  EXPECT_THAT(msg(dir.write("garbage.yml", "\x01\x02 not yaml {{{")), HasSubstr("garbage.yml"));
  EXPECT_THAT(msg(dir.write("other.yml", "%YAML:1.0\n---\nkind: something_else\n")),
              HasSubstr("not a confgate ANN model"));
  // A real network of the wrong shape: 3 inputs.
  EXPECT_THAT(msg(dir.write("shape.yml",
                            "%YAML:1.0\n---\nkind: confgate_heading_ann\nformat_version: 1\n"
                            "centre_deg: 0\nactivation_alpha: 1\nactivation_beta: 1\nann: {}\n")),
              HasSubstr("shape.yml"));
}
}  // namespace

namespace {
TEST(AnnModel, BatchPathsAgreeWithFrameByFrame) {
  const AnnModel m = small_model();
  std::vector<double> x, y;
  synthetic(x, y, 1000, 3);  // more than one 256-row chunk, and a ragged tail
  std::vector<double> dbl(1000), sgl(1000);
  m.predict_batch(x.data(), 1000, dbl.data(), false);
  m.predict_batch(x.data(), 1000, sgl.data(), true);
  for (int i = 0; i < 1000; ++i) {
    const double one = m.predict(&x[4 * i]);
    EXPECT_NEAR(dbl[i], one, 1e-9) << i;
    EXPECT_NEAR(sgl[i], one, 1e-3) << i;
  }
}
}  // namespace

namespace {
using confgate::predictors::AnnStopReason;
using confgate::predictors::AnnTrainingProgress;
using confgate::predictors::AnnTrainingResult;

// Early stopping: the weights kept are those of the round with the lowest
// held-out error, as the progress reports give it; the held-out rows are every
// 10th block of 20 rows (2000 rows: blocks 5, 15, ..., 95, i.e. 200 rows).
TEST(AnnModel, EarlyStoppingKeepsTheBestRoundAndSaysWhy) {
  std::vector<double> x, y;
  synthetic(x, y, 2000, 1);
  AnnTrainingOptions o;
  o.hidden_layers = {16, 16};
  o.validation_fraction = 0.1;
  o.round_iterations = 100;
  o.patience = 2;
  o.min_improvement_deg = 0.05;  // coarse, so the plateau comes within the limit
  o.max_iterations = 6000;
  std::vector<AnnTrainingProgress> rounds;
  o.progress = [&](const AnnTrainingProgress& p) { rounds.push_back(p); };
  AnnTrainingResult result;
  const AnnModel m = AnnModel::train(x, y, o, &result);
  ASSERT_FALSE(rounds.empty());
  EXPECT_EQ(result.validation_rows, 200u);
  EXPECT_EQ(result.reason, AnnStopReason::kValidationPlateau);
  EXPECT_EQ(result.iterations, rounds.back().iteration);
  EXPECT_EQ(result.iterations, 100 * static_cast<int>(rounds.size()));
  const auto best = std::min_element(rounds.begin(), rounds.end(), [](const auto& a, const auto& b) {
    return a.validation_mae_deg < b.validation_mae_deg;
  });
  EXPECT_EQ(result.best_iteration, best->iteration);
  EXPECT_TRUE(best->best);
  EXPECT_EQ(result.best_validation_mae_deg, best->validation_mae_deg);
  // The kept weights give that error on the held-out rows, recomputed here in
  // double precision (the reports come from OpenCV's single-precision predict).
  double mae = 0.0;
  for (int i = 0; i < 2000; ++i)
    if ((i / 20) % 10 == 5) mae += confgate::sdk::angular_error_deg(m.predict(&x[4 * i]), y[i]) / 200.0;
  EXPECT_NEAR(mae, result.best_validation_mae_deg, 1e-3);
  // The rule replayed on the reports: a round improves when it beats the best
  // so far by min_improvement_deg; training stops at the second such miss in a row.
  double best_so_far = INFINITY;
  int misses = 0;
  for (std::size_t r = 0; r < rounds.size(); ++r) {
    misses = rounds[r].validation_mae_deg < best_so_far - 0.05 ? 0 : misses + 1;
    best_so_far = std::min(best_so_far, rounds[r].validation_mae_deg);
    EXPECT_EQ(misses >= 2, r + 1 == rounds.size()) << "round " << r;
  }
}

TEST(AnnModel, EarlyStoppingAtTheIterationLimitSaysSo) {
  std::vector<double> x, y;
  synthetic(x, y, 500, 2);
  AnnTrainingOptions o;
  o.hidden_layers = {8};
  o.validation_fraction = 0.1;
  o.round_iterations = 100;
  o.patience = 10;
  o.max_iterations = 250;  // rounds of 100, 100 and the remaining 50
  std::vector<int> iterations;
  o.progress = [&](const AnnTrainingProgress& p) { iterations.push_back(p.iteration); };
  AnnTrainingResult result;
  (void)AnnModel::train(x, y, o, &result);
  EXPECT_EQ(result.reason, AnnStopReason::kIterationLimit);
  EXPECT_EQ(iterations, (std::vector<int>{100, 200, 250}));
  EXPECT_EQ(result.iterations, 250);
}

TEST(AnnModel, EarlyStoppingRefusesTooFewRowsAndBadFractions) {
  std::vector<double> x, y;
  synthetic(x, y, 10, 3);  // 1 row held out leaves 9 to fit
  AnnTrainingOptions o;
  o.hidden_layers = {4};
  o.max_iterations = 10;
  o.validation_fraction = 0.1;
  EXPECT_THROW((void)AnnModel::train(x, y, o), std::invalid_argument);
  o.validation_fraction = 0.0;  // a single pass fits all 10
  EXPECT_NO_THROW((void)AnnModel::train(x, y, o));
  o.validation_fraction = 0.7;
  EXPECT_THROW((void)AnnModel::train(x, y, o), std::invalid_argument);
  o.validation_fraction = std::nan("");
  EXPECT_THROW((void)AnnModel::train(x, y, o), std::invalid_argument);
}
}  // namespace
