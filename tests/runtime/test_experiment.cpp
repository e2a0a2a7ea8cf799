#include "confgate/runtime/experiment.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "confgate/runtime/input_error.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::runtime;
using ::testing::HasSubstr;

TEST(Experiment, DefaultsAreThePapersProtocol) {
  const auto c = default_experiment();
  EXPECT_EQ(c.trials, 50);
  EXPECT_EQ(c.centroid_levels, (std::vector<double>{0.001, 0.002, 0.005, 0.01, 0.015, 0.02}));
  EXPECT_EQ(c.area_levels, (std::vector<double>{0.02, 0.04, 0.06, 0.08, 0.10}));
  ASSERT_EQ(c.policies.size(), 2u);
  EXPECT_EQ(c.policies[0].class_name, kFreezeHoldClass);
  EXPECT_EQ(c.policies[1].class_name, kBlendHoldClass);
  EXPECT_FALSE(c.tau_area);
}

TEST(Experiment, ReadsAConfig) {
  confgate::test::TempDir dir;
  const auto c = read_experiment_config(dir.write("e.yaml",
                                                  "experiment:\n"
                                                  "  data: boxes.csv\n"
                                                  "  trials: 7\n"
                                                  "  area_levels: []\n"
                                                  "  thresholds: {tau_area: 0.025583, tau_sigma: 0.256323}\n"
                                                  "  predictor: {name: pinhole}\n"
                                                  "  policies:\n"
                                                  "    - {id: freeze, plugin: confgate/FreezeHold}\n"
                                                  "    - {id: fast, plugin: confgate/BoundedBlendHold, alpha: 0.5}\n"));
  EXPECT_EQ(c.data, dir.path() / "boxes.csv");  // relative to the config file
  EXPECT_EQ(c.trials, 7);
  EXPECT_TRUE(c.area_levels.empty());
  EXPECT_DOUBLE_EQ(*c.tau_area, 0.025583);
  EXPECT_EQ(c.predictor, "pinhole");
  ASSERT_EQ(c.policies.size(), 2u);
  EXPECT_EQ(c.policies[1].id, "fast");
  EXPECT_EQ(c.policies[1].parameters.at("alpha").text, "0.5");
}

TEST(Experiment, ErrorsNameFileLineAndKey) {
  confgate::test::TempDir dir;
  const auto error = [&](const std::string& yaml) {
    return confgate::test::message_of<InputError>([&] { read_experiment_config(dir.write("e.yaml", yaml)); });
  };
  EXPECT_THAT(error("experiment:\n  trails: 5\n"), HasSubstr("e.yaml:2: column 'experiment.trails': unknown key"));
  EXPECT_THAT(error("experiment:\n  trials: many\n"), HasSubstr("expected an integer in [1, 1000000]"));
  EXPECT_THAT(error("experiment:\n  centroid_levels: [0.01, -1]\n"), HasSubstr("is -1, outside (0, 1]"));
  // Issue 9, finding 5: non-finite values went through.
  EXPECT_THAT(error("experiment:\n  area_levels: [.inf]\n"), HasSubstr("e.yaml:2: column 'experiment.area_levels': is .inf"));
  EXPECT_THAT(error("experiment:\n  thresholds: {tau_area: .nan, tau_sigma: 0.2}\n"),
              HasSubstr("column 'experiment.thresholds.tau_area': is .nan, outside [0, 1] (it must be finite)"));
  EXPECT_THAT(error("experiment:\n  calibration_fraction: 1\n"), HasSubstr("must be below 1"));
  EXPECT_THAT(error("experiment:\n  trials: 3\n  trials: 4\n"), HasSubstr("e.yaml:3: column 'experiment.trials': appears twice"));
  EXPECT_THAT(error("experiment:\n  calibration: {rule: best}\n"), HasSubstr("max_exec or knee"));
  EXPECT_THAT(error("experiment:\n  calibration: {policy: mine}\n"), HasSubstr("not one of the policies"));
}
}  // namespace
