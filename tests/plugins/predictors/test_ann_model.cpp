#include "confgate/predictors/ann_model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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
  o.max_iterations = 2000;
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
