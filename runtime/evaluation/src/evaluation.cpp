#include "confgate/evaluation/evaluation.hpp"

#include "confgate/core/text.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include "closed_loop_run.hpp"
#include "confgate/core/gate_builder.hpp"
#include "confgate/core/input_error.hpp"
#include "confgate/core/paths.hpp"
#include "confgate/evaluation/calibration.hpp"
#include "confgate/evaluation/normal_sampler.hpp"
#include "confgate/evaluation/split.hpp"
#include "confgate/evaluation/training_record.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/io/predictor_runner.hpp"
#include "fnv1a.hpp"

namespace confgate::runtime {

namespace {

/// Consecutive rows of one stream within one part (calibration or test).
struct Segment {
  std::vector<sdk::Observation> obs;  // clean features and the clean prediction
  std::vector<double> truth;
  std::vector<std::int64_t> frames;
};

std::vector<Segment> segments(const ReplayInput& in, const std::vector<bool>& mask, bool calibration) {
  std::vector<Segment> out(in.streams.size());
  for (std::size_t r = 0; r < in.rows.size(); ++r) {
    if (mask[r] != calibration) continue;
    Segment& s = out[in.stream_of_row[r]];
    s.obs.push_back(in.rows[r]);
    s.truth.push_back(in.theta_gt[r]);
    s.frames.push_back(in.rows[r].frame);
  }
  out.erase(std::remove_if(out.begin(), out.end(), [](const Segment& s) { return s.obs.empty(); }), out.end());
  return out;
}

const PluginConfig& proxy_config(const std::vector<PluginConfig>& proxies, const std::string& id) {
  for (const auto& p : proxies)
    if (p.id == id) return p;
  throw std::invalid_argument("no proxy '" + id + "' in experiment.proxies");
}

/// The gate as replay and the node would build it, thresholds as chosen.
GateConfig gate_config(const GateSpec& gate, const std::vector<PluginConfig>& proxies, const PluginConfig& policy) {
  GateConfig c;
  for (const auto& id : gate.proxies) c.proxies.push_back(proxy_config(proxies, id));
  c.hold_policy = policy;
  c.hold_policy.id = "hold_policy";
  c.debounce_frames = gate.debounce_frames;
  return c;
}

void set_threshold(std::vector<PluginConfig>& proxies, const ThresholdSetting& t, const char* where) {
  for (auto& p : proxies)
    if (p.id == t.proxy) p.parameters[t.parameter] = ParameterInput{format_double(t.value), where};
}

// Calibration: one engine over the clean segments, metrics pooled.
Metrics run_segments(DecisionEngine& engine, const std::vector<Segment>& segs, std::vector<Decision>& scratch) {
  MetricsAccumulator pooled;
  for (std::size_t s = 0; s < segs.size(); ++s) {
    const auto& obs = segs[s].obs;
    scratch.resize(obs.size());
    engine.reset();
    engine.step_batch(obs, scratch);
    MetricsAccumulator acc;
    for (std::size_t i = 0; i < obs.size(); ++i)
      acc.add(obs[i].theta_hat, segs[s].truth[i], scratch[i].command, scratch[i].action == Action::kExecute);
    pooled.merge(acc);
  }
  return pooled.result();
}

std::vector<double> quantiles(std::vector<double> v, double from, double to, int n) {
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    const double q = from + (to - from) * i / (n - 1);
    const double x =
        v[std::min(v.size() - 1, static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1) + 0.5)))];
    if (out.empty() || x > out.back()) out.push_back(x);
  }
  return out;
}

/// Each proxy's declared threshold, fixed where the config sets it.
std::vector<ThresholdSetting> thresholds_of(PluginLoader& loader, const std::vector<PluginConfig>& proxies) {
  std::vector<ThresholdSetting> out;
  for (const auto& p : proxies) {
    const ClassDescription d = describe_plugin(loader, p);
    for (const auto& spec : d.parameters) {
      if (spec.role != CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_ABOVE &&
          spec.role != CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_BELOW)
        continue;
      ThresholdSetting t{p.id, spec.name, spec.role, 0.0, false};
      const auto given = p.parameters.find(spec.name);
      t.calibrated = given == p.parameters.end();
      const std::string text = t.calibrated ? std::string(spec.default_value) : given->second.text;
      t.value = parse_double(text).value_or(0.0);  // validated by the loader when the proxy is built
      out.push_back(t);
      break;  // one threshold per proxy
    }
  }
  return out;
}

CalibrationResult calibrate(const ExperimentConfig& cfg, PluginLoader& loader, std::vector<PluginConfig>& proxies,
                            const std::vector<Segment>& calib) {
  CalibrationResult out;
  for (const auto& s : calib) out.frames += s.obs.size();
  out.thresholds = thresholds_of(loader, proxies);
  const auto in_gate = [](const GateSpec& g, const std::string& id) {
    return std::find(g.proxies.begin(), g.proxies.end(), id) != g.proxies.end();
  };
  // The calibration gate: as configured, else the one sweeping the most free thresholds.
  const GateSpec* gate = nullptr;
  std::size_t best = 0;
  for (const auto& g : cfg.gates) {
    std::size_t free = 0;
    for (const auto& t : out.thresholds) free += t.calibrated && in_gate(g, t.proxy);
    if (cfg.calibration.gate.empty() ? free > best : g.id == cfg.calibration.gate) {
      gate = &g;
      best = free;
    }
  }
  bool any_free = false;
  for (const auto& t : out.thresholds) any_free |= t.calibrated;
  if (!any_free) {
    out.how = "given explicitly (no calibration)";
    return out;
  }
  for (std::size_t i = 0; i < out.thresholds.size(); ++i) {
    const auto& t = out.thresholds[i];
    if (!t.calibrated) continue;
    if (!gate || !in_gate(*gate, t.proxy))
      throw std::invalid_argument("proxy '" + t.proxy + "' has a free threshold (" + t.parameter +
                                  ") that the calibration gate" + (gate ? " '" + gate->id + "'" : "") +
                                  " does not use: give it a value in experiment.proxies." + t.proxy +
                                  ", or set experiment.calibration.gate to a gate with that proxy");
  }
  out.gate = gate->id;
  for (const auto& id : gate->proxies)  // grid order: the gate's proxy order
    for (std::size_t i = 0; i < out.thresholds.size(); ++i)
      if (out.thresholds[i].proxy == id && out.thresholds[i].calibrated) out.swept.push_back(i);

  const PluginConfig* policy = nullptr;
  for (const auto& p : cfg.policies)
    if (p.id == cfg.calibration.policy) policy = &p;
  if (!policy) throw std::invalid_argument("calibration policy '" + cfg.calibration.policy + "' is not configured");
  std::vector<Decision> scratch;
  {
    auto always = build_engine(loader, gate_config(GateSpec{"always", {}, 1, ""}, proxies, *policy));
    out.always_mae_exec = run_segments(always, calib, scratch).mae_exec;
  }
  // Grid axes from the calibration data itself: quantiles of each proxy's
  // ready values, by default the 30% of frames a pass-at-or-above threshold
  // may gate away, or the upper half for pass-at-or-below.
  std::vector<std::vector<double>> axes;
  std::size_t grid_size = 1;
  for (std::size_t i : out.swept) {
    const ThresholdSetting& t = out.thresholds[i];
    auto proxy = build_proxy(loader, proxy_config(proxies, t.proxy));
    std::vector<double> values;
    for (const auto& s : calib) {
      proxy->reset();
      for (const auto& o : s.obs) {
        const auto v = proxy->evaluate(o);
        if (v.ready && std::isfinite(v.value)) values.push_back(v.value);
      }
    }
    if (values.empty())
      throw std::invalid_argument("proxy '" + t.proxy +
                                  "' gives no ready value on the calibration part (too short for its history?)");
    const bool above = t.role == CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_ABOVE;
    const auto axis_it = cfg.calibration.grid.find(t.proxy);
    const GridAxis axis = axis_it != cfg.calibration.grid.end() ? axis_it->second : GridAxis{};
    axes.push_back(quantiles(values, axis.from.value_or(above ? 0.0 : 0.5), axis.to.value_or(above ? 0.3 : 1.0),
                             axis.points.value_or(cfg.calibration.points)));
    grid_size *= axes.back().size();
    if (grid_size > 1000000)
      throw std::invalid_argument(
          "the calibration grid exceeds 10^6 points: lower experiment.calibration.points or fix thresholds");
  }
  // Every combination, the first swept proxy varying slowest.
  std::vector<std::size_t> index(axes.size(), 0);
  for (std::size_t k = 0; k < grid_size; ++k) {
    GridPoint point;
    std::vector<PluginConfig> trial = proxies;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      ThresholdSetting t = out.thresholds[out.swept[a]];
      t.value = axes[a][index[a]];
      point.thresholds.push_back(t.value);
      set_threshold(trial, t, "calibration grid");
    }
    auto engine = build_engine(loader, gate_config(*gate, trial, *policy));
    const Metrics m = run_segments(engine, calib, scratch);
    point.exec_frac = m.exec_frac.value_or(0.0);
    point.mae_exec = m.mae_exec;
    point.mean_jerk = m.mean_jerk;
    out.grid.push_back(point);
    for (std::size_t a = axes.size(); a-- > 0;) {
      if (++index[a] < axes[a].size()) break;
      index[a] = 0;
    }
  }
  const GridPoint& chosen = select_thresholds(out.grid, cfg.calibration, out.always_mae_exec, out.how);
  for (std::size_t a = 0; a < out.swept.size(); ++a) {
    ThresholdSetting& t = out.thresholds[out.swept[a]];
    t.value = chosen.thresholds[a];
    set_threshold(proxies, t, "calibration");
  }
  return out;
}

/// The calibration gate as a spec: the swept one, else the one with the most proxies.
const GateSpec& reference_gate(const ExperimentConfig& cfg, const CalibrationResult& calibration) {
  const GateSpec* best = &cfg.gates.front();
  for (const auto& g : cfg.gates) {
    if (!calibration.gate.empty() ? g.id == calibration.gate : g.proxies.size() > best->proxies.size()) best = &g;
    if (!calibration.gate.empty() && g.id == calibration.gate) break;
  }
  return *best;
}

PluginConfig with_parameter(PluginConfig p, const std::string& name, double value, const std::string& where) {
  p.parameters[name] = ParameterInput{format_double(value), where};
  return p;
}

std::uint64_t task_seed(std::uint64_t seed, std::uint64_t condition, std::uint64_t level, std::uint64_t trial);

/// Segments with noise of `condition` (1 centroid, 2 area) at `sd` on the
/// features, the predictor re-run on them (when there is one).
void perturb_segments(const std::vector<Segment>& clean, int condition, double sd, NormalSampler& normal,
                      sdk::HeadingPredictor* predictor, std::vector<std::vector<sdk::Observation>>& out,
                      std::vector<sdk::PredictionContext>& features, std::vector<sdk::HeadingEstimate>& headings) {
  out.resize(clean.size());
  for (std::size_t s = 0; s < clean.size(); ++s) {
    out[s] = clean[s].obs;
    if (condition == 0) continue;
    for (auto& o : out[s]) {
      if (condition == 1) {
        o.cx += sd * normal();
        o.cy += sd * normal();
      } else {
        o.area = std::clamp(o.area * (1.0 + sd * normal()), 1e-12, 1.0);
      }
    }
    if (!predictor) continue;
    features.resize(out[s].size());
    headings.resize(out[s].size());
    for (std::size_t i = 0; i < features.size(); ++i) {
      const auto& o = out[s][i];
      features[i] = sdk::PredictionContext{};
      features[i].box = {o.cx, o.cy, o.area, o.aspect_ratio};
      features[i].box_angle = o.box_angle;
      features[i].box_elongation = o.box_elongation;
      features[i].score = o.score;
      features[i].frame = o.frame;
      if (i > 0) features[i].dt = o.stamp - out[s][i - 1].stamp;  // NaN without stamps
    }
    predictor->reset();  // a segment is a track of its own
    try {
      predictor->predict_batch(features, headings);
    } catch (...) {  // a predictor that throws: these frames have no prediction (held), as in a gate
      std::fill(headings.begin(), headings.end(), sdk::HeadingEstimate{});
    }
    for (std::size_t i = 0; i < features.size(); ++i) {
      out[s][i].theta_hat = headings[i].heading;
      out[s][i].heading_sigma = headings[i].sigma;
    }
  }
}

/// Per condition and level, each baseline's parameter: of its values (least
/// smoothing first), the first whose mean jerk on the calibration part,
/// perturbed alike, is at most the reference gate's under the reference policy.
void calibrate_baselines(const ExperimentConfig& cfg, PluginLoader& loader, const std::vector<PluginConfig>& proxies,
                         const std::vector<Segment>& calib, sdk::HeadingPredictor* predictor,
                         ExperimentResult& result) {
  if (cfg.baselines.empty()) return;
  for (const auto& g : cfg.gates)
    if (g.proxies.empty()) {
      result.baseline_gate = g.id;
      break;
    }
  const GateSpec& gate = reference_gate(cfg, result.calibration);
  const PluginConfig* policy = &cfg.policies.back();
  for (const auto& p : cfg.policies)
    if (p.id == cfg.baseline_reference) policy = &p;
  result.baseline_reference = gate.id + " / " + policy->id;
  for (const auto& spec : cfg.baselines) {
    // A default baseline may share its id with a configured policy: rows must stay unambiguous.
    std::string id = spec.policy.id;
    for (const auto& p : cfg.policies)
      if (p.id == id) id = "baseline_" + id;
    result.baselines.push_back({id, spec.policy.class_name, spec.parameter, {}});
  }
  auto reference = build_engine(loader, gate_config(gate, proxies, *policy));
  const GateSpec always{result.baseline_gate, {}, 1, ""};
  std::vector<std::vector<DecisionEngine>> sweeps(cfg.baselines.size());
  for (std::size_t b = 0; b < cfg.baselines.size(); ++b)
    for (double v : cfg.baselines[b].values)
      sweeps[b].push_back(build_engine(
          loader,
          gate_config(always, proxies,
                      with_parameter(cfg.baselines[b].policy, cfg.baselines[b].parameter, v, "baseline grid"))));
  std::vector<std::pair<int, double>> levels{{0, 0.0}};
  for (double l : cfg.centroid_levels) levels.emplace_back(1, l);
  for (double l : cfg.area_levels) levels.emplace_back(2, l);
  static const char* names[] = {"clean", "centroid", "area"};
  std::vector<std::vector<sdk::Observation>> noisy;
  std::vector<sdk::PredictionContext> features;
  std::vector<sdk::HeadingEstimate> headings;
  std::vector<Decision> scratch;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const auto [condition, sd] = levels[l];
    // Its own seed: never one of the test trials' noise.
    NormalSampler normal(task_seed(cfg.seed ^ 0xCA11B4A7E5ULL, static_cast<std::uint64_t>(condition), l, 0));
    perturb_segments(calib, condition, sd, normal, predictor, noisy, features, headings);
    std::vector<Segment> segs = calib;
    for (std::size_t s = 0; s < segs.size(); ++s) segs[s].obs = noisy[s];
    const std::optional<double> target = run_segments(reference, segs, scratch).mean_jerk;
    for (std::size_t b = 0; b < cfg.baselines.size(); ++b) {
      BaselineChoice c{names[condition], sd, cfg.baselines[b].values.back(), std::nullopt, target, false};
      for (std::size_t v = 0; v < sweeps[b].size(); ++v) {
        const Metrics m = run_segments(sweeps[b][v], segs, scratch);
        c.value = cfg.baselines[b].values[v];
        c.calibration_jerk = m.mean_jerk;
        if (!target || (m.mean_jerk && *m.mean_jerk <= *target)) {
          c.matched = true;
          break;
        }
      }
      result.baselines[b].choices.push_back(c);
    }
  }
}

std::uint64_t task_seed(std::uint64_t seed, std::uint64_t condition, std::uint64_t level, std::uint64_t trial) {
  // splitmix64 over the task's coordinates: independent streams per trial.
  std::uint64_t z = seed ^ (condition * 0x9E3779B97F4A7C15ULL) ^ (level << 20) ^ (trial << 40);
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

struct Task {
  int condition;  // 0 clean, 1 centroid, 2 area
  int level_index;
  double level;
  int trial;
};

}  // namespace

ExperimentResult run_experiment(const ExperimentConfig& cfg, PluginLoader& loader,
                                const std::function<void(std::size_t, std::size_t)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  ExperimentResult result;
  const bool default_data = cfg.data.empty();
  const std::filesystem::path data = default_data ? default_dataset() : cfg.data;
  result.data = data.string();
  ReplayInput input = read_replay_input(data, {.require_theta_hat = cfg.predictor.empty()});
  if (!input.has_ground_truth) throw InputError(data, 1, "theta_gt", "is required for evaluation");
  std::string model = cfg.predictor_model;
  if (model.empty() && cfg.predictor == "ann" && default_data)
    model = (data_directory() / "models" / "default_ann.yml").string();
  const bool perturb = !cfg.predictor.empty();
  if (!perturb && (!cfg.centroid_levels.empty() || !cfg.area_levels.empty()))
    throw std::invalid_argument(
        "perturbed conditions re-run the predictor on perturbed features: configure "
        "experiment.predictor, or set centroid_levels and area_levels to []");
  PluginPtr<sdk::HeadingPredictor> predictor;  // the calibration's (perturbed baselines re-predict)
  if (perturb) {
    predictor = load_predictor(loader, cfg.predictor, model, cfg.predictor_params);
    StreamPredictors predictors(predictor_factory(loader, cfg.predictor, model, cfg.predictor_params));
    predictors.predict_into(input);
    const auto unknown = std::count(input.no_heading.begin(), input.no_heading.end(), std::uint8_t{1});
    if (unknown > 0)
      throw std::invalid_argument("experiment.predictor '" + cfg.predictor + "' cannot know the heading of " +
                                  std::to_string(unknown) +
                                  " rows (NaN): this protocol needs a heading on every frame (for predictors "
                                  "that may abstain, see confgate eval --dut's heading table)");
  }
  const std::vector<bool> mask = calibration_mask(input, cfg.calibration_fraction);
  const std::vector<Segment> calib = segments(input, mask, true), test = segments(input, mask, false);
  for (const auto& s : calib) result.calibration_frames += s.obs.size();
  for (const auto& s : test) result.test_frames += s.obs.size();
  result.streams = input.streams.size();
  if (result.test_frames == 0 || result.calibration_frames == 0)
    throw std::invalid_argument("both the calibration and the test part need frames; check calibration_fraction");
  std::vector<PluginConfig> proxies = resolved_proxies(cfg);
  result.calibration = calibrate(cfg, loader, proxies, calib);
  calibrate_baselines(cfg, loader, proxies, calib, predictor.get(), result);
  {
    // Which rows trained the predictor: none of them should be calibrated or tested on.
    TrainingOverlap& t = result.training;
    t.predictor = cfg.predictor;
    t.model = perturb ? model : "";
    const TrainingRecord record = perturb && !model.empty() ? read_training_record(model) : TrainingRecord{};
    if (!record.problem.empty())
      throw std::invalid_argument("model " + model + ": " + record.problem +
                                  "; whether it was trained on the evaluated rows cannot be checked (train it "
                                  "again with `confgate train`)");
    t.known = record.known;
    t.data = record.data;
    t.rows = record.rows;
    if (record.known) {
      std::vector<std::size_t> calibration_rows, test_rows;
      for (std::size_t r = 0; r < input.rows.size(); ++r) (mask[r] ? calibration_rows : test_rows).push_back(r);
      t.calibration = overlapping_rows(record, input, calibration_rows);
      t.test = overlapping_rows(record, input, test_rows);
    }
  }
  for (const auto& g : cfg.gates) {
    result.gates.push_back(g.id);
    result.gate_proxies.emplace_back(g.id, g.proxies);
  }
  for (const auto& p : cfg.policies) result.policies.push_back(p.id);
  if (result.gates.empty() || result.policies.empty())
    throw std::invalid_argument("an experiment needs a gate and a policy");
  result.series_gate = result.calibration.gate.empty() ? result.gates.back() : result.calibration.gate;

  std::vector<Task> tasks{{0, 0, 0.0, 0}};
  for (std::size_t l = 0; l < cfg.centroid_levels.size(); ++l)
    for (int t = 0; t < cfg.trials; ++t) tasks.push_back({1, static_cast<int>(l), cfg.centroid_levels[l], t});
  for (std::size_t l = 0; l < cfg.area_levels.size(); ++l)
    for (int t = 0; t < cfg.trials; ++t) tasks.push_back({2, static_cast<int>(l), cfg.area_levels[l], t});

  const auto& gates = result.gates;
  const std::size_t G = gates.size(), P = cfg.policies.size(), B = result.baselines.size(), C = G * P + B;
  std::vector<Metrics> metrics(tasks.size() * C);  // [task][gate][policy], then [task][baseline]
  // Per task and gate: a hash of its actions, to find gates that decide alike.
  std::vector<std::uint64_t> decision_hash(tasks.size() * G, kFnv1aBasis);
  result.activity.resize(proxies.size());
  for (std::size_t j = 0; j < proxies.size(); ++j) result.activity[j].proxy = proxies[j].id;

  // Time series: the series gate, first test segment, clean and the noisiest centroid trial 0.
  const std::size_t series_len = std::min<std::size_t>(600, test.front().obs.size());
  const auto wants_series = [&](const Task& t) {
    return t.trial == 0 && (t.condition == 0 ||
                            (t.condition == 1 && t.level_index + 1 == static_cast<int>(cfg.centroid_levels.size())));
  };
  std::mutex series_mutex;

  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, tasks.size()));
  result.threads = threads;
  // Each worker owns one engine per gate x policy, built like replay's: the
  // same plugins and the same DecisionEngine, nothing re-implemented here.
  // Each proxy judges a trial's frames once (DecisionEngine::judge_batch);
  // every engine then decides on those verdicts (decide_batch).
  struct Worker {
    PluginPtr<sdk::HeadingPredictor> predictor;
    std::vector<PluginPtr<sdk::ReliabilityProxy>> judges;  // one per configured proxy
    std::vector<DecisionEngine> engines;                   // [gate][policy]
    std::vector<DecisionEngine> baselines;                 // always-execute + each baseline filter
  };
  std::vector<std::vector<std::size_t>> gate_columns;  // per gate: indices into judges
  for (const auto& g : cfg.gates) {
    gate_columns.emplace_back();
    for (const auto& id : g.proxies)
      for (std::size_t j = 0; j < proxies.size(); ++j)
        if (proxies[j].id == id) gate_columns.back().push_back(j);
  }
  const std::size_t levels = 1 + cfg.centroid_levels.size() + cfg.area_levels.size();
  // The closed loop: every gate x policy and every baseline, in the simulator.
  ClosedLoopPlan plan;
  const bool closed_loop = cfg.closed_loop.enabled.value_or(default_data) && perturb;
  if (closed_loop) {
    plan.settings = cfg.closed_loop;
    plan.seed = cfg.seed;
    plan.levels.emplace_back(0, 0.0);
    for (double l : cfg.centroid_levels) plan.levels.emplace_back(1, l);
    for (double l : cfg.area_levels) plan.levels.emplace_back(2, l);
    for (const auto& g : cfg.gates)
      for (const auto& p : cfg.policies) plan.names.emplace_back(g.id, p.id);
    for (const auto& b : result.baselines) plan.names.emplace_back(result.baseline_gate, b.id);
    plan.config_of = [&cfg, &proxies, &result, P](std::size_t k, std::size_t slot) {
      const std::size_t GP = cfg.gates.size() * P;
      if (k < GP) return gate_config(cfg.gates[k / P], proxies, cfg.policies[k % P]);
      const std::size_t b = k - GP;
      return gate_config(GateSpec{result.baseline_gate, {}, 1, ""}, proxies,
                         with_parameter(cfg.baselines[b].policy, result.baselines[b].parameter,
                                        result.baselines[b].choices[slot].value, "baseline (calibrated)"));
    };
    plan.predictor = cfg.predictor;
    plan.model = model;
    plan.predictor_params = cfg.predictor_params;
    plan.sim.scenario = "tour";  // the embedded evaluation sequence's
    plan.trajectory_slot = cfg.centroid_levels.empty() ? 0 : cfg.centroid_levels.size();
    plan.sim.frames = 12000;
  } else {
    result.closed_loop.note =
        !perturb ? "skipped: it re-runs the predictor on what the camera sees; configure experiment.predictor"
                 : "off (experiment.closed_loop.enabled; on by default for the embedded default data)";
  }
  const std::size_t total_tasks = tasks.size() + (closed_loop ? closed_loop_tasks(plan) : 0);
  const auto slot_of = [&](const Task& t) -> std::size_t {
    return t.condition == 0   ? 0
           : t.condition == 1 ? 1 + static_cast<std::size_t>(t.level_index)
                              : 1 + cfg.centroid_levels.size() + static_cast<std::size_t>(t.level_index);
  };
  std::vector<Worker> workers(threads);
  for (auto& w : workers) {  // plugins are created here, outside the threads
    if (perturb) w.predictor = load_predictor(loader, cfg.predictor, model, cfg.predictor_params);
    for (const auto& p : proxies) w.judges.push_back(build_proxy(loader, p));
    for (const auto& g : cfg.gates)
      for (const auto& p : cfg.policies) w.engines.push_back(build_engine(loader, gate_config(g, proxies, p)));
    for (std::size_t slot = 0; slot < levels; ++slot)  // [level slot][baseline]: parameters differ by level
      for (std::size_t b = 0; b < B; ++b)
        w.baselines.push_back(build_engine(
            loader, gate_config(GateSpec{result.baseline_gate, {}, 1, ""}, proxies,
                                with_parameter(cfg.baselines[b].policy, result.baselines[b].parameter,
                                               result.baselines[b].choices[slot].value, "baseline (calibrated)"))));
  }

  std::atomic<std::size_t> next{0}, done{0};
  const auto work = [&](Worker& w) {
    std::vector<std::vector<sdk::Observation>> perturbed(test.size());
    std::vector<sdk::PredictionContext> features;
    std::vector<sdk::HeadingEstimate> headings;
    std::vector<Decision> scratch;
    std::vector<std::vector<sdk::ProxyVerdict>> verdicts(w.judges.size());
    std::vector<const sdk::ProxyVerdict*> columns;
    for (std::size_t k; (k = next.fetch_add(1)) < tasks.size();) {
      const Task& task = tasks[k];
      NormalSampler normal(task_seed(cfg.seed, static_cast<std::uint64_t>(task.condition),
                                     static_cast<std::uint64_t>(task.level_index),
                                     static_cast<std::uint64_t>(task.trial)));
      perturb_segments(test, task.condition, task.level, normal, w.predictor.get(), perturbed, features, headings);
      const bool series = wants_series(task);
      TimeSeries ts;
      std::vector<MetricsAccumulator> acc(C);
      for (std::size_t s = 0; s < test.size(); ++s) {
        const auto& obs = perturbed[s];
        const std::size_t n = obs.size();
        scratch.resize(n);
        for (std::size_t j = 0; j < w.judges.size(); ++j) {
          verdicts[j].resize(n);
          w.judges[j]->reset();
          DecisionEngine::judge_batch(*w.judges[j], obs, verdicts[j]);
          if (task.condition != 0) continue;
          ProxyActivity& a = result.activity[j];  // one clean task: one writer
          a.frames += n;
          for (const auto& v : verdicts[j]) {
            a.ready += v.ready;
            a.failed += v.ready && !v.pass;
          }
        }
        for (std::size_t g = 0; g < G; ++g) {
          columns.clear();
          for (std::size_t j : gate_columns[g]) columns.push_back(verdicts[j].data());
          for (std::size_t p = 0; p < P; ++p) {
            DecisionEngine& engine = w.engines[g * P + p];
            engine.reset();
            engine.decide_batch(obs, columns, scratch);
            if (p == 0) {  // a gate's actions do not depend on the policy
              std::uint64_t& h = decision_hash[k * G + g];
              for (std::size_t i = 0; i < n; ++i) h = fnv1a(h, static_cast<unsigned char>(scratch[i].action));
            }
            MetricsAccumulator& m = acc[g * P + p];
            MetricsAccumulator stream;
            for (std::size_t i = 0; i < n; ++i)
              stream.add(obs[i].theta_hat, test[s].truth[i], scratch[i].command, scratch[i].action == Action::kExecute);
            m.merge(stream);
            if (!(series && s == 0 && gates[g] == result.series_gate)) continue;
            if (ts.frame.empty()) {
              ts.condition = task.condition == 0 ? "clean" : "centroid";
              ts.level = task.level;
              for (std::size_t i = 0; i < series_len; ++i) {
                ts.frame.push_back(test.front().frames[i]);
                ts.theta_gt.push_back(test.front().truth[i]);
                ts.theta_hat.push_back(obs[i].theta_hat);
                ts.hold.push_back(scratch[i].action == Action::kHold);
              }
            }
            ts.command.emplace_back();
            for (std::size_t i = 0; i < series_len; ++i) ts.command.back().push_back(scratch[i].command);
          }
        }
        for (std::size_t b = 0; b < B; ++b) {
          DecisionEngine& engine = w.baselines[slot_of(task) * B + b];
          engine.reset();
          engine.decide_batch(obs, {}, scratch);
          MetricsAccumulator stream;
          for (std::size_t i = 0; i < n; ++i)
            stream.add(obs[i].theta_hat, test[s].truth[i], scratch[i].command, scratch[i].action == Action::kExecute);
          acc[G * P + b].merge(stream);
        }
      }
      for (std::size_t j = 0; j < C; ++j) metrics[k * C + j] = acc[j].result();
      if (series) {
        std::lock_guard lock(series_mutex);
        result.series.push_back(std::move(ts));
      }
      const std::size_t finished = done.fetch_add(1) + 1;
      if (progress) progress(finished, total_tasks);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < threads; ++i) pool.emplace_back(work, std::ref(workers[i]));
  work(workers[0]);
  for (auto& t : pool) t.join();
  std::sort(result.series.begin(), result.series.end(),
            [](const TimeSeries& a, const TimeSeries& b) { return a.level < b.level; });

  // Aggregate trials of each (condition, level, gate, policy).
  std::map<std::tuple<int, int>, std::vector<std::size_t>> by_level;
  for (std::size_t k = 0; k < tasks.size(); ++k) by_level[{tasks[k].condition, tasks[k].level_index}].push_back(k);
  static const char* condition_names[] = {"clean", "centroid", "area"};
  const auto add_row = [&](const std::vector<std::size_t>& ks, int condition, const std::string& gate,
                           const std::string& policy, std::size_t column) {
    ResultRow row;
    row.condition = condition_names[condition];
    row.level = tasks[ks.front()].level;
    row.gate = gate;
    row.policy = policy;
    row.trials = static_cast<int>(ks.size());
    std::vector<std::optional<double>> v[6];
    for (std::size_t k : ks) {
      const Metrics& m = metrics[k * C + column];
      v[0].push_back(m.exec_frac);
      v[1].push_back(m.mae_exec);
      v[2].push_back(m.mae_issued);
      v[3].push_back(m.mean_jerk);
      v[4].push_back(m.mae_pred);
      v[5].push_back(m.rmse_pred);
    }
    row.exec_frac = summarize(v[0]);
    row.mae_exec = summarize(v[1]);
    row.mae_issued = summarize(v[2]);
    row.mean_jerk = summarize(v[3]);
    row.mae_pred = summarize(v[4]);
    row.rmse_pred = summarize(v[5]);
    result.rows.push_back(row);
  };
  for (const auto& [key, ks] : by_level) {
    for (std::size_t g = 0; g < G; ++g)
      for (std::size_t p = 0; p < P; ++p) add_row(ks, std::get<0>(key), gates[g], cfg.policies[p].id, g * P + p);
    for (std::size_t b = 0; b < B; ++b)
      add_row(ks, std::get<0>(key), result.baseline_gate, result.baselines[b].id, G * P + b);
  }
  // Gates whose actions agree on every test run (clean, every level, every trial).
  std::vector<bool> grouped(G, false);
  for (std::size_t a = 0; a < G; ++a) {
    if (grouped[a]) continue;
    std::vector<std::string> group{gates[a]};
    for (std::size_t b = a + 1; b < G; ++b) {
      bool same = true;
      for (std::size_t k = 0; k < tasks.size() && same; ++k)
        same = decision_hash[k * G + a] == decision_hash[k * G + b];
      if (same) {
        grouped[b] = true;
        group.push_back(gates[b]);
      }
    }
    if (group.size() > 1) result.identical_gates.push_back(group);
  }
  if (closed_loop) {
    result.closed_loop = run_closed_loop(plan, loader, [&](std::size_t d) {
      if (progress) progress(tasks.size() + d, total_tasks);
    });
    result.closed_loop.trajectory_condition =
        plan.trajectory_slot == 0 ? "clean" : "centroid " + format_double(cfg.centroid_levels.back());
    result.closed_loop.note = "simulated tour, " + std::to_string(cfg.closed_loop.trials) + " trials of " +
                              format_double(cfg.closed_loop.duration_s) + " s per condition and level";
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace confgate::runtime
