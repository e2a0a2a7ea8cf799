#include "confgate/runtime/evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include "confgate/runtime/calibration.hpp"
#include "confgate/runtime/csv.hpp"
#include "confgate/runtime/gate_builder.hpp"
#include "confgate/runtime/input_error.hpp"
#include "confgate/runtime/normal_sampler.hpp"
#include "confgate/runtime/paths.hpp"
#include "confgate/runtime/predictor_runner.hpp"
#include "confgate/runtime/split.hpp"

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

GateConfig gate_config(const std::string& gate, double tau_area, double tau_sigma, int window, const PluginConfig& policy) {
  GateConfig c;
  if (gate == "area" || gate == "full")
    c.proxies.push_back({"area", kAreaProxyClass, {{"tau_area", {format_double(tau_area), "calibration"}}}, "evaluation"});
  if (gate == "stability" || gate == "full")
    c.proxies.push_back({"stability", kStabilityProxyClass,
                         {{"tau_sigma", {format_double(tau_sigma), "calibration"}},
                          {"window", {std::to_string(window), "experiment.window"}}},
                         "evaluation"});
  c.hold_policy = policy;
  c.hold_policy.id = "hold_policy";
  return c;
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
    const double x = v[std::min(v.size() - 1, static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1) + 0.5)))];
    if (out.empty() || x > out.back()) out.push_back(x);
  }
  return out;
}

CalibrationResult calibrate(const ExperimentConfig& cfg, PluginLoader& loader, const std::vector<Segment>& calib) {
  CalibrationResult out;
  for (const auto& s : calib) out.frames += s.obs.size();
  const PluginConfig* policy = nullptr;
  for (const auto& p : cfg.policies)
    if (p.id == cfg.calibration.policy) policy = &p;
  if (cfg.tau_area && cfg.tau_sigma) {
    out.tau_area = *cfg.tau_area;
    out.tau_sigma = *cfg.tau_sigma;
    out.how = "given explicitly (no calibration)";
    return out;
  }
  if (!policy) throw std::invalid_argument("calibration policy '" + cfg.calibration.policy + "' is not configured");
  std::vector<Decision> scratch;
  {
    auto always = build_engine(loader, gate_config("always", 0, 0, cfg.window, *policy));
    out.always_mae_exec = run_segments(always, calib, scratch).mae_exec;
  }
  // Grid axes from the calibration data itself: area quantiles 0..0.3 (gating
  // away up to 30% of frames), sigma quantiles 0.5..1 of the ready windows.
  std::vector<double> areas, sigmas;
  auto stability = loader.create<sdk::ReliabilityProxy>(kStabilityProxyClass,
                                                        {{"window", {std::to_string(cfg.window), "experiment.window"}}});
  for (const auto& s : calib) {
    stability->reset();
    for (const auto& o : s.obs) {
      areas.push_back(o.area);
      const auto v = stability->evaluate(o);
      if (v.ready) sigmas.push_back(v.value);
    }
  }
  if (areas.empty() || sigmas.empty())
    throw std::invalid_argument("the calibration part is too short for the stability window");
  const auto grid_area = quantiles(areas, 0.0, 0.3, cfg.calibration.area_quantiles);
  const auto grid_sigma = quantiles(sigmas, 0.5, 1.0, cfg.calibration.sigma_quantiles);
  for (double a : grid_area)
    for (double s : grid_sigma) {
      auto engine = build_engine(loader, gate_config("full", a, s, cfg.window, *policy));
      const Metrics m = run_segments(engine, calib, scratch);
      out.grid.push_back({a, s, m.exec_frac.value_or(0.0), m.mae_exec, m.mean_jerk, false});
    }
  const GridPoint& chosen = select_thresholds(out.grid, cfg.calibration, out.always_mae_exec, out.how);
  out.tau_area = chosen.tau_area;
  out.tau_sigma = chosen.tau_sigma;
  return out;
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
  if (model.empty() && cfg.predictor == "ann" && default_data) model = (data_directory() / "models" / "default_ann.yml").string();
  const bool perturb = !cfg.predictor.empty();
  if (!perturb && (!cfg.centroid_levels.empty() || !cfg.area_levels.empty()))
    throw std::invalid_argument("perturbed conditions re-run the predictor on perturbed features: configure "
                                "experiment.predictor, or set centroid_levels and area_levels to []");
  if (perturb) {
    auto predictor = load_predictor(loader, cfg.predictor, model, cfg.predictor_params);
    predict_into(*predictor, input);
  }
  const std::vector<bool> mask = calibration_mask(input, cfg.calibration_fraction);
  const std::vector<Segment> calib = segments(input, mask, true), test = segments(input, mask, false);
  for (const auto& s : calib) result.calibration_frames += s.obs.size();
  for (const auto& s : test) result.test_frames += s.obs.size();
  result.streams = input.streams.size();
  if (result.test_frames == 0 || result.calibration_frames == 0)
    throw std::invalid_argument("both the calibration and the test part need frames; check calibration_fraction");
  result.calibration = calibrate(cfg, loader, calib);
  for (const auto& p : cfg.policies) result.policies.push_back(p.id);

  std::vector<Task> tasks{{0, 0, 0.0, 0}};
  for (std::size_t l = 0; l < cfg.centroid_levels.size(); ++l)
    for (int t = 0; t < cfg.trials; ++t) tasks.push_back({1, static_cast<int>(l), cfg.centroid_levels[l], t});
  for (std::size_t l = 0; l < cfg.area_levels.size(); ++l)
    for (int t = 0; t < cfg.trials; ++t) tasks.push_back({2, static_cast<int>(l), cfg.area_levels[l], t});

  const auto& gates = gate_names();
  const std::size_t G = gates.size(), P = cfg.policies.size();
  std::vector<Metrics> metrics(tasks.size() * G * P);  // [task][gate][policy]

  // Time series: full gate, first test segment, clean and the noisiest centroid trial 0.
  const std::size_t series_len = std::min<std::size_t>(600, test.front().obs.size());
  const auto wants_series = [&](const Task& t) {
    return t.trial == 0 && (t.condition == 0 || (t.condition == 1 && t.level_index + 1 == static_cast<int>(cfg.centroid_levels.size())));
  };
  std::mutex series_mutex;

  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, tasks.size()));
  result.threads = threads;
  // Each worker judges every frame once per proxy (area, stability), combines
  // the verdicts into the four gates' failure masks, and runs every policy on
  // those same decisions (DecisionEngine::issue_batch).
  struct Worker {
    PluginPtr<sdk::HeadingPredictor> predictor;
    PluginPtr<sdk::ReliabilityProxy> area, stability;
    std::vector<DecisionEngine> policies;  // one per policy, no proxies of their own
  };
  std::vector<Worker> workers(threads);
  for (auto& w : workers) {  // plugins are created here, outside the threads
    if (perturb) w.predictor = load_predictor(loader, cfg.predictor, model, cfg.predictor_params);
    w.area = loader.create<sdk::ReliabilityProxy>(kAreaProxyClass,
                                                  {{"tau_area", {format_double(result.calibration.tau_area), "calibration"}}});
    w.stability = loader.create<sdk::ReliabilityProxy>(
        kStabilityProxyClass, {{"tau_sigma", {format_double(result.calibration.tau_sigma), "calibration"}},
                               {"window", {std::to_string(cfg.window), "experiment.window"}}});
    for (const auto& p : cfg.policies) w.policies.push_back(build_engine(loader, gate_config("always", 0, 0, cfg.window, p)));
  }

  std::atomic<std::size_t> next{0}, done{0};
  const auto work = [&](Worker& w) {
    std::vector<std::vector<sdk::Observation>> perturbed(test.size());
    std::vector<sdk::BoxFeatures> features;
    std::vector<double> headings;
    std::vector<Decision> scratch;
    std::vector<sdk::ProxyVerdict> area_v, stab_v;
    std::vector<std::vector<std::uint32_t>> masks;
    for (std::size_t k; (k = next.fetch_add(1)) < tasks.size();) {
      const Task& task = tasks[k];
      NormalSampler normal(task_seed(cfg.seed, static_cast<std::uint64_t>(task.condition),
                                     static_cast<std::uint64_t>(task.level_index), static_cast<std::uint64_t>(task.trial)));
      const double sd = task.level;
      for (std::size_t s = 0; s < test.size(); ++s) {
        perturbed[s] = test[s].obs;
        if (task.condition == 0) continue;
        for (auto& o : perturbed[s]) {
          if (task.condition == 1) {
            o.cx += sd * normal();
            o.cy += sd * normal();
          } else {
            o.area = std::clamp(o.area * (1.0 + sd * normal()), 1e-12, 1.0);
          }
        }
        if (perturb) {
          features.resize(perturbed[s].size());
          headings.resize(perturbed[s].size());
          for (std::size_t i = 0; i < features.size(); ++i) {
            const auto& o = perturbed[s][i];
            features[i] = {o.cx, o.cy, o.area, o.aspect_ratio};
          }
          w.predictor->predict_batch(features, headings);
          for (std::size_t i = 0; i < features.size(); ++i) perturbed[s][i].theta_hat = headings[i];
        }
      }
      const bool series = wants_series(task);
      TimeSeries ts;
      std::vector<MetricsAccumulator> acc(G * P);
      for (std::size_t s = 0; s < test.size(); ++s) {
        const auto& obs = perturbed[s];
        const std::size_t n = obs.size();
        area_v.resize(n);
        stab_v.resize(n);
        w.area->reset();
        w.stability->reset();
        w.area->evaluate_batch(obs, area_v);
        w.stability->evaluate_batch(obs, stab_v);
        masks.resize(G);
        for (auto& m : masks) m.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint32_t a = !(area_v[i].ready && area_v[i].pass), st = !(stab_v[i].ready && stab_v[i].pass);
          masks[0][i] = 0;             // always
          masks[1][i] = a;             // area
          masks[2][i] = st << 1;       // stability
          masks[3][i] = a | (st << 1); // full
        }
        scratch.resize(n);
        for (std::size_t g = 0; g < G; ++g)
          for (std::size_t p = 0; p < P; ++p) {
            DecisionEngine& engine = w.policies[p];
            engine.reset();
            engine.issue_batch(obs, masks[g], scratch);
            MetricsAccumulator& m = acc[g * P + p];
            MetricsAccumulator stream;
            for (std::size_t i = 0; i < n; ++i)
              stream.add(obs[i].theta_hat, test[s].truth[i], scratch[i].command, scratch[i].action == Action::kExecute);
            m.merge(stream);
            if (!(series && s == 0 && gates[g] == "full")) continue;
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
      for (std::size_t j = 0; j < G * P; ++j) metrics[k * G * P + j] = acc[j].result();
      if (series) {
        std::lock_guard lock(series_mutex);
        result.series.push_back(std::move(ts));
      }
      const std::size_t finished = done.fetch_add(1) + 1;
      if (progress) progress(finished, tasks.size());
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
  for (const auto& [key, ks] : by_level)
    for (std::size_t g = 0; g < G; ++g)
      for (std::size_t p = 0; p < P; ++p) {
        ResultRow row;
        row.condition = condition_names[std::get<0>(key)];
        row.level = tasks[ks.front()].level;
        row.gate = gates[g];
        row.policy = cfg.policies[p].id;
        row.trials = static_cast<int>(ks.size());
        std::vector<std::optional<double>> v[6];
        for (std::size_t k : ks) {
          const Metrics& m = metrics[(k * G + g) * P + p];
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
      }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace confgate::runtime
