#include "confgate/evaluation/evaluation.hpp"
#include "confgate/presets/paper_gate.hpp"

#include "confgate/core/text.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <random>
#include <stdexcept>
#include <thread>

#include "closed_loop_run.hpp"
#include "confgate/core/features.hpp"
#include "confgate/core/gate_builder.hpp"
#include "confgate/core/input_error.hpp"
#include "confgate/core/paths.hpp"
#include "confgate/evaluation/calibration.hpp"
#include "confgate/evaluation/failure_models.hpp"
#include "confgate/evaluation/normal_sampler.hpp"
#include "confgate/evaluation/risk_validity.hpp"
#include "confgate/evaluation/split.hpp"
#include "confgate/evaluation/training_record.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/io/output_file.hpp"
#include "confgate/io/predictor_runner.hpp"
#include "fnv1a.hpp"
#include "gated_stream.hpp"

namespace confgate::evaluation {

using namespace confgate::core;
using namespace confgate::io;
using namespace confgate::presets;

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
/// Executed frames more than error_deg off, counted two ways: every one
/// (frames, errors) and the first executed frame of each block of
/// block_frames consecutive frames of a stream (blocks, block_errors).
struct RiskCounts {
  std::size_t frames = 0, errors = 0, blocks = 0, block_errors = 0;
};

Metrics run_segments(GateCore& gate, const std::vector<Segment>& segs, std::vector<Decision>& scratch,
                     const RiskSettings* risk = nullptr, RiskCounts* counts = nullptr) {
  MetricsAccumulator pooled;
  GatedStream stream;
  for (std::size_t s = 0; s < segs.size(); ++s) {
    const auto& obs = segs[s].obs;
    scratch.resize(obs.size());
    stream.load(obs);
    stream.run(gate, scratch);
    MetricsAccumulator acc;
    std::size_t counted_block = std::numeric_limits<std::size_t>::max();
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const bool executed = scratch[i].action == Action::kExecute;
      acc.add(obs[i].theta_hat, segs[s].truth[i], scratch[i].command, executed);
      if (!risk || !executed) continue;
      const bool miss = std::fabs(sdk::wrap_deg(scratch[i].command - segs[s].truth[i])) > risk->error_deg;
      ++counts->frames;
      counts->errors += miss ? 1 : 0;
      const std::size_t block = i / static_cast<std::size_t>(risk->block_frames);
      if (block == counted_block) continue;
      counted_block = block;
      ++counts->blocks;
      counts->block_errors += miss ? 1 : 0;
    }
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
      ThresholdSetting t{p.id, spec.name, spec.role, 0.0, false, spec.min_value, spec.max_value, {}};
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

/// One gate's sweep: the thresholds `out.swept` (indices into
/// thresholds) over a grid on `gate`, every other threshold as it is in
/// `proxies`; the chosen values are set in thresholds and in `proxies`.
struct Stage {
  std::string gate;
  std::vector<std::size_t> swept;
  std::vector<GridPoint> grid;
  std::string how;
  std::optional<RiskCertificate> risk;
};

void calibrate_on_gate(const ExperimentConfig& cfg, PluginLoader& loader, std::vector<PluginConfig>& proxies,
                       const std::vector<Segment>& calib, const GateSpec* gate, const PluginConfig* policy,
                       const std::optional<double>& always_mae_exec, std::vector<ThresholdSetting>& thresholds,
                       Stage& out) {
  std::vector<Decision> scratch;
  // Grid axes from the calibration data itself: quantiles of each proxy's
  // ready values, by default the 30% of frames a pass-at-or-above threshold
  // may gate away, or the upper half for pass-at-or-below.
  std::vector<std::vector<double>> axes;
  std::size_t grid_size = 1;
  for (std::size_t i : out.swept) {
    const ThresholdSetting& t = thresholds[i];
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
    // A risk certificate may need thresholds far stricter than the Pareto
    // rule's: its default axes span every value of the proxy.
    const bool risk = cfg.calibration.method == "risk";
    axes.push_back(quantiles(values, axis.from.value_or(above || risk ? 0.0 : 0.5),
                             axis.to.value_or(above && !risk ? 0.3 : 1.0),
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
      ThresholdSetting t = thresholds[out.swept[a]];
      t.value = axes[a][index[a]];
      point.thresholds.push_back(t.value);
      set_threshold(trial, t, "calibration grid");
    }
    GateCore engine = evaluation_gate(build_engine(loader, gate_config(*gate, trial, *policy)));
    const bool risk = cfg.calibration.method == "risk";
    RiskCounts counts;
    const Metrics m = run_segments(engine, calib, scratch, risk ? &cfg.calibration.risk : nullptr, &counts);
    point.risk_blocks = counts.blocks;
    point.risk_errors = counts.block_errors;
    point.exec_frac = m.exec_frac.value_or(0.0);
    point.mae_exec = m.mae_exec;
    point.mean_jerk = m.mean_jerk;
    out.grid.push_back(point);
    for (std::size_t a = axes.size(); a-- > 0;) {
      if (++index[a] < axes[a].size()) break;
      index[a] = 0;
    }
  }
  if (cfg.calibration.method == "risk") {
    const RiskSettings& r = cfg.calibration.risk;
    RiskCertificate certificate;
    certificate.error_deg = r.error_deg;
    certificate.alpha = r.alpha;
    certificate.delta = r.delta;
    certificate.block_frames = r.block_frames;
    // The path tested, fixed without looking at errors: the last swept
    // threshold (the calibration gate's last proxy, the paper's stability)
    // from its strictest grid value to its loosest, every other swept
    // threshold at its loosest (path: last, the default), or every threshold
    // moving together, the i-th of T steps on each axis (path: diagonal).
    std::size_t steps = 1;
    for (const auto& axis : axes) steps = std::max(steps, axis.size());
    if (r.path == "last") steps = axes.back().size();
    std::vector<std::size_t> path;
    for (std::size_t t = 0; t < steps; ++t) {
      std::size_t k = 0;
      for (std::size_t a = 0; a < axes.size(); ++a) {
        const std::size_t n = axes[a].size();
        std::size_t loose_step = n - 1;
        if (r.path == "diagonal" || a + 1 == axes.size())
          loose_step = steps > 1
                           ? static_cast<std::size_t>(std::lround(static_cast<double>(t) * static_cast<double>(n - 1) /
                                                                  static_cast<double>(steps - 1)))
                           : n - 1;
        // Pass-at-or-above: a higher threshold is stricter; pass-at-or-below: a lower one.
        const bool above = thresholds[out.swept[a]].role == CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_ABOVE;
        const std::size_t on_axis = above ? n - 1 - loose_step : loose_step;
        k = k * n + on_axis;  // the first swept proxy varies slowest
      }
      if (path.empty() || path.back() != k) path.push_back(k);
    }
    const GridPoint* certified = select_risk_certified(out.grid, path, r.alpha, r.delta, out.how);
    for (std::size_t a = 0; a < out.swept.size(); ++a) {
      ThresholdSetting& t = thresholds[out.swept[a]];
      // Nothing certified: thresholds no frame passes (the parameter's bound on the far side).
      const bool above = t.role == CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_ABOVE;
      const double never = above ? (std::isfinite(t.max_value) ? t.max_value : 1e300)
                                 : (std::isfinite(t.min_value) ? t.min_value : -1e300);
      t.value = certified ? certified->thresholds[a] : never;
      set_threshold(proxies, t, certified ? "calibration (risk certified)" : "calibration (nothing certified)");
    }
    if (certified) {
      certificate.certified = true;
      certificate.calibration_blocks = certified->risk_blocks;
      certificate.calibration_errors = certified->risk_errors;
      certificate.p_value = certified->p_value;
      certificate.bound = risk_upper_bound(certified->risk_errors, certified->risk_blocks, r.delta);
    }
    out.risk = certificate;
    return;
  }
  const GridPoint& chosen = select_thresholds(out.grid, cfg.calibration, always_mae_exec, out.how);
  for (std::size_t a = 0; a < out.swept.size(); ++a) {
    ThresholdSetting& t = thresholds[out.swept[a]];
    t.value = chosen.thresholds[a];
    set_threshold(proxies, t, "calibration");
  }
}

CalibrationResult calibrate(const ExperimentConfig& cfg, PluginLoader& loader, std::vector<PluginConfig>& proxies,
                            const std::vector<Segment>& calib) {
  CalibrationResult out;
  for (const auto& s : calib) out.frames += s.obs.size();
  out.thresholds = thresholds_of(loader, proxies);
  const auto free_in = [&](const GateSpec& g) {
    std::vector<std::size_t> swept;  // grid order: the gate's proxy order
    for (const auto& id : g.proxies)
      for (std::size_t i = 0; i < out.thresholds.size(); ++i)
        if (out.thresholds[i].proxy == id && out.thresholds[i].calibrated && out.thresholds[i].calibrated_on.empty())
          swept.push_back(i);
    return swept;
  };
  const GateSpec* named = nullptr;
  for (const auto& g : cfg.gates)
    if (g.id == cfg.calibration.gate) named = &g;
  // The gate sweeping the most free thresholds.
  const GateSpec* widest = nullptr;
  for (const auto& g : cfg.gates)
    if (!free_in(g).empty() && (!widest || free_in(g).size() > free_in(*widest).size())) widest = &g;
  bool any_free = false;
  for (const auto& t : out.thresholds) any_free |= t.calibrated;
  if (!any_free) {
    out.how = "given explicitly (no calibration)";
    return out;
  }
  const PluginConfig* policy = nullptr;
  for (const auto& p : cfg.policies)
    if (p.id == cfg.calibration.policy) policy = &p;
  if (!policy) throw std::invalid_argument("calibration policy '" + cfg.calibration.policy + "' is not configured");
  {
    std::vector<Decision> scratch;
    GateCore always =
        evaluation_gate(build_engine(loader, gate_config(GateSpec{"always", {}, 1, ""}, proxies, *policy)));
    out.always_mae_exec = run_segments(always, calib, scratch).mae_exec;
  }
  // joint: one gate sweeps every free threshold. staged (the default): the
  // paper's two thresholds on the paper's full gate (one AreaProxy and one
  // StabilityProxy, whatever else the experiment holds), then each other
  // gate's still-free thresholds on that gate with the others fixed.
  std::vector<const GateSpec*> order;
  if (cfg.calibration.mode == "joint") {
    order.push_back(named ? named : widest);
  } else {
    for (const auto& g : cfg.gates) {
      std::size_t area = 0, stability = 0;
      for (const auto& id : g.proxies)
        for (const auto& p : proxies)
          if (p.id == id) {
            area += p.class_name == kAreaProxyClass;
            stability += p.class_name == kStabilityProxyClass;
          }
      if (area == 1 && stability == 1 && g.proxies.size() == 2 && !free_in(g).empty()) {
        order.push_back(&g);
        break;
      }
    }
    if (named && (order.empty() || order.front() != named)) order.push_back(named);
    if (order.empty() && widest) order.push_back(widest);
    for (const auto& g : cfg.gates)
      if (std::find(order.begin(), order.end(), &g) == order.end()) order.push_back(&g);
  }
  for (const GateSpec* gate : order) {
    if (!gate) continue;
    Stage stage;
    stage.gate = gate->id;
    stage.swept = free_in(*gate);
    if (stage.swept.empty()) continue;
    calibrate_on_gate(cfg, loader, proxies, calib, gate, policy, out.always_mae_exec, out.thresholds, stage);
    for (std::size_t i : stage.swept) out.thresholds[i].calibrated_on = gate->id;
    if (out.gate.empty()) {
      out.gate = stage.gate;
      out.swept = stage.swept;
      out.grid = std::move(stage.grid);
      out.how = stage.how;
      out.risk = stage.risk;
    } else {
      out.stages.push_back({stage.gate, stage.swept, stage.grid.size(), stage.how, stage.risk});
    }
  }
  for (const auto& t : out.thresholds)
    if (t.calibrated && t.calibrated_on.empty())
      throw std::invalid_argument(
          "proxy '" + t.proxy + "' has a free threshold (" + t.parameter + ") that " +
          (cfg.calibration.mode == "joint"
               ? "the calibration gate" + (out.gate.empty() ? "" : " '" + out.gate + "'") + " does not use"
               : std::string("no gate uses")) +
          ": give it a value in experiment.proxies." + t.proxy + " or experiment.thresholds, or " +
          (cfg.calibration.mode == "joint" ? "set experiment.calibration.gate to a gate with that proxy"
                                           : "add a gate with that proxy"));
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

/// Conditions: 0 clean, 1 centroid, 2 area, then kFirstFailureCondition + FailureKind.
constexpr int kFirstFailureCondition = 3;

std::string condition_name(int condition) {
  static const char* names[] = {"clean", "centroid", "area"};
  if (condition < kFirstFailureCondition) return names[condition];
  return std::string(failure_name(static_cast<FailureKind>(condition - kFirstFailureCondition)));
}

/// One condition at one level: Gaussian noise (centroid, area) at `level`,
/// or a failure model's bursts at `level` per second.
struct Perturbation {
  int condition = 0;
  double level = 0;
  const FailureModel* failure = nullptr;
};

/// Every condition and level of the experiment, in a fixed order (its
/// "slots"): clean, the centroid levels, the area levels, each failure
/// model's levels.
std::vector<Perturbation> perturbation_slots(const ExperimentConfig& cfg) {
  std::vector<Perturbation> out{{0, 0.0, nullptr}};
  for (double l : cfg.centroid_levels) out.push_back({1, l, nullptr});
  for (double l : cfg.area_levels) out.push_back({2, l, nullptr});
  for (const auto& m : cfg.perturbations)
    for (double l : m.levels) out.push_back({kFirstFailureCondition + static_cast<int>(m.kind), l, &m});
  return out;
}

/// Segments perturbed by `p` (Gaussian noise from `normal`, or a failure
/// model's bursts from `seed`), the predictor re-run on them (when there is
/// one) on every frame that still has a detection.
void perturb_segments(const std::vector<Segment>& clean, const Perturbation& p, NormalSampler& normal,
                      std::uint64_t seed, sdk::HeadingPredictor* predictor,
                      std::vector<std::vector<sdk::Observation>>& out, std::vector<sdk::PredictionContext>& features,
                      std::vector<sdk::HeadingEstimate>& headings) {
  out.resize(clean.size());
  std::vector<FrameFault> marks;
  std::vector<std::size_t> seen;  // frames the predictor sees
  for (std::size_t s = 0; s < clean.size(); ++s) {
    out[s] = clean[s].obs;
    if (p.condition == 0) continue;
    const double sd = p.level;
    if (p.failure) {
      inject_before_prediction(*p.failure, p.level, frames_per_second(out[s]), seed ^ (0x9E3779B97F4A7C15ULL * (s + 1)),
                               out[s], marks);
    } else {
      for (auto& o : out[s]) {
        if (p.condition == 1) {
          o.cx += sd * normal();
          o.cy += sd * normal();
        } else {
          o.area = std::clamp(o.area * (1.0 + sd * normal()), 1e-12, 1.0);
        }
      }
    }
    if (!predictor) {
      if (p.failure) inject_after_prediction(out[s], marks);
      continue;
    }
    seen.clear();
    for (std::size_t i = 0; i < out[s].size(); ++i)
      if (!p.failure || marks[i] != FrameFault::kDropped) seen.push_back(i);
    features.resize(seen.size());
    headings.resize(seen.size());
    for (std::size_t k = 0; k < seen.size(); ++k) {
      const std::size_t i = seen[k];
      const auto& o = out[s][i];
      features[k] = sdk::PredictionContext{};
      features[k].box = {o.cx, o.cy, o.area, o.aspect_ratio};
      features[k].box_angle = o.box_angle;
      features[k].box_elongation = o.box_elongation;
      features[k].score = o.score;
      features[k].frame = o.frame;
      if (k > 0) features[k].dt = o.stamp - out[s][seen[k - 1]].stamp;  // NaN without stamps
    }
    predictor->reset();  // a segment is a track of its own
    try {
      predictor->predict_batch(features, headings);
    } catch (...) {  // a predictor that throws: these frames have no prediction (held), as in a gate
      std::fill(headings.begin(), headings.end(), sdk::HeadingEstimate{});
    }
    for (std::size_t k = 0; k < seen.size(); ++k) {
      out[s][seen[k]].theta_hat = headings[k].heading;
      out[s][seen[k]].heading_sigma = headings[k].sigma;
    }
    if (p.failure) inject_after_prediction(out[s], marks);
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
  GateCore reference = evaluation_gate(build_engine(loader, gate_config(gate, proxies, *policy)));
  const GateSpec always{result.baseline_gate, {}, 1, ""};
  std::vector<std::vector<GateCore>> sweeps(cfg.baselines.size());
  for (std::size_t b = 0; b < cfg.baselines.size(); ++b)
    for (double v : cfg.baselines[b].values)
      sweeps[b].push_back(evaluation_gate(build_engine(
          loader,
          gate_config(always, proxies,
                      with_parameter(cfg.baselines[b].policy, cfg.baselines[b].parameter, v, "baseline grid")))));
  const std::vector<Perturbation> levels = perturbation_slots(cfg);
  std::vector<std::vector<sdk::Observation>> noisy;
  std::vector<sdk::PredictionContext> features;
  std::vector<sdk::HeadingEstimate> headings;
  std::vector<Decision> scratch;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const int condition = levels[l].condition;
    const double sd = levels[l].level;
    // Its own seed: never one of the test trials' noise.
    const std::uint64_t seed = task_seed(cfg.seed ^ 0xCA11B4A7E5ULL, static_cast<std::uint64_t>(condition), l, 0);
    NormalSampler normal(seed);
    perturb_segments(calib, levels[l], normal, seed, predictor, noisy, features, headings);
    std::vector<Segment> segs = calib;
    for (std::size_t s = 0; s < segs.size(); ++s) segs[s].obs = noisy[s];
    const std::optional<double> target = run_segments(reference, segs, scratch).mean_jerk;
    for (std::size_t b = 0; b < cfg.baselines.size(); ++b) {
      BaselineChoice c{condition_name(condition), sd, cfg.baselines[b].values.back(), std::nullopt, target, false};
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

/// |error| of each issued (finite) command against the truth.
void add_issued_errors(const std::vector<double>& truth, const std::vector<Decision>& decisions,
                       std::vector<double>& out) {
  for (std::size_t i = 0; i < truth.size() && i < decisions.size(); ++i)
    if (std::isfinite(decisions[i].command) && !std::isnan(truth[i]))
      out.push_back(sdk::angular_error_deg(truth[i], decisions[i].command));
}

/// The q-quantile (nearest rank) of `v`, reordered in place.
std::optional<double> quantile_of(std::vector<double>& v, double q) {
  if (v.empty()) return std::nullopt;
  const std::size_t rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  const auto nth = v.begin() + static_cast<std::ptrdiff_t>(std::clamp<std::size_t>(rank, 1, v.size()) - 1);
  std::nth_element(v.begin(), nth, v.end());
  return *nth;
}

struct Task {
  int condition;  // 0 clean, 1 centroid, 2 area, kFirstFailureCondition + FailureKind
  int level_index;
  double level;
  int trial;
  std::size_t slot = 0;  // index into perturbation_slots()
};

}  // namespace

ExperimentResult run_experiment(const ExperimentConfig& cfg, PluginLoader& loader,
                                const std::function<void(std::size_t, std::size_t)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  ExperimentResult result;
  const bool default_data = cfg.data.empty();
  const std::filesystem::path data = default_data ? default_dataset() : cfg.data;
  const bool two_files = !cfg.test_data.empty();
  result.data = two_files ? data.string() + " (calibration) + " + cfg.test_data.string() + " (test)" : data.string();
  const auto read_input = [&](const std::filesystem::path& file) {
    ReplayInput in = read_replay_input(file, {.require_theta_hat = cfg.predictor.empty()});
    if (!in.has_ground_truth) throw InputError(file, 1, "theta_gt", "is required for evaluation");
    return in;
  };
  ReplayInput input = read_input(data);
  // With two recordings the first is calibrated on whole and the second tested on whole.
  ReplayInput test_input = two_files ? read_input(cfg.test_data) : ReplayInput{};
  std::string model = cfg.predictor_model;
  if (model.empty() && cfg.predictor == "ann" && default_data)
    model = (data_directory() / "models" / "default_ann.yml").string();
  const bool perturb = !cfg.predictor.empty();
  if (!perturb && (!cfg.centroid_levels.empty() || !cfg.area_levels.empty() || !cfg.perturbations.empty()))
    throw std::invalid_argument(
        "perturbed conditions re-run the predictor on perturbed features: configure "
        "experiment.predictor, or set centroid_levels, area_levels and perturbations to []");
  PluginPtr<sdk::HeadingPredictor> predictor;  // the calibration's (perturbed baselines re-predict)
  if (perturb) {
    predictor = load_predictor(loader, cfg.predictor, model, cfg.predictor_params);
    for (ReplayInput* in : {&input, &test_input}) {
      if (in->rows.empty()) continue;
      StreamPredictors predictors(predictor_factory(loader, cfg.predictor, model, cfg.predictor_params));
      predictors.predict_into(*in);
    }
  }
  const std::vector<bool> mask =
      two_files ? std::vector<bool>(input.rows.size(), true) : calibration_mask(input, cfg.calibration_fraction);
  const std::vector<Segment> calib = segments(input, mask, true),
                             test = two_files
                                        ? segments(test_input, std::vector<bool>(test_input.rows.size(), false), false)
                                        : segments(input, mask, false);
  for (const auto& s : calib) result.calibration_frames += s.obs.size();
  for (const auto& s : test) result.test_frames += s.obs.size();
  result.streams = input.streams.size() + test_input.streams.size();
  if (result.test_frames == 0 || result.calibration_frames == 0)
    throw std::invalid_argument(two_files ? "both the calibration and the test file need frames"
                                          : "both the calibration and the test part need frames; check "
                                            "calibration_fraction");
  std::vector<PluginConfig> proxies = resolved_proxies(cfg);
  result.calibration = calibrate(cfg, loader, proxies, calib);
  if (result.calibration.risk) {
    // The certificate against the clean test part: the calibration gate under the calibration policy.
    RiskCertificate& risk = *result.calibration.risk;
    for (const auto& g : cfg.gates)
      for (const auto& p : cfg.policies)
        if (g.id == result.calibration.gate && p.id == cfg.calibration.policy) {
          GateCore engine = evaluation_gate(build_engine(loader, gate_config(g, proxies, p)));
          std::vector<Decision> scratch;
          RiskCounts counts;
          const Metrics m = run_segments(engine, test, scratch, &cfg.calibration.risk, &counts);
          risk.test_exec_frac = m.exec_frac.value_or(0.0);
          if (counts.frames > 0)
            risk.test_risk = static_cast<double>(counts.errors) / static_cast<double>(counts.frames);
        }
  }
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
      if (two_files) {
        test_rows.resize(test_input.rows.size());
        std::iota(test_rows.begin(), test_rows.end(), std::size_t{0});
        t.test = overlapping_rows(record, test_input, test_rows);
      } else {
        t.test = overlapping_rows(record, input, test_rows);
      }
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

  const std::vector<Perturbation> slots = perturbation_slots(cfg);
  std::vector<Task> tasks{{0, 0, 0.0, 0, 0}};
  {
    int level_index = 0;
    for (std::size_t slot = 1; slot < slots.size(); ++slot) {
      level_index = slots[slot].condition == slots[slot - 1].condition ? level_index + 1 : 0;
      for (int t = 0; t < cfg.trials; ++t)
        tasks.push_back({slots[slot].condition, level_index, slots[slot].level, t, slot});
    }
  }

  const auto& gates = result.gates;
  const std::size_t G = gates.size(), P = cfg.policies.size(), B = result.baselines.size(), C = G * P + B;
  std::vector<Metrics> metrics(tasks.size() * C);                   // [task][gate][policy], then [task][baseline]
  std::vector<std::optional<double>> p95_issued(tasks.size() * C);  // the same layout
  // Per task and gate: a hash of its actions, to find gates that decide alike.
  // Per task, gate and policy: a hash of the actions (gates that decide alike; policies that change actions).
  std::vector<std::uint64_t> decision_hash(tasks.size() * G * P, kFnv1aBasis);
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
  // Each worker owns one GateCore per gate x policy, built like replay's:
  // the same plugins, validation and engine, nothing re-implemented here.
  // Each proxy judges a trial's frames once (DecisionEngine::judge_batch),
  // on the frames every gate accepts (those a gate without proxies judges);
  // every gate then decides on those verdicts (on_judged_samples).
  struct Worker {
    PluginPtr<sdk::HeadingPredictor> predictor;
    std::vector<PluginPtr<sdk::ReliabilityProxy>> judges;  // one per configured proxy
    std::vector<GateCore> engines;                         // [gate][policy]
    std::vector<GateCore> baselines;                       // always-execute + each baseline filter
    std::optional<GateCore> admission;                     // no proxies: which frames a gate judges
  };
  std::vector<std::vector<std::size_t>> gate_columns;  // per gate: indices into judges
  for (const auto& g : cfg.gates) {
    gate_columns.emplace_back();
    for (const auto& id : g.proxies)
      for (std::size_t j = 0; j < proxies.size(); ++j)
        if (proxies[j].id == id) gate_columns.back().push_back(j);
  }
  const std::size_t levels = slots.size();
  // The closed loop: every gate x policy and every baseline, in the simulator.
  ClosedLoopPlan plan;
  const bool closed_loop = cfg.closed_loop.enabled.value_or(default_data) && perturb;
  if (closed_loop) {
    plan.settings = cfg.closed_loop;
    plan.seed = cfg.seed;
    for (const Perturbation& p : slots) {  // the same slots as the open loop's (baseline choices by slot)
      plan.levels.emplace_back(p.condition, p.level);
      plan.failures.push_back(p.failure);
    }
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
  const auto slot_of = [](const Task& t) -> std::size_t { return t.slot; };
  std::vector<Worker> workers(threads);
  for (auto& w : workers) {  // plugins are created here, outside the threads
    if (perturb) w.predictor = load_predictor(loader, cfg.predictor, model, cfg.predictor_params);
    for (const auto& p : proxies) w.judges.push_back(build_proxy(loader, p));
    for (const auto& g : cfg.gates)
      for (const auto& p : cfg.policies)
        w.engines.push_back(evaluation_gate(build_engine(loader, gate_config(g, proxies, p))));
    for (std::size_t slot = 0; slot < levels; ++slot)  // [level slot][baseline]: parameters differ by level
      for (std::size_t b = 0; b < B; ++b)
        w.baselines.push_back(evaluation_gate(build_engine(
            loader, gate_config(GateSpec{result.baseline_gate, {}, 1, ""}, proxies,
                                with_parameter(cfg.baselines[b].policy, result.baselines[b].parameter,
                                               result.baselines[b].choices[slot].value, "baseline (calibrated)")))));
    w.admission.emplace(evaluation_gate(
        build_engine(loader, gate_config(GateSpec{"admission", {}, 1, ""}, proxies, cfg.policies.front()))));
  }

  std::atomic<std::size_t> next{0}, done{0};
  const auto work = [&](Worker& w) {
    std::vector<std::vector<sdk::Observation>> perturbed(test.size());
    std::vector<sdk::PredictionContext> features;
    std::vector<sdk::HeadingEstimate> headings;
    std::vector<Decision> scratch;
    std::vector<std::vector<sdk::ProxyVerdict>> verdicts(w.judges.size());
    std::vector<const sdk::ProxyVerdict*> columns;
    GatedStream gated;
    std::vector<sdk::Observation> judged;  // the frames the gates judge, in order
    std::vector<std::size_t> judged_at;    // their index in the stream
    std::vector<sdk::ProxyVerdict> judged_verdicts;
    std::vector<std::vector<double>> issued_errors(C);  // per column: |error| of every issued command
    for (std::size_t k; (k = next.fetch_add(1)) < tasks.size();) {
      for (auto& e : issued_errors) e.clear();
      const Task& task = tasks[k];
      const std::uint64_t seed =
          task_seed(cfg.seed, static_cast<std::uint64_t>(task.condition), static_cast<std::uint64_t>(task.level_index),
                    static_cast<std::uint64_t>(task.trial));
      NormalSampler normal(seed);
      perturb_segments(test, slots[task.slot], normal, seed, w.predictor.get(), perturbed, features, headings);
      const bool series = wants_series(task);
      TimeSeries ts;
      std::vector<MetricsAccumulator> acc(C);
      for (std::size_t s = 0; s < test.size(); ++s) {
        const auto& obs = perturbed[s];
        const std::size_t n = obs.size();
        scratch.resize(n);
        gated.load(obs);
        gated.run(*w.admission, scratch);
        judged.clear();
        judged_at.clear();
        for (std::size_t i = 0; i < n; ++i)
          if (gated.judged(i)) {
            judged.push_back(obs[i]);
            judged_at.push_back(i);
          }
        judged_verdicts.resize(judged.size());
        for (std::size_t j = 0; j < w.judges.size(); ++j) {
          w.judges[j]->reset();
          DecisionEngine::judge_batch(*w.judges[j], judged, judged_verdicts);
          verdicts[j].assign(n, sdk::ProxyVerdict{});  // frames not judged: not ready
          for (std::size_t q = 0; q < judged.size(); ++q) verdicts[j][judged_at[q]] = judged_verdicts[q];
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
            gated.run_judged(w.engines[g * P + p], columns, scratch);
            std::uint64_t& h = decision_hash[(k * G + g) * P + p];
            for (std::size_t i = 0; i < n; ++i) h = fnv1a(h, static_cast<unsigned char>(scratch[i].action));
            MetricsAccumulator& m = acc[g * P + p];
            MetricsAccumulator stream;
            for (std::size_t i = 0; i < n; ++i)
              stream.add(obs[i].theta_hat, test[s].truth[i], scratch[i].command, scratch[i].action == Action::kExecute);
            m.merge(stream);
            add_issued_errors(test[s].truth, scratch, issued_errors[g * P + p]);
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
          gated.run(w.baselines[slot_of(task) * B + b], scratch);
          MetricsAccumulator stream;
          for (std::size_t i = 0; i < n; ++i)
            stream.add(obs[i].theta_hat, test[s].truth[i], scratch[i].command, scratch[i].action == Action::kExecute);
          acc[G * P + b].merge(stream);
          add_issued_errors(test[s].truth, scratch, issued_errors[G * P + b]);
        }
      }
      for (std::size_t j = 0; j < C; ++j) {
        metrics[k * C + j] = acc[j].result();
        p95_issued[k * C + j] = quantile_of(issued_errors[j], 0.95);
      }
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
  const auto add_row = [&](const std::vector<std::size_t>& ks, int condition, const std::string& gate,
                           const std::string& policy, std::size_t column) {
    ResultRow row;
    row.condition = condition_name(condition);
    row.level = tasks[ks.front()].level;
    row.gate = gate;
    row.policy = policy;
    row.trials = static_cast<int>(ks.size());
    std::vector<std::optional<double>> v[7];
    for (std::size_t k : ks) {
      v[6].push_back(p95_issued[k * C + column]);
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
    row.p95_issued = summarize(v[6]);
    result.rows.push_back(row);
  };
  for (const auto& [key, ks] : by_level) {
    for (std::size_t g = 0; g < G; ++g)
      for (std::size_t p = 0; p < P; ++p) add_row(ks, std::get<0>(key), gates[g], cfg.policies[p].id, g * P + p);
    for (std::size_t b = 0; b < B; ++b)
      add_row(ks, std::get<0>(key), result.baseline_gate, result.baselines[b].id, G * P + b);
  }
  for (std::size_t g = 0; g < G; ++g) {
    FieldGate field{gates[g], cfg.policies.front().id, {}, std::nullopt, std::nullopt};
    std::size_t best = 0;
    for (std::size_t p = 0; p < P; ++p) {
      const Metrics& m = metrics[g * P + p];  // task 0: the clean test part
      if (m.mae_issued && (!field.clean_mae_issued || *m.mae_issued < *field.clean_mae_issued)) {
        field.clean_mae_issued = m.mae_issued;
        field.clean_exec_frac = m.exec_frac;
        best = p;
      }
    }
    field.policy = cfg.policies[best].id;
    field.config = gate_config(cfg.gates[g], proxies, cfg.policies[best]);
    result.field_gates.push_back(std::move(field));
  }
  // A policy shapes the command on HOLD, never the gate's actions: checked frame by frame.
  for (std::size_t g = 0; g < G; ++g) {
    bool alike = true;
    for (std::size_t k = 0; k < tasks.size() && alike; ++k)
      for (std::size_t p = 1; p < P; ++p)
        alike = alike && decision_hash[(k * G + g) * P + p] == decision_hash[(k * G + g) * P];
    if (!alike) result.policy_dependent_gates.push_back(gates[g]);
  }
  // Gates whose actions agree on every test run (clean, every level, every trial).
  std::vector<bool> grouped(G, false);
  for (std::size_t a = 0; a < G; ++a) {
    if (grouped[a]) continue;
    std::vector<std::string> group{gates[a]};
    for (std::size_t b = a + 1; b < G; ++b) {
      bool same = true;
      for (std::size_t k = 0; k < tasks.size() && same; ++k)
        same = decision_hash[(k * G + a) * P] == decision_hash[(k * G + b) * P];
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

namespace {

// One simulated tour (the geometric camera), noise on the centre, the embedded ANN on the noisy boxes.
ReplayInput noisy_tour(PluginLoader& loader, int frames, std::uint64_t seed, double centroid_sd,
                       StreamPredictors& predictors) {
  ParameterInputs p;
  const auto set = [&](const char* k, const std::string& v) { p[k] = ParameterInput{v, "risk validity"}; };
  set("scenario", "tour");
  set("frames", std::to_string(frames));
  set("seed", std::to_string(seed));
  set("mode", "geometric");
  auto source = loader.create<sdk::DetectionSource>("confgate/SimulatedCamera", p);
  ReplayInput input;
  input.file = "tour seed " + std::to_string(seed);
  input.streams = {"tour"};
  input.has_ground_truth = true;
  NormalSampler normal(seed ^ 0x5eedULL);
  sdk::Detection d;
  for (;;) {
    const sdk::SourceStatus status = source->next(d);
    if (status == sdk::SourceStatus::kEnd) break;
    if (status == sdk::SourceStatus::kError) throw std::runtime_error(source->error_message());
    const double n1 = normal(), n2 = normal();  // drawn on every frame, box or not
    if (!has_box(d)) continue;
    const sdk::BoxFeatures f = features_of(d);
    sdk::Observation o;
    o.frame = d.frame;
    o.stamp = d.stamp;
    o.cx = f.cx + centroid_sd * n1;
    o.cy = f.cy + centroid_sd * n2;
    o.area = f.area;
    o.aspect_ratio = f.aspect_ratio;
    o.score = d.score;
    o.theta_hat = std::numeric_limits<double>::quiet_NaN();
    input.rows.push_back(o);
    input.theta_gt.push_back(d.theta_gt);
    input.stream_of_row.push_back(0);
    input.line_of_row.push_back(input.rows.size());
  }
  predictors = StreamPredictors(
      predictor_factory(loader, "ann", (data_directory() / "models" / "default_ann.yml").string(), {}));
  predictors.predict_into(input);
  return input;
}

// The largest fraction of the tour the stability score alone executes with
// at most alpha of its executed frames more than error_deg off: frames by
// score, most stable first, the longest prefix within the risk.
double hindsight_fraction(PluginLoader& loader, const std::vector<PluginConfig>& proxies, const Segment& tour,
                          const RiskSettings& risk) {
  auto proxy = build_proxy(loader, proxy_config(proxies, "stability"));
  std::vector<std::pair<double, bool>> scored;
  for (std::size_t i = 0; i < tour.obs.size(); ++i) {
    const auto v = proxy->evaluate(tour.obs[i]);
    if (!v.ready || !std::isfinite(v.value)) continue;
    scored.emplace_back(v.value, std::fabs(sdk::wrap_deg(tour.obs[i].theta_hat - tour.truth[i])) > risk.error_deg);
  }
  std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t errors = 0, best = 0;
  for (std::size_t m = 1; m <= scored.size(); ++m) {
    errors += scored[m - 1].second ? 1 : 0;
    if (static_cast<double>(errors) <= risk.alpha * static_cast<double>(m)) best = m;
  }
  return tour.obs.empty() ? 0.0 : static_cast<double>(best) / static_cast<double>(tour.obs.size());
}

}  // namespace

PopulationOracle population_oracle(const std::vector<OracleTour>& tours, double alpha, double delta, int points) {
  PopulationOracle best;
  std::vector<double> areas, sigmas;
  for (const auto& t : tours)
    for (std::size_t i = 0; i < t.miss.size(); ++i) {
      if (std::isfinite(t.area[i])) areas.push_back(t.area[i]);
      if (std::isfinite(t.sigma[i])) sigmas.push_back(t.sigma[i]);
    }
  if (tours.empty() || areas.empty() || sigmas.empty() || points < 2) return best;
  const std::vector<double> area_axis = quantiles(areas, 0.0, 1.0, points);
  const std::vector<double> sigma_axis = quantiles(sigmas, 0.0, 1.0, points);
  const double n_tours = static_cast<double>(tours.size());
  for (double ta : area_axis)
    for (double ts : sigma_axis) {
      std::size_t exceeded = 0;
      double exec = 0;
      bool any = false;
      for (const auto& t : tours) {
        std::size_t n = 0, k = 0;
        for (std::size_t i = 0; i < t.miss.size(); ++i)
          if (t.area[i] >= ta && t.sigma[i] <= ts) {  // NaN compares false: holds
            ++n;
            k += t.miss[i] ? 1 : 0;
          }
        if (n == 0) continue;
        any = true;
        exec += static_cast<double>(n) / static_cast<double>(t.miss.size());
        if (static_cast<double>(k) > alpha * static_cast<double>(n)) ++exceeded;
      }
      if (!any) continue;
      const double exceed_frac = static_cast<double>(exceeded) / n_tours;
      best.least_exceed_frac = std::min(best.least_exceed_frac, exceed_frac);
      exec /= n_tours;
      if (exceed_frac <= delta && (!best.found || exec > best.mean_exec)) {
        best.found = true;
        best.tau_area = ta;
        best.tau_sigma = ts;
        best.mean_exec = exec;
        best.exceed_frac = exceed_frac;
      }
    }
  return best;
}

namespace {

OracleTour oracle_tour(PluginLoader& loader, const std::vector<PluginConfig>& proxies, const Segment& tour,
                       const RiskSettings& risk) {
  auto area = build_proxy(loader, proxy_config(proxies, "area"));
  auto stability = build_proxy(loader, proxy_config(proxies, "stability"));
  OracleTour out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < tour.obs.size(); ++i) {
    const auto a = area->evaluate(tour.obs[i]);
    const auto s = stability->evaluate(tour.obs[i]);
    out.area.push_back(a.ready && std::isfinite(a.value) ? a.value : nan);
    out.sigma.push_back(s.ready && std::isfinite(s.value) ? s.value : nan);
    out.miss.push_back(std::fabs(sdk::wrap_deg(tour.obs[i].theta_hat - tour.truth[i])) > risk.error_deg);
  }
  return out;
}

}  // namespace

RiskValidityResult run_risk_validity(PluginLoader& loader, const RiskValiditySettings& settings,
                                     const std::function<void(int, int)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  RiskValidityResult result;
  result.settings = settings;
  ExperimentConfig cfg = default_experiment();
  cfg.calibration.method = "risk";
  cfg.calibration.risk = settings.risk;
  cfg.calibration.gate = "full";
  cfg.calibration.policy = "freeze";
  StreamPredictors predictors(PredictorFactory{});
  std::vector<OracleTour> oracle_tours;
  for (int k = 0; k < settings.pairs; ++k) {
    RiskValidityPair pair;
    pair.calibration_seed = settings.seed + 2 * static_cast<std::uint64_t>(k);
    pair.test_seed = pair.calibration_seed + 1;
    const ReplayInput a = noisy_tour(loader, settings.frames, pair.calibration_seed, settings.centroid_sd, predictors);
    const ReplayInput b = noisy_tour(loader, settings.frames, pair.test_seed, settings.centroid_sd, predictors);
    const std::vector<Segment> calib = segments(a, std::vector<bool>(a.rows.size(), true), true);
    const std::vector<Segment> test = segments(b, std::vector<bool>(b.rows.size(), false), false);
    std::vector<PluginConfig> proxies = resolved_proxies(cfg);
    const CalibrationResult c = calibrate(cfg, loader, proxies, calib);
    pair.certified = c.risk && c.risk->certified;
    pair.bound = c.risk ? c.risk->bound : 1.0;
    pair.tau_area = c.value("area").value_or(0.0);
    pair.tau_sigma = c.value("stability").value_or(0.0);
    for (const auto& g : cfg.gates)
      for (const auto& policy : cfg.policies)
        if (g.id == "full" && policy.id == "freeze") {
          GateCore engine = evaluation_gate(build_engine(loader, gate_config(g, proxies, policy)));
          std::vector<Decision> scratch;
          RiskCounts counts;
          const Metrics m = run_segments(engine, test, scratch, &settings.risk, &counts);
          pair.test_exec_frac = m.exec_frac.value_or(0.0);
          if (counts.frames > 0)
            pair.test_risk = static_cast<double>(counts.errors) / static_cast<double>(counts.frames);
        }
    std::size_t over = 0;
    for (std::size_t i = 0; i < b.rows.size(); ++i)
      over += std::fabs(sdk::wrap_deg(b.rows[i].theta_hat - b.theta_gt[i])) > settings.risk.error_deg ? 1 : 0;
    pair.ann_over_error = b.rows.empty() ? 0.0 : static_cast<double>(over) / static_cast<double>(b.rows.size());
    pair.hindsight_exec_frac = test.empty() ? 0.0 : hindsight_fraction(loader, proxies, test.front(), settings.risk);
    if (!test.empty()) oracle_tours.push_back(oracle_tour(loader, proxies, test.front(), settings.risk));
    if (pair.test_risk && *pair.test_risk > settings.risk.alpha) ++result.exceeded;
    result.mean_exec += pair.test_exec_frac;
    result.mean_hindsight += pair.hindsight_exec_frac;
    result.mean_over_error += pair.ann_over_error;
    result.pairs.push_back(pair);
    if (progress) progress(k + 1, settings.pairs);
  }
  const double n = static_cast<double>(result.pairs.size());
  if (n > 0) {
    result.mean_exec /= n;
    result.mean_hindsight /= n;
    result.mean_over_error /= n;
    result.exceed_frac = static_cast<double>(result.exceeded) / n;
    result.oracle = population_oracle(oracle_tours, settings.risk.alpha, settings.risk.delta, 16);
    // 95% Clopper-Pearson: each side at 2.5%.
    result.exceed_hi = risk_upper_bound(result.exceeded, result.pairs.size(), 0.025);
    result.exceed_lo = result.exceeded == 0
                           ? 0.0
                           : 1.0 - risk_upper_bound(result.pairs.size() - result.exceeded, result.pairs.size(), 0.025);
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void write_risk_validity(const RiskValidityResult& r, const std::filesystem::path& out_dir) {
  std::filesystem::create_directories(out_dir);
  {
    OutputFile csv(out_dir / "risk_validity.csv");
    csv.stream() << "pair,calibration_seed,test_seed,certified,tau_area,tau_sigma,bound,test_risk,test_exec_frac,"
                    "hindsight_exec_frac,ann_over_error\n";
    for (std::size_t k = 0; k < r.pairs.size(); ++k) {
      const auto& p = r.pairs[k];
      csv.stream() << k << "," << p.calibration_seed << "," << p.test_seed << "," << (p.certified ? 1 : 0) << ","
                   << format_double(p.tau_area) << "," << format_double(p.tau_sigma) << "," << format_double(p.bound)
                   << "," << (p.test_risk ? format_double(*p.test_risk) : "") << "," << format_double(p.test_exec_frac)
                   << "," << format_double(p.hindsight_exec_frac) << "," << format_double(p.ann_over_error) << "\n";
    }
    csv.commit();
  }
  OutputFile md(out_dir / "risk_validity.md");
  // What no calibration could beat: thresholds chosen knowing all test tours.
  char o[640];
  const PopulationOracle& po = r.oracle;
  if (po.found)
    std::snprintf(o, sizeof o,
                  "Population oracle: the full gate's thresholds chosen knowing all %zu test tours at once (16 x 16 "
                  "quantiles of their area and stability) so that at most %g of the tours exceed %g execute %.1f%% "
                  "of a tour on average (tau_area %.6g, tau_sigma %.6g, %.1f%% of the tours exceed). No fixed "
                  "thresholds on that grid execute more at that validity.\n",
                  r.pairs.size(), r.settings.risk.delta, r.settings.risk.alpha, 100 * po.mean_exec, po.tau_area,
                  po.tau_sigma, 100 * po.exceed_frac);
  else
    std::snprintf(o, sizeof o,
                  "Population oracle: no thresholds of the full gate (16 x 16 quantiles of the %zu test tours' area "
                  "and stability) keep the share of tours exceeding %g at or under %g, even chosen knowing every "
                  "test tour (the least share is %.1f%%).\n",
                  r.pairs.size(), r.settings.risk.alpha, r.settings.risk.delta, 100 * po.least_exceed_frac);
  const std::string oracle = o;
  char b[2048];
  std::snprintf(b, sizeof b,
                "# Does the risk certificate hold?\n\n"
                "The full gate (area + stability, freeze) calibrated with `calibration.method: risk` "
                "(P(|error| > %g deg | EXECUTE) <= %g with probability >= %g; one executed frame per %d) on a "
                "simulated tour and tested on another, %zu pairs of %d-frame tours (seeds %llu..), "
                "centroid noise %g, the embedded ANN re-run on the noisy boxes (%.1f%% of its predictions more than "
                "%g deg off).\n\n"
                "| | value |\n|---|---:|\n"
                "| pairs whose test risk exceeds %g | %zu of %zu (%.1f%%, 95%% interval %.1f-%.1f%%) |\n"
                "| mean executed fraction (test) | %.1f%% |\n"
                "| hindsight bound (stability alone, chosen on the test tour) | %.1f%% |\n\n"
                "%s\n%.0f s.\n",
                r.settings.risk.error_deg, r.settings.risk.alpha, 1 - r.settings.risk.delta,
                r.settings.risk.block_frames, r.pairs.size(), r.settings.frames,
                static_cast<unsigned long long>(r.settings.seed), r.settings.centroid_sd, 100 * r.mean_over_error,
                r.settings.risk.error_deg, r.settings.risk.alpha, r.exceeded, r.pairs.size(), 100 * r.exceed_frac,
                100 * r.exceed_lo, 100 * r.exceed_hi, 100 * r.mean_exec, 100 * r.mean_hindsight, oracle.c_str(),
                r.seconds);
  md.stream() << b;
  md.commit();
}

}  // namespace confgate::evaluation
