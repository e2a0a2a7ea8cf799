#include "confgate/evaluation/experiment.hpp"
#include "confgate/presets/paper_gate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "confgate/core/input_error.hpp"
#include "config_probe.hpp"
#include "test_support.hpp"

namespace {
using namespace confgate::core;
using namespace confgate::presets;
using namespace confgate::evaluation;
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

// The closed loop's path: turns by default; its keys read; a wrong kind refused with the choices.
TEST(Experiment, ReadsTheClosedLoopPath) {
  EXPECT_EQ(default_experiment().closed_loop.path.kind, "turns");
  confgate::test::TempDir dir;
  const auto c = read_experiment_config(
      dir.write("e.yaml",
                "experiment:\n  closed_loop:\n    path: {kind: straight, turn_every_s: 3, max_offset_deg: 10,\n"
                "           turn_rate_deg_s: 30, follow_time_constant_s: 0.5}\n"));
  EXPECT_EQ(c.closed_loop.path.kind, "straight");
  EXPECT_EQ(c.closed_loop.path.turn_every_s, 3.0);
  EXPECT_EQ(c.closed_loop.path.max_offset_deg, 10.0);
  EXPECT_EQ(c.closed_loop.path.turn_rate_deg_s, 30.0);
  EXPECT_EQ(c.closed_loop.path.follow_time_constant_s, 0.5);
  const std::string error = confgate::test::message_of<InputError>(
      [&] { read_experiment_config(dir.write("f.yaml", "experiment:\n  closed_loop: {path: {kind: circle}}\n")); });
  EXPECT_THAT(error, HasSubstr("experiment.closed_loop.path.kind"));
  EXPECT_THAT(error, HasSubstr("must be one of: turns, straight"));
  EXPECT_THAT(
      confgate::test::message_of<InputError>([&] {
        read_experiment_config(dir.write("g.yaml", "experiment:\n  closed_loop: {path: {max_offset_deg: 40}}\n"));
      }),
      HasSubstr("outside [0, 30]"));
}

// More data sources: off by default; paths relative to the config file.
TEST(Experiment, ReadsTheVisionAndDutSources) {
  EXPECT_FALSE(default_experiment().sources.vision.enabled);
  EXPECT_TRUE(default_experiment().sources.dut.empty());
  confgate::test::TempDir dir;
  const auto c = read_experiment_config(dir.write("e.yaml",
                                                  "experiment:\n"
                                                  "  vision: {frames: 300, training_seed: 9}\n"
                                                  "  dut: tracks\n"
                                                  "  training_iterations: 40\n"
                                                  "  cache: /tmp/somewhere\n"));
  EXPECT_TRUE(c.sources.vision.enabled);  // a mapping switches it on
  EXPECT_EQ(c.sources.vision.frames, 300);
  EXPECT_EQ(c.sources.vision.training_frames, 12000);
  EXPECT_EQ(c.sources.vision.training_seed, 9u);
  EXPECT_EQ(c.sources.dut, dir.path() / "tracks");
  EXPECT_EQ(c.sources.training_iterations, 40);
  EXPECT_EQ(c.sources.cache, std::filesystem::path("/tmp/somewhere"));
  EXPECT_FALSE(read_experiment_config(dir.write("off.yaml", "experiment:\n  vision: false\n")).sources.vision.enabled);
  EXPECT_THROW(read_experiment_config(dir.write("bad.yaml", "experiment:\n  vision: {fps: 3}\n")), InputError);
}

TEST(Experiment, DefaultGatesAreThePapersFour) {
  const auto c = default_experiment();
  ASSERT_EQ(c.gates.size(), 4u);
  EXPECT_EQ(c.gates[3].id, "full");
  EXPECT_EQ(c.gates[3].proxies, (std::vector<std::string>{"area", "stability"}));
  ASSERT_EQ(c.proxies.size(), 2u);
  // experiment.window reaches StabilityProxy proxies that set none; thresholds fix the paper's two.
  auto e = c;
  e.window = 9;
  e.tau_area = 0.03;
  const auto resolved = resolved_proxies(e);
  EXPECT_EQ(resolved[0].parameters.at("tau_area").text, "0.03");
  EXPECT_EQ(resolved[1].parameters.at("window").text, "9");
  EXPECT_EQ(resolved[1].parameters.count("tau_sigma"), 0u);
}

TEST(Experiment, ReadsProxiesGatesAndGrid) {
  confgate::test::TempDir dir;
  const auto c =
      read_experiment_config(dir.write("e.yaml",
                                       "experiment:\n"
                                       "  proxies:\n"
                                       "    area: {plugin: confgate/AreaProxy}\n"
                                       "    score: {plugin: confgate/ScoreProxy, min_score: 0.6}\n"
                                       "  gates:\n"
                                       "    - {id: always, proxies: []}\n"
                                       "    - {id: mine, proxies: [area, score], debounce_frames: 3}\n"
                                       "  calibration: {gate: mine, points: 8, grid: {area: {from: 0, to: 0.1}}}\n"));
  ASSERT_EQ(c.proxies.size(), 2u);
  EXPECT_EQ(c.proxies[1].class_name, "confgate/ScoreProxy");
  EXPECT_EQ(c.proxies[1].parameters.at("min_score").text, "0.6");
  ASSERT_EQ(c.gates.size(), 2u);
  EXPECT_EQ(c.gates[1].proxies, (std::vector<std::string>{"area", "score"}));
  EXPECT_EQ(c.gates[1].debounce_frames, 3u);
  EXPECT_EQ(c.calibration.gate, "mine");
  EXPECT_EQ(c.calibration.points, 8);
  EXPECT_DOUBLE_EQ(*c.calibration.grid.at("area").to, 0.1);
  // Own proxies without gates: always-execute and all of them.
  const auto d =
      read_experiment_config(dir.write("d.yaml", "experiment:\n  proxies:\n    s: {plugin: confgate/ScoreProxy}\n"));
  ASSERT_EQ(d.gates.size(), 2u);
  EXPECT_EQ(d.gates[1].id, "all");
  EXPECT_EQ(d.gates[1].proxies, (std::vector<std::string>{"s"}));
}

TEST(Experiment, CompositionErrorsNameTheKey) {
  confgate::test::TempDir dir;
  const auto error = [&](const std::string& yaml) {
    return confgate::test::message_of<InputError>([&] { read_experiment_config(dir.write("e.yaml", yaml)); });
  };
  EXPECT_THAT(
      error("experiment:\n  gates:\n    - {id: g, proxies: [nope]}\n"),
      HasSubstr(
          "e.yaml:3: column 'experiment.gates.g.proxies': 'nope' is not in experiment.proxies (area, stability)"));
  EXPECT_THAT(error("experiment:\n  gates:\n    - {id: g, proxies: [area, area]}\n"), HasSubstr("listed twice"));
  EXPECT_THAT(error("experiment:\n  gates:\n    - {id: g, proxies: []}\n    - {id: g, proxies: [area]}\n"),
              HasSubstr("gate id 'g' twice"));
  EXPECT_THAT(error("experiment:\n  gates:\n    - {id: always, proxies: [area]}\n"),
              HasSubstr("'always' means always-execute (no proxies)"));
  EXPECT_THAT(error("experiment:\n  gates:\n    - {id: g, proxies: [], debounce_frames: 0}\n"),
              HasSubstr("experiment.gates.g.debounce_frames"));
  EXPECT_THAT(error("experiment:\n  proxies:\n    a: {tau_area: 0.1}\n"), HasSubstr("experiment.proxies.a.plugin"));
  EXPECT_THAT(error("experiment:\n  calibration: {gate: nope}\n"), HasSubstr("'nope' is not one of the gates' ids"));
  EXPECT_THAT(error("experiment:\n  calibration: {grid: {nope: {points: 4}}}\n"), HasSubstr("not a proxy id"));
  EXPECT_THAT(error("experiment:\n  calibration: {grid: {area: {from: 0.5, to: 0.2}}}\n"),
              HasSubstr("from must not exceed to"));
}

TEST(Experiment, ReadsFailureModels) {
  const auto defaults = default_experiment().perturbations;
  ASSERT_EQ(defaults.size(), 4u);
  EXPECT_EQ(failure_name(defaults[1].kind), "flip");
  EXPECT_EQ(defaults[1].levels, (std::vector<double>{0.05, 0.2, 1.0}));
  confgate::test::TempDir dir;
  const auto c = read_experiment_config(
      dir.write("e.yaml",
                "experiment:\n  perturbations:\n    - {kind: dropout, levels: [0.5, 2], mean_frames: 30}\n"
                "    - {kind: flip, levels: [0.1]}\n"));
  ASSERT_EQ(c.perturbations.size(), 2u);
  EXPECT_EQ(c.perturbations[0].kind, FailureKind::kDropout);
  EXPECT_EQ(c.perturbations[0].levels, (std::vector<double>{0.5, 2.0}));
  EXPECT_EQ(c.perturbations[0].mean_frames, 30.0);
  EXPECT_EQ(c.perturbations[1].mean_frames, 8.0);  // flip's default
  EXPECT_THAT(c.perturbations[1].where, HasSubstr("e.yaml:4"));
  EXPECT_TRUE(read_experiment_config(dir.write("n.yaml", "experiment:\n  perturbations: []\n")).perturbations.empty());
  const auto error = [&](const std::string& yaml) {
    return confgate::test::message_of<InputError>([&] { read_experiment_config(dir.write("e.yaml", yaml)); });
  };
  EXPECT_THAT(error("experiment:\n  perturbations:\n    - {kind: glare, levels: [1]}\n"),
              HasSubstr("'glare' is not one of outlier_burst, flip, dropout, occlusion"));
  EXPECT_THAT(
      error("experiment:\n  perturbations:\n    - {kind: flip, levels: [1]}\n    - {kind: flip, levels: [2]}\n"),
      HasSubstr("e.yaml:4: column 'experiment.perturbations.kind': 'flip' is listed twice"));
  EXPECT_THAT(error("experiment:\n  perturbations:\n    - {kind: flip, levels: [0]}\n"),
              HasSubstr("column 'experiment.perturbations.flip.levels': is 0, outside (0, 30]"));
  EXPECT_THAT(error("experiment:\n  perturbations:\n    - {kind: flip, levels: [1], length: 3}\n"),
              HasSubstr("unknown key"));
  EXPECT_THAT(error("experiment:\n  perturbations:\n    - {kind: flip, levels: [1], mean_frames: .nan}\n"),
              HasSubstr("experiment.perturbations.flip.mean_frames"));
}

TEST(Experiment, ThresholdsFixAnyProxysParameter) {
  confgate::test::TempDir dir;
  const auto c = read_experiment_config(
      dir.write("e.yaml",
                "experiment:\n  thresholds: {innovation.max_nis: 6.635, tau_sigma: 0.5}\n  proxies:\n"
                "    area: {plugin: confgate/AreaProxy}\n"
                "    innovation: {plugin: confgate/InnovationProxy}\n"));
  ASSERT_EQ(c.fixed_parameters.size(), 1u);
  EXPECT_EQ(c.fixed_parameters[0].proxy, "innovation");
  EXPECT_EQ(c.fixed_parameters[0].parameter, "max_nis");
  EXPECT_FALSE(c.tau_area);
  EXPECT_DOUBLE_EQ(*c.tau_sigma, 0.5);
  const auto resolved = resolved_proxies(c);
  ASSERT_EQ(resolved.size(), 2u);
  EXPECT_EQ(resolved[1].parameters.at("max_nis").text, "6.635");
  EXPECT_THAT(resolved[1].parameters.at("max_nis").where, HasSubstr("experiment.thresholds.innovation.max_nis"));
  const auto error = [&](const std::string& yaml) {
    return confgate::test::message_of<InputError>([&] { read_experiment_config(dir.write("e.yaml", yaml)); });
  };
  EXPECT_THAT(error("experiment:\n  thresholds: {border.max: 1}\n"),
              HasSubstr("e.yaml:2: column 'experiment.thresholds.border.max': 'border' is not a proxy id"));
  EXPECT_THAT(error("experiment:\n  thresholds: {max_nis: 1}\n"), HasSubstr("proxy_id.parameter"));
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
  EXPECT_THAT(error("experiment:\n  area_levels: [.inf]\n"),
              HasSubstr("e.yaml:2: column 'experiment.area_levels': is .inf"));
  EXPECT_THAT(error("experiment:\n  thresholds: {tau_area: .nan, tau_sigma: 0.2}\n"),
              HasSubstr("column 'experiment.thresholds.tau_area': is .nan, outside [0, 1] (it must be finite)"));
  EXPECT_THAT(error("experiment:\n  calibration_fraction: 1\n"), HasSubstr("must be below 1"));
  EXPECT_THAT(error("experiment:\n  trials: 3\n  trials: 4\n"),
              HasSubstr("e.yaml:3: column 'experiment.trials': appears twice"));
  EXPECT_THAT(error("experiment:\n  calibration: {rule: best}\n"), HasSubstr("max_exec or knee"));
  EXPECT_THAT(error("experiment:\n  calibration: {policy: mine}\n"), HasSubstr("not one of the policies"));
  EXPECT_THAT(error("experiment:\n  calibration: {mode: together}\n"), HasSubstr("must be staged or joint"));
}
}  // namespace

namespace {
// Every key of the table the reference prints is one the reader takes (see
// NodeConfig.EveryKeyOfTheReferenceIsReadByTheReader).
TEST(Experiment, EveryKeyOfTheReferenceIsReadByTheReader) {
  const auto keys = confgate::evaluation::experiment_config_keys();
  EXPECT_GT(keys.size(), 60u);
  confgate::test::TempDir dir;
  EXPECT_THAT(confgate::test::keys_refused_as_unknown<InputError>(
                  keys, dir.path() / "e.yaml", [](const auto& file) { read_experiment_config(file); }),
              ::testing::IsEmpty());
}

}  // namespace
