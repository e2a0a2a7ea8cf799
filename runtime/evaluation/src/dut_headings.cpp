#include "confgate/evaluation/dut_headings.hpp"
#include "confgate/presets/paper_gate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "confgate/core/gate_builder.hpp"
#include "confgate/core/gate_core.hpp"
#include "confgate/core/text.hpp"
#include "confgate/evaluation/data_source.hpp"
#include "confgate/evaluation/experiment.hpp"
#include "confgate/evaluation/failure_models.hpp"
#include "confgate/evaluation/statistics.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/io/dut_import.hpp"
#include "confgate/io/output_file.hpp"
#include "confgate/sdk/angles.hpp"

namespace confgate::evaluation {

using namespace confgate::core;
using namespace confgate::io;
using namespace confgate::presets;
namespace fs = std::filesystem;

namespace {

constexpr const char* kAxisAligned = "axis-aligned";
constexpr const char* kOriented = "oriented";

struct Family {
  std::string name, input, predictor_class;
  ParameterInputs parameters;  // besides the clip's image size and homography
  bool gated = false;          // UncertaintyProxy in front (threshold swept on the training clips)
};

ParameterInputs clip_parameters(const DutClip& clip) {
  // Image pixels -> metres on the ground: the camera looks straight down.
  const std::string m = format_double(1.0 / clip.px_per_m);
  ParameterInputs p;
  p["image_width"] = {format_double(clip.width), "dut clip " + clip.name};
  p["image_height"] = {format_double(clip.height), "dut clip " + clip.name};
  p["homography"] = {m + " 0 0 0 " + m + " 0 0 0 1", "dut clip " + clip.name + " (1 / px_per_m)"};
  // Cars: about 1.3 m from the box centre to the rear axle they turn about (a 4.5 m car's).
  p["rear_axle_offset"] = {"1.3", "dut: cars"};
  return p;
}

struct Tally {
  std::size_t frames = 0, moving = 0, standing = 0, executed = 0, executed_moving = 0, executed_standing = 0;
  double error_sum = 0.0, error_sum_moving = 0.0;
  std::vector<double> moving_errors;
};

// One family's gate over one clip's vehicles at one noise level.
void run_clip(PluginLoader& loader, const Family& family, double max_sigma, const DutClip& clip, std::size_t clip_index,
              double noise, std::size_t level, const DutHeadingSettings& settings, Tally& tally) {
  GateConfig config;
  config.hold_policy = {"hold_policy", kFreezeHoldClass, {}, "dut headings"};
  if (family.gated)
    config.proxies.push_back({"uncertainty",
                              "confgate/UncertaintyProxy",
                              {{"max_sigma", ParameterInput{format_double(max_sigma), "dut headings (swept)"}}},
                              "dut headings"});
  // The clip's geometry for the classes that declare it (the ann has none).
  ParameterInputs params;
  const ClassDescription described = loader.describe(family.predictor_class);
  for (const auto& [k, v] : clip_parameters(clip))
    for (const auto& spec : described.parameters)
      if (k == spec.name) params[k] = v;
  for (const auto& [k, v] : family.parameters) params[k] = v;
  const bool oriented = family.input == kOriented;
  GateCoreOptions options;
  options.naming = FieldNaming::kReplayCsv;
  std::size_t begin = 0;
  std::size_t vehicle_index = 0;
  while (begin < clip.frames.size()) {
    std::size_t end = begin;
    while (end < clip.frames.size() && clip.frames[end].vehicle == clip.frames[begin].vehicle) ++end;
    GateCore core(build_engine(loader, config), loader.create<sdk::HeadingPredictor>(family.predictor_class, params),
                  options);
    // The same draws for every family at a level: a fair comparison.
    std::mt19937_64 random(settings.seed ^ (clip_index * 0x9E3779B97F4A7C15ULL) ^ (vehicle_index << 20) ^
                           (level << 40));
    std::normal_distribution<double> normal(0.0, 1.0);
    for (std::size_t i = begin; i < end; ++i) {
      const DutVehicleFrame& v = clip.frames[i];
      std::array<double, 8> corners = v.corners;
      for (double& c : corners) c += noise * normal(random);
      DutBox box;
      if (!dut_box(corners, clip.width, clip.height, box)) continue;
      Sample s;
      s.sequence = static_cast<std::uint64_t>(v.frame + 1);
      s.stamp = static_cast<double>(v.frame) / clip.fps;
      s.stamp_ns = static_cast<std::int64_t>(std::llround(s.stamp * 1e9));
      s.cx = box.cx;
      s.cy = box.cy;
      s.area = box.area;
      s.aspect_ratio = box.aspect_ratio;
      if (oriented) {
        s.box_angle = box.box_angle;
        s.box_elongation = box.box_elongation;
      }
      const GateOutput out = core.on_sample(s, GateClock{s.stamp, std::numeric_limits<double>::quiet_NaN()});
      const bool moving = v.speed >= settings.moving_speed;
      ++tally.frames;
      tally.moving += moving ? 1 : 0;
      tally.standing += moving ? 0 : 1;
      if (out.decision.action != Action::kExecute) continue;
      const double error = std::fabs(sdk::wrap_deg(out.decision.command - v.theta_gt));
      ++tally.executed;
      tally.error_sum += error;
      if (moving) {
        ++tally.executed_moving;
        tally.error_sum_moving += error;
        tally.moving_errors.push_back(error);
      } else {
        ++tally.executed_standing;
      }
    }
    begin = end;
    ++vehicle_index;
  }
}

DutHeadingRow run_split(PluginLoader& loader, const Family& family, double max_sigma, const std::vector<DutClip>& clips,
                        const std::vector<std::size_t>& indices, const char* split, double noise, std::size_t level,
                        const DutHeadingSettings& settings) {
  Tally t;
  for (std::size_t c : indices) run_clip(loader, family, max_sigma, clips[c], c, noise, level, settings, t);
  DutHeadingRow row;
  row.family = family.name;
  row.input = family.input;
  row.split = split;
  row.noise_px = noise;
  row.max_sigma = family.gated ? max_sigma : 0.0;
  row.frames = t.frames;
  row.moving_frames = t.moving;
  const auto ratio = [](double a, std::size_t b) { return b ? a / static_cast<double>(b) : 0.0; };
  row.executed_all = ratio(static_cast<double>(t.executed), t.frames);
  row.mae_all = ratio(t.error_sum, t.executed);
  row.executed_moving = ratio(static_cast<double>(t.executed_moving), t.moving);
  row.mae_moving = ratio(t.error_sum_moving, t.executed_moving);
  row.standing_executed = ratio(static_cast<double>(t.executed_standing), t.standing);
  if (!t.moving_errors.empty()) {
    std::sort(t.moving_errors.begin(), t.moving_errors.end());
    row.p95_moving = t.moving_errors[std::min(
        t.moving_errors.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(t.moving_errors.size())))];
  }
  return row;
}

// ---- Failure models on the real tracks -------------------------------------

// One vehicle track of a trial, predicted after its bursts were injected.
struct FailureTrack {
  std::vector<Sample> samples;
  std::vector<FrameFault> marks;
  std::vector<double> truth;
  std::vector<bool> moving;
};

struct Composition {
  std::string name, parameter;
  bool gated = false;
  GateConfig config;
};

PluginConfig plugin(const std::string& id, const std::string& class_name, ParameterInputs parameters) {
  return {id, class_name, std::move(parameters), "dut failure models"};
}

ParameterInput value(double v) { return {format_double(v), "dut failure models"}; }

// The test clips' vehicle tracks under one failure model at one trial: the
// corners' boxes (oriented), the bursts, then the predictor on what is left.
std::vector<FailureTrack> failure_tracks(PluginLoader& loader, const std::vector<DutClip>& clips,
                                         const std::vector<std::size_t>& test_idx, const FailureModel& model,
                                         double level, std::uint64_t seed, double moving_speed) {
  std::vector<FailureTrack> tracks;
  std::vector<sdk::Observation> obs;
  std::vector<sdk::PredictionContext> features;
  std::vector<sdk::HeadingEstimate> headings;
  std::vector<std::size_t> seen;
  constexpr const char* kPredictor = "confgate/FusionHeadingPredictor";
  const ClassDescription described = loader.describe(kPredictor);
  for (std::size_t c : test_idx) {
    const DutClip& clip = clips[c];
    ParameterInputs params;
    for (const auto& [k, v] : clip_parameters(clip))
      for (const auto& spec : described.parameters)
        if (k == spec.name) params[k] = v;
    std::size_t begin = 0, vehicle_index = 0;
    while (begin < clip.frames.size()) {
      std::size_t end = begin;
      while (end < clip.frames.size() && clip.frames[end].vehicle == clip.frames[begin].vehicle) ++end;
      FailureTrack t;
      obs.clear();
      for (std::size_t i = begin; i < end; ++i) {
        const DutVehicleFrame& v = clip.frames[i];
        DutBox box;
        if (!dut_box(v.corners, clip.width, clip.height, box)) continue;
        sdk::Observation o;
        o.frame = v.frame;
        o.stamp = static_cast<double>(v.frame) / clip.fps;
        o.cx = box.cx;
        o.cy = box.cy;
        o.area = box.area;
        o.aspect_ratio = box.aspect_ratio;
        o.box_angle = box.box_angle;
        o.box_elongation = box.box_elongation;
        obs.push_back(o);
        t.truth.push_back(v.theta_gt);
        t.moving.push_back(v.speed >= moving_speed);
      }
      inject_before_prediction(model, level, clip.fps, seed ^ (c * 0x9E3779B97F4A7C15ULL) ^ (vehicle_index << 24), obs,
                               t.marks);
      seen.clear();
      for (std::size_t i = 0; i < obs.size(); ++i)
        if (t.marks[i] != FrameFault::kDropped) seen.push_back(i);
      features.assign(seen.size(), sdk::PredictionContext{});
      headings.assign(seen.size(), sdk::HeadingEstimate{});
      for (std::size_t k = 0; k < seen.size(); ++k) {
        const sdk::Observation& o = obs[seen[k]];
        features[k].box = {o.cx, o.cy, o.area, o.aspect_ratio};
        features[k].box_angle = o.box_angle;
        features[k].box_elongation = o.box_elongation;
        features[k].frame = o.frame;
        if (k > 0) features[k].dt = o.stamp - obs[seen[k - 1]].stamp;
      }
      auto predictor = loader.create<sdk::HeadingPredictor>(kPredictor, params);
      try {
        predictor->predict_batch(features, headings);
      } catch (...) {  // a predictor that throws: no prediction on these frames (held)
        std::fill(headings.begin(), headings.end(), sdk::HeadingEstimate{});
      }
      for (std::size_t k = 0; k < seen.size(); ++k) {
        obs[seen[k]].theta_hat = headings[k].heading;
        obs[seen[k]].heading_sigma = headings[k].sigma;
      }
      inject_after_prediction(obs, t.marks);
      for (const sdk::Observation& o : obs) {
        Sample s = sample_of_observation(o, static_cast<std::int64_t>(std::llround(o.stamp * 1e9)));
        s.heading_unknown = !std::isfinite(o.theta_hat);  // the predictor abstained, or a dropped frame
        t.samples.push_back(s);
      }
      tracks.push_back(std::move(t));
      begin = end;
      ++vehicle_index;
    }
  }
  return tracks;
}

// p95 of the issued command's error on moving frames, and the executed
// fraction of moving frames, for one composition over a trial's tracks.
std::pair<double, double> issued_p95(PluginLoader& loader, const Composition& comp,
                                     const std::vector<FailureTrack>& tracks, std::vector<double>& errors) {
  errors.clear();
  std::size_t moving = 0, executed = 0;
  GateCoreOptions options;
  options.naming = FieldNaming::kReplayCsv;
  for (const FailureTrack& t : tracks) {
    GateCore core(build_engine(loader, comp.config), nullptr, options);
    for (std::size_t i = 0; i < t.samples.size(); ++i) {
      const Sample& s = t.samples[i];
      const GateClock clock{s.stamp, std::numeric_limits<double>::quiet_NaN()};
      const GateOutput out = t.marks[i] == FrameFault::kDropped
                                 ? core.on_no_detection(s.sequence, s.stamp, clock, s.stamp_ns)
                                 : core.on_sample(s, clock);
      if (!t.moving[i]) continue;
      ++moving;
      executed += out.decision.action == Action::kExecute ? 1 : 0;
      if (std::isfinite(out.decision.command))
        errors.push_back(std::fabs(sdk::wrap_deg(out.decision.command - t.truth[i])));
    }
  }
  if (errors.empty()) return {std::numeric_limits<double>::quiet_NaN(), 0.0};
  const std::size_t k =
      std::min(errors.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(errors.size())));
  std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(k), errors.end());
  return {errors[k], moving ? static_cast<double>(executed) / static_cast<double>(moving) : 0.0};
}

std::vector<Composition> failure_compositions(double innovation_std, double max_sigma) {
  const PluginConfig freeze = plugin("hold_policy", kFreezeHoldClass, {});
  const PluginConfig innovation =
      plugin("innovation", "confgate/InnovationProxy", {{"measurement_std_deg", value(innovation_std)}});
  const PluginConfig uncertainty =
      plugin("uncertainty", "confgate/UncertaintyProxy", {{"max_sigma", value(max_sigma)}});
  std::vector<Composition> out;
  const auto add = [&](std::string name, std::string parameter, bool gated, std::vector<PluginConfig> proxies,
                       PluginConfig policy, int debounce) {
    Composition c{std::move(name), std::move(parameter), gated, {}};
    c.config.proxies = std::move(proxies);
    c.config.hold_policy = std::move(policy);
    c.config.hold_policy.id = "hold_policy";
    c.config.debounce_frames = debounce;
    out.push_back(std::move(c));
  };
  add("always", "", false, {}, freeze, 1);
  for (const BaselineSpec& b : default_baselines())
    for (double v : b.values) {
      PluginConfig policy = b.policy;
      policy.parameters[b.parameter] = value(v);
      add("always + " + b.policy.id, b.parameter + "=" + format_double(v), false, {}, policy, 1);
    }
  add("gate: uncertainty", "", true, {uncertainty}, freeze, 1);
  add("gate: innovation", "", true, {innovation}, freeze, 1);
  add("gate: innovation, debounce 3", "", true, {innovation}, freeze, 3);
  add("gate: innovation + uncertainty", "", true, {innovation, uncertainty}, freeze, 1);
  return out;
}

std::vector<DutFailureRow> run_dut_failures(PluginLoader& loader, const std::vector<DutClip>& clips,
                                            const std::vector<std::size_t>& test_idx,
                                            const DutHeadingSettings& settings, double innovation_std, double max_sigma,
                                            const std::function<void(const std::string&)>& say) {
  const std::vector<Composition> comps = failure_compositions(innovation_std, max_sigma);
  std::vector<DutFailureRow> rows;
  std::vector<double> errors;
  for (const FailureModel& model : default_failure_models()) {
    if (say) say("dut failure models: " + std::string(failure_name(model.kind)));
    std::vector<std::vector<std::optional<double>>> p95(comps.size()), executed(comps.size());
    for (int trial = 0; trial < settings.failure_trials; ++trial) {
      const std::uint64_t seed = settings.seed ^ (static_cast<std::uint64_t>(model.kind) + 1) * 0xD1B54A32D192ED03ULL ^
                                 (static_cast<std::uint64_t>(trial) << 32);
      const std::vector<FailureTrack> tracks =
          failure_tracks(loader, clips, test_idx, model, settings.failure_level, seed, settings.moving_speed);
      for (std::size_t c = 0; c < comps.size(); ++c) {
        const auto [p, e] = issued_p95(loader, comps[c], tracks, errors);
        if (std::isfinite(p)) p95[c].push_back(p);
        executed[c].push_back(e);
      }
    }
    for (std::size_t c = 0; c < comps.size(); ++c) {
      const Summary sp = summarize(p95[c]), se = summarize(executed[c]);
      DutFailureRow row;
      row.failure = std::string(failure_name(model.kind));
      row.composition = comps[c].name;
      row.parameter = comps[c].parameter;
      row.gated = comps[c].gated;
      row.p95 = sp.mean.value_or(std::numeric_limits<double>::quiet_NaN());
      row.p95_lo = sp.ci_lo.value_or(row.p95);
      row.p95_hi = sp.ci_hi.value_or(row.p95);
      row.executed_moving = se.mean.value_or(0.0);
      rows.push_back(std::move(row));
    }
  }
  return rows;
}
}  // namespace

DutHeadingResult run_dut_headings(PluginLoader& loader, const fs::path& dut_dir, const fs::path& ann_model,
                                  const DutHeadingSettings& settings,
                                  const std::function<void(const std::string&)>& say) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<DutClip> clips = read_dut(dut_dir);
  std::vector<std::string> names;
  for (const auto& c : clips) names.push_back(c.name);
  const std::vector<std::string> training = dut_training_clips(names);
  DutHeadingResult result;
  std::vector<std::size_t> train_idx, test_idx;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const bool trains = std::find(training.begin(), training.end(), clips[i].name) != training.end();
    (trains ? train_idx : test_idx).push_back(i);
    (trains ? result.training_clips : result.test_clips).push_back(clips[i].name);
    if (!(clips[i].px_per_m > 0))
      throw std::invalid_argument("DUT clip " + clips[i].name + " has no px_per_m in frames.csv");
  }
  const ParameterInputs ann{{"model", {ann_model.string(), "the dut source's trained ann"}},
                            {"precision", {"double", "dut headings"}}};
  const Family ann_family{"ann (paper, 4 features)", kAxisAligned, "confgate/AnnPredictor", ann, false};
  const DutHeadingRow ann_training = run_split(loader, ann_family, 0, clips, train_idx, "training", 0.0, 0, settings);
  result.ann_training_mae = ann_training.mae_all;
  ParameterInputs motion_ann = ann;
  motion_ann.erase("precision");
  motion_ann["sources"] = {"motion,ann", "dut headings"};
  motion_ann["ann_sigma"] = {format_double(1.25 * result.ann_training_mae), "1.25 x the ann's training MAE"};
  const std::vector<Family> families{
      ann_family,
      {"motion", kAxisAligned, "confgate/MotionHeadingPredictor", {}, false},
      {"fusion motion+ann", kAxisAligned, "confgate/FusionHeadingPredictor", motion_ann, false},
      {"oriented", kOriented, "confgate/OrientedBoxPredictor", {}, false},
      {"fusion motion+oriented", kOriented, "confgate/FusionHeadingPredictor", {}, false},
      {"gate: motion + uncertainty", kAxisAligned, "confgate/MotionHeadingPredictor", {}, true},
      {"gate: fusion motion+oriented + uncertainty", kOriented, "confgate/FusionHeadingPredictor", {}, true},
  };
  for (std::size_t level = 0; level < settings.corner_noise_px.size(); ++level) {
    const double noise = settings.corner_noise_px[level];
    if (say) say("dut headings: corner noise " + format_double(noise) + " px");
    for (const Family& f : families) {
      if (!f.gated) {
        result.rows.push_back(run_split(loader, f, 0.0, clips, test_idx, "test", noise, level, settings));
        result.rows.push_back(run_split(loader, f, 0.0, clips, train_idx, "training", noise, level, settings));
        continue;
      }
      // The sweep on both splits; the threshold chosen is the loosest whose
      // executed MAE on the training clips' moving frames meets the target.
      const double target = f.input == kOriented ? settings.target_mae_oriented : settings.target_mae_axis_aligned;
      const std::size_t first = result.rows.size();
      std::size_t chosen = first;  // the tightest, when none meets the target
      for (double s : settings.sigma_grid) {
        DutHeadingRow test = run_split(loader, f, s, clips, test_idx, "test", noise, level, settings);
        DutHeadingRow trained = run_split(loader, f, s, clips, train_idx, "training", noise, level, settings);
        test.chosen = trained.chosen = false;
        if (trained.mae_moving <= target && trained.executed_moving > 0) chosen = result.rows.size();
        result.rows.push_back(std::move(test));
        result.rows.push_back(std::move(trained));
      }
      result.rows[chosen].chosen = result.rows[chosen + 1].chosen = true;
    }
  }
  // The failure models on the best family's clean input: its gate's chosen
  // max_sigma, and the innovation proxy's measurement spread from the training clips.
  for (const auto& row : result.rows) {
    if (row.noise_px != 0.0) continue;
    if (row.family == "fusion motion+oriented" && row.split == "training")
      result.innovation_std_deg = 1.25 * row.mae_moving;
    if (row.family == "gate: fusion motion+oriented + uncertainty" && row.split == "test" && row.chosen)
      result.failure_max_sigma = row.max_sigma;
  }
  if (settings.failure_trials > 0 && result.innovation_std_deg > 0 && result.failure_max_sigma > 0)
    result.failures =
        run_dut_failures(loader, clips, test_idx, settings, result.innovation_std_deg, result.failure_max_sigma, say);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void write_dut_headings(const DutHeadingResult& r, const DutHeadingSettings& settings, const fs::path& out_dir) {
  fs::create_directories(out_dir);
  {
    OutputFile csv(out_dir / "headings.csv");
    csv.stream() << "family,input,split,corner_noise_px,max_sigma,frames,moving_frames,executed_all,mae_all,"
                    "executed_moving,mae_moving,p95_moving,standing_executed,chosen\n";
    for (const auto& row : r.rows) {
      std::string line;
      append_csv_field(line, row.family);
      csv.stream() << line << "," << row.input << "," << row.split << "," << format_double(row.noise_px) << ","
                   << format_double(row.max_sigma) << "," << row.frames << "," << row.moving_frames << ","
                   << format_double(row.executed_all) << "," << format_double(row.mae_all) << ","
                   << format_double(row.executed_moving) << "," << format_double(row.mae_moving) << ","
                   << format_double(row.p95_moving) << "," << format_double(row.standing_executed) << ","
                   << (row.chosen ? 1 : 0) << "\n";
    }
    csv.commit();
  }
  OutputFile md(out_dir / "headings.md");
  auto& o = md.stream();
  std::string test, training;
  for (const auto& c : r.test_clips) test += (test.empty() ? "" : ", ") + c;
  for (const auto& c : r.training_clips) training += (training.empty() ? "" : ", ") + c;
  char b[512];
  o << "# DUT: heading by predictor family\n\n"
    << "Evaluated on the clips never trained on (" << r.test_clips.size() << ": " << test << "); the ann is trained "
    << "on the others (" << training << "), and each gate's max_sigma is the loosest whose executed MAE on the "
    << "training clips' moving frames is at most " << format_double(settings.target_mae_axis_aligned)
    << " deg (axis-aligned input) or " << format_double(settings.target_mae_oriented)
    << " deg (oriented). Moving: EKF speed >= " << format_double(settings.moving_speed)
    << " m/s. Executed: the gate issued the heading (EXECUTE); the rest hold (NO_HEADING, PROXY_FAILED, ...). "
    << "Corner noise: Gaussian, on each corner coordinate.\n\n"
    << "| family | input | corner noise [px] | max_sigma [deg] | executed, all | MAE all [deg] | executed, moving "
       "| MAE moving [deg] | p95 moving [deg] | standing executed |\n"
    << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& row : r.rows) {
    if (row.split != "test" || !row.chosen) continue;
    std::snprintf(b, sizeof b, "| %s | %s | %g | %s | %.1f%% | %.2f | %.1f%% | %.2f | %.2f | %.1f%% |\n",
                  row.family.c_str(), row.input.c_str(), row.noise_px,
                  row.max_sigma > 0 ? format_double(row.max_sigma).c_str() : "-", 100 * row.executed_all, row.mae_all,
                  100 * row.executed_moving, row.mae_moving, row.p95_moving, 100 * row.standing_executed);
    o << b;
  }
  std::snprintf(b, sizeof b,
                "\nThe ann's MAE on its training clips: %.2f deg (its sigma in `fusion motion+ann`: 1.25x).\n",
                r.ann_training_mae);
  o << b;
  if (!r.failures.empty()) {
    OutputFile csv(out_dir / "failures.csv");
    csv.stream() << "failure,composition,parameter,gated,p95_issued_moving,p95_ci_lo,p95_ci_hi,executed_moving\n";
    for (const auto& f : r.failures) {
      std::string name;
      append_csv_field(name, f.composition);
      csv.stream() << f.failure << "," << name << "," << f.parameter << "," << (f.gated ? 1 : 0) << ","
                   << format_double(f.p95) << "," << format_double(f.p95_lo) << "," << format_double(f.p95_hi) << ","
                   << format_double(f.executed_moving) << "\n";
    }
    csv.commit();
    char intro[1200];
    std::snprintf(intro, sizeof intro,
                  "\n## Failure models on the test clips\n\n"
                  "`fusion motion+oriented` on the clean oriented boxes, each failure model at %g bursts per second "
                  "(the defaults' burst lengths), %d trials. p95 of the issued command's error on moving frames "
                  "(mean over trials, 95%% interval). Gates hold with freeze: `uncertainty` at max_sigma %g (chosen "
                  "above), `innovation` with measurement_std_deg %.3g (1.25 x the fusion's moving MAE on the "
                  "training clips). The baseline is the best always-execute + filter (ema, rate_limit, median) over "
                  "its whole grid, chosen on these test clips: a hindsight choice the gates do not get. All rows in "
                  "failures.csv.\n\n"
                  "| failure | best gate | p95 [deg] | best baseline | p95 [deg] | always, p95 [deg] | verdict |\n"
                  "|---|---|---:|---|---:|---:|---|\n",
                  settings.failure_level, settings.failure_trials, r.failure_max_sigma, r.innovation_std_deg);
    o << intro;
    for (std::size_t i = 0; i < r.failures.size();) {
      std::size_t j = i;
      const DutFailureRow *gate = nullptr, *base = nullptr, *always = nullptr;
      for (; j < r.failures.size() && r.failures[j].failure == r.failures[i].failure; ++j) {
        const DutFailureRow& f = r.failures[j];
        if (!std::isfinite(f.p95)) continue;
        if (f.composition == "always") always = &f;
        const DutFailureRow*& best = f.gated ? gate : base;
        if (!best || f.p95 < best->p95) best = &f;
      }
      if (gate && base) {
        const char* verdict = gate->p95_hi < base->p95_lo   ? "**gate better**"
                              : base->p95_hi < gate->p95_lo ? "**baseline better**"
                                                            : "no difference at 95%";
        const std::string base_name = base->composition + (base->parameter.empty() ? "" : " (" + base->parameter + ")");
        std::snprintf(b, sizeof b, "| %s | %s | %.2f [%.2f, %.2f] | %s | %.2f [%.2f, %.2f] | %.2f | %s |\n",
                      r.failures[i].failure.c_str(), gate->composition.c_str(), gate->p95, gate->p95_lo, gate->p95_hi,
                      base_name.c_str(), base->p95, base->p95_lo, base->p95_hi, always ? always->p95 : 0.0, verdict);
        o << b;
      }
      i = j;
    }
  }
  md.commit();
}

}  // namespace confgate::evaluation
