// confgate sim: simulated (or real) footage -> replay CSV, optionally with
// predictions and rendered frames.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <dlfcn.h>

#include "commands.hpp"
#include "confgate/core/features.hpp"
#include "confgate/core/gate_builder.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/core/paths.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/io/detections_csv.hpp"
#include "confgate/io/output_file.hpp"
#include "confgate/io/predictor_runner.hpp"
#include "confgate/presets/paper_gate.hpp"
#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/detection_source.hpp"
#include "frame_renderer.hpp"

namespace confgate::cli {
namespace {

struct SimOptions {
  std::string scenario = "tour";
  long long frames = 12000;
  long long seed = 1;
  std::string mode = "geometric";
  std::string input;
  std::string detector = "color";
  std::vector<std::string> source_params;
  std::string predictor, model;
  std::vector<std::string> predictor_params;
  std::string render_dir;
  long long render_every = 1;
  std::string out;
  bool quiet = false;
};

// The PNG writer is a separate library, loaded on first use (see frame_renderer.hpp).
confgate_render_fn load_renderer() {
  const auto file = core::runtime_library_directory() / "libconfgate_render.so";
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);  // kept for the process lifetime
  if (!handle) throw std::runtime_error("--render needs " + file.string() + ": " + dlerror());
  auto fn = reinterpret_cast<confgate_render_fn>(dlsym(handle, CONFGATE_RENDER_SYMBOL));
  if (!fn) throw std::runtime_error(file.string() + " does not export " CONFGATE_RENDER_SYMBOL);
  return fn;
}

core::ParameterInputs source_parameters(const SimOptions& o) {
  core::ParameterInputs p;
  const auto set = [&](const char* k, const std::string& v, const char* flag) { p[k] = core::ParameterInput{v, flag}; };
  if (o.input.empty()) {
    set("scenario", o.scenario, "--scenario");
    set("frames", std::to_string(o.frames), "--frames");
    set("seed", std::to_string(o.seed), "--seed");
    set("mode", o.mode, "--mode");
  } else {
    set("input", o.input, "--input");
    if (o.detector != "dnn") set("detector", o.detector, "--detector");  // DnnDetector: --source-param model=...
  }
  for (const auto& s : o.source_params) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument("--source-param expects key=value, got '" + s + "'");
    p[s.substr(0, eq)] = core::ParameterInput{s.substr(eq + 1), "--source-param " + s};
  }
  return p;
}

void run(const SimOptions& o) {
  const io::NamedPath inputs[] = {{"--input", o.input}, {"--model", o.model}};
  const io::NamedPath outputs[] = {{"--out", o.out}};
  io::check_distinct_paths(inputs, outputs);
  core::PluginLoader loader(core::PluginLoader::default_search_path());
  const std::string source_class = o.input.empty()       ? "confgate/SimulatedCamera"
                                   : o.detector == "dnn" ? "confgate/DnnDetector"
                                                         : "confgate/VideoDetector";
  core::PluginPtr<sdk::DetectionSource> source;
  try {
    source = loader.create<sdk::DetectionSource>(source_class, source_parameters(o));
  } catch (const core::PluginError& e) {
    throw std::runtime_error(source_class + ": " + e.what());
  }
  core::PluginPtr<sdk::HeadingPredictor> predictor;
  if (!o.predictor.empty()) predictor = io::load_predictor(loader, o.predictor, o.model, o.predictor_params);
  std::optional<core::DecisionEngine> gate;
  confgate_render_fn render = nullptr;
  if (!o.render_dir.empty()) {
    std::filesystem::create_directories(o.render_dir);
    render = load_renderer();
    if (predictor) gate.emplace(core::build_engine(loader, presets::paper_gate()));
  }

  // Rows are collected first: theta_gt is written only if the source knows it.
  struct Row {
    sdk::Detection d;
    sdk::BoxFeatures f;
    double theta_hat;
  };
  std::vector<Row> rows;
  std::int64_t frames = 0, missed = 0;
  bool has_truth = false;
  const auto start = std::chrono::steady_clock::now();
  sdk::Detection d;
  double previous_stamp = std::numeric_limits<double>::quiet_NaN();
  for (;;) {
    const sdk::SourceStatus status = source->next(d);
    if (status == sdk::SourceStatus::kEnd) break;
    if (status == sdk::SourceStatus::kError) throw std::runtime_error(source->error_message());
    ++frames;
    has_truth |= std::isfinite(d.theta_gt);
    double theta_hat = std::numeric_limits<double>::quiet_NaN();
    std::optional<core::Decision> decision;
    if (core::has_box(d)) {
      const sdk::BoxFeatures f = core::features_of(d);
      sdk::HeadingEstimate estimate;
      if (predictor) {
        sdk::PredictionContext context = core::context_of(d);
        context.dt = d.stamp - previous_stamp;  // NaN for the first frame
        previous_stamp = d.stamp;
        estimate = predictor->predict(context);
        theta_hat = estimate.heading;
      }
      if (gate && std::isfinite(theta_hat)) {
        sdk::Observation obs{d.frame, f.cx, f.cy, f.area, f.aspect_ratio, theta_hat, d.stamp, d.score};
        obs.box_angle = d.box_angle;
        obs.box_elongation = d.box_elongation;
        obs.heading_sigma = estimate.sigma;
        decision = gate->step(obs);
      }
      rows.push_back({d, f, theta_hat});
    } else {
      ++missed;
    }
    if (render && (d.frame % o.render_every) == 0) {
      sdk::ImageView view;
      const bool has_image = source->image(view);
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(d.frame));
      const std::string file = (std::filesystem::path(o.render_dir) / name).string();
      confgate_render_request request{has_image ? &view : nullptr,
                                      &d,
                                      theta_hat,
                                      decision ? 1 : 0,
                                      decision && decision->action == core::Action::kExecute ? 1 : 0,
                                      decision ? decision->hold_count : 0u,
                                      decision ? decision->command : 0.0,
                                      file.c_str()};
      char error[512];
      if (render(&request, error, sizeof error) != 0) throw std::runtime_error(error);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  io::OutputFile writer(o.out);
  auto& out = writer.stream();
  bool oriented = false;
  for (const Row& r : rows) oriented = oriented || std::isfinite(r.d.box_angle);
  const io::DetectionCsvColumns columns{
      .theta_gt = has_truth, .theta_hat = static_cast<bool>(predictor), .oriented = oriented};
  io::write_detection_csv_header(out, columns);
  for (const Row& r : rows) io::write_detection_csv_row(out, r.d, r.f, columns, r.theta_hat);
  writer.commit();
  if (!o.quiet)
    std::printf("confgate sim: %lld frames (%lld without a box, not written), %.0f frames/s -> %s\n",
                static_cast<long long>(frames), static_cast<long long>(missed),
                static_cast<double>(frames) / std::max(seconds, 1e-9), o.out.c_str());
}

}  // namespace

void add_sim_command(CLI::App& app) {
  auto o = std::make_shared<SimOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sim", "Simulate a UAV camera watching a UGV (or detect it in your footage) and write a replay CSV");
  cmd->add_option("--scenario", o->scenario, "loop, figure8, stop_and_go, approach_retreat, tour")
      ->capture_default_str();
  cmd->add_option("--frames", o->frames, "number of frames")->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed (same seed, same sequence)")->capture_default_str();
  cmd->add_option("--mode", o->mode, "geometric (projected box + noise model) or vision (rendered + detected)")
      ->check(CLI::IsMember({"geometric", "vision"}))
      ->capture_default_str();
  cmd->add_option("--input", o->input, "your footage instead of the simulator: video file, image folder or pattern");
  cmd->add_option("--detector", o->detector,
                  "pixel detector for --input: color, background, or dnn (your ONNX detector: --source-param "
                  "model=FILE layout=yolov8 class_index=N, see plugins describe confgate/DnnDetector)")
      ->check(CLI::IsMember({"color", "background", "dnn"}));
  cmd->add_option("--source-param", o->source_params, "key=value for the source plugin (see plugins describe)");
  cmd->add_option("--predictor", o->predictor, "add theta_hat: ann, onnx, pinhole or a class name");
  cmd->add_option("--model", o->model, "model file of the predictor");
  cmd->add_option("--param", o->predictor_params, "key=value for the predictor plugin");
  cmd->add_option("--render", o->render_dir, "write PNG frames with the box and headings drawn");
  cmd->add_option("--render-every", o->render_every, "render every Nth frame")->check(CLI::PositiveNumber);
  cmd->add_option("--out", o->out, "output CSV")->required();
  cmd->add_flag("-q,--quiet", o->quiet, "print nothing on success");
  cmd->callback([o] { run(*o); });
}

}  // namespace confgate::cli
