#include "confgate/evaluation/dut_headings.hpp"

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
#include "confgate/io/csv.hpp"
#include "confgate/io/dut_import.hpp"
#include "confgate/io/output_file.hpp"
#include "confgate/sdk/angles.hpp"

namespace confgate::runtime {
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
  md.commit();
}

}  // namespace confgate::runtime
