// confgate replay INPUT.csv [...]: run a recorded sequence through a gate.
#include <cstdio>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "confgate/core/gate_builder.hpp"
#include "confgate/core/gate_config.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/core/paths.hpp"
#include "confgate/core/text.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/io/output_file.hpp"
#include "confgate/io/predictor_runner.hpp"
#include "confgate/io/replay.hpp"
#include "confgate/io/replay_input.hpp"
#include "confgate/node/bag_input.hpp"
#include "confgate/presets/paper_gate.hpp"

namespace confgate::cli {
namespace {

struct ReplayFlags {
  bool config_reference = false;
  std::string input;
  std::string config;
  std::string gate;
  std::string policy;
  std::optional<double> tau_area, tau_sigma, alpha, rho;
  std::optional<long long> window, max_hold;
  std::optional<std::uint32_t> debounce_frames;
  std::string predictor, model;
  std::vector<std::string> predictor_params;
  std::string decisions_out;
  std::string metrics_out;
  bool quiet = false;
  bool strict = false;
  double prediction_limit_deg = 360.0;
  std::optional<double> escalate_after_s;
  std::uint32_t resume_frames = 5;
  // MCAP (rosbag2) input
  std::string topic;
  node::VisionInput vision;
};

std::string text(double v) { return core::format_double(v); }

void run(const ReplayFlags& o) {
  using namespace confgate::core;
  using namespace confgate::presets;
  using namespace confgate::io;
  GateConfig config = o.config.empty() ? paper_gate() : read_gate_config_over_paper(o.config);
  if (!o.gate.empty()) select_gate_variant(config, *parse_gate_variant(o.gate));
  if (!o.policy.empty()) select_hold_policy(config, o.policy == "freeze" ? kFreezeHoldClass : kBlendHoldClass);
  if (o.tau_area) override_parameter(config, kAreaProxyClass, "tau_area", text(*o.tau_area), "--tau-area");
  if (o.tau_sigma) override_parameter(config, kStabilityProxyClass, "tau_sigma", text(*o.tau_sigma), "--tau-sigma");
  if (o.window) override_parameter(config, kStabilityProxyClass, "window", std::to_string(*o.window), "--window");
  if (o.alpha) override_parameter(config, kBlendHoldClass, "alpha", text(*o.alpha), "--alpha");
  if (o.rho) override_parameter(config, kBlendHoldClass, "rho", text(*o.rho), "--rho");
  if (o.max_hold) override_parameter(config, kBlendHoldClass, "max_hold", std::to_string(*o.max_hold), "--max-hold");
  if (o.debounce_frames) config.debounce_frames = *o.debounce_frames;

  PluginLoader loader(PluginLoader::default_search_path());
  const std::string file = o.input.empty() ? default_dataset().string() : o.input;
  // Refused before anything is read or written: an output that is an input or another output.
  const NamedPath inputs[] = {{"the input", file}, {"--config", o.config}, {"--model", o.model}};
  const NamedPath outputs[] = {{"--out", o.decisions_out}, {"--metrics", o.metrics_out}};
  if (o.decisions_out == "-" && o.metrics_out == "-")
    throw std::invalid_argument(
        "--out - and --metrics - would mix CSV rows and JSON on standard output; send one "
        "of them to a file");
  check_distinct_paths(inputs, outputs);
  io::ReplayOptions replay;
  replay.limits.prediction_limit_deg = o.prediction_limit_deg;
  if (o.escalate_after_s) replay.escalation = {*o.escalate_after_s, true, o.resume_frames};
  replay.keep_rows = !o.decisions_out.empty();  // metrics only: nothing per row to write
  node::check_named_mcap_is_mcap(file);
  const bool bag = node::is_mcap_file(file);
  if (!bag && (!o.topic.empty() || o.vision.image_width > 0 || o.vision.image_height > 0 || !o.vision.class_id.empty()))
    throw std::invalid_argument("--topic, --image-width, --image-height and --class-id are for MCAP (rosbag2) input; " +
                                file + " is not an MCAP file");
  // CSV input streams through in chunks: read, predict, decide, write, with
  // memory bounded whatever the file's length. A bag is one chunk.
  std::optional<ReplayInputReader> reader;
  ReplayInput chunk;
  std::string predictor_name = o.predictor, model_name = o.model;
  if (bag) {
    chunk = node::read_bag_replay_input(file, {o.topic, o.vision});
    if (!chunk.warning.empty()) std::fprintf(stderr, "confgate replay: warning: %s\n", chunk.warning.c_str());
    // A ROS 2 detector's boxes (Detection2DArray) carry no heading: what a
    // gate node does then, predict with the embedded model, unless told otherwise.
    if (!chunk.has_theta_hat && predictor_name.empty()) {
      predictor_name = "ann";
      model_name = "default";
      if (!o.quiet)
        std::fprintf(stderr,
                     "confgate replay: the bag's detections carry no prediction: predicting with the "
                     "embedded model (--predictor ann --model default; name another with --predictor)\n");
    }
  } else {
    reader.emplace(file, ReplayInputOptions{.require_theta_hat = o.predictor.empty(),
                                            .validate_samples = o.strict,
                                            .limits = replay.limits,
                                            // Parsing is most of a replay's work: a second core shares it.
                                            .parse_threads = 1});
  }
  std::optional<StreamPredictors> predictors;
  if (!predictor_name.empty()) {
    const std::string model =
        model_name == "default" ? (core::data_directory() / "models" / "default_ann.yml").string() : model_name;
    predictors.emplace(predictor_factory(loader, predictor_name, model, o.predictor_params));
  }
  constexpr std::size_t kChunkRows = 16384;
  const auto next_chunk = [&] { return !bag && reader->next(chunk, kChunkRows); };
  bool more = bag || next_chunk();
  ReplayRunner runner(loader, config, replay, chunk.has_ground_truth);
  std::optional<DecisionsWriter> decisions;
  if (!o.decisions_out.empty())
    decisions.emplace(o.decisions_out, runner.proxy_ids(), runner.proxy_classes(), chunk.has_stamp);
  ReplayRows rows;
  for (; more; more = next_chunk()) {
    if (predictors) predictors->predict_into(chunk);
    runner.run(chunk, rows);
    if (decisions) decisions->write_async(chunk, rows);  // formatted on a second core while the next is decided
  }
  const ReplaySummary summary = runner.summary();
  // Files appear only once the whole run succeeded (written aside, then renamed).
  if (decisions) decisions->commit();
  if (!o.metrics_out.empty()) write_metrics_json(o.metrics_out, summary.metrics);
  // A table on stdout would corrupt an output written there.
  const bool stdout_taken = o.decisions_out == "-" || o.metrics_out == "-";
  if (!o.quiet && !stdout_taken) {
    std::printf("confgate replay: %s (%zu stream%s, %zu frames)\ngate:\n%s\n%s", file.c_str(), summary.streams.size(),
                summary.streams.size() == 1 ? "" : "s", summary.rows, describe_gate(loader, config).c_str(),
                format_metrics_table(file, summary).c_str());
  }
}

}  // namespace

void add_replay_command(CLI::App& app) {
  auto options = std::make_shared<ReplayFlags>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "Replay a recorded sequence (CSV, or a rosbag2 MCAP file) through a gate and report metrics");
  cmd->add_option("input", options->input,
                  "CSV with frame,cx,cy,area,aspect_ratio,theta_hat[,theta_gt,stream,...], or an MCAP file "
                  "(rosbag2) with confgate_msgs/Detection or vision_msgs/Detection2DArray messages; "
                  "default: the embedded default dataset")
      ->check(CLI::ExistingFile);
  cmd->add_option("--topic", options->topic,
                  "MCAP input: the ROS topic to gate (e.g. /uav1/detections); default: the only detection topic");
  cmd->add_option("--image-width", options->vision.image_width, "MCAP Detection2DArray input: image width [px]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--image-height", options->vision.image_height, "MCAP Detection2DArray input: image height [px]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--class-id", options->vision.class_id,
                  "MCAP Detection2DArray input: the tracked object's class (default: any)");
  cmd->add_option("--min-score", options->vision.min_score,
                  "MCAP Detection2DArray input: hypotheses below this score do not count")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--config", options->config,
                  "gate YAML (proxies and hold policy as plugins; keys: confgate replay --config-reference)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--config-reference", options->config_reference,
                "print every key of the gate YAML (type, values, default, meaning) as a Markdown table");
  cmd->add_option("--gate", options->gate, "paper gate variant (replaces the config's proxies)")
      ->check(CLI::IsMember({"always", "area", "stability", "full"}));
  cmd->add_option("--policy", options->policy, "HOLD policy")->check(CLI::IsMember({"freeze", "blend"}));
  cmd->add_option("--tau-area", options->tau_area, "area threshold (fraction of image area)");
  cmd->add_option("--tau-sigma", options->tau_sigma, "stability threshold [deg]");
  cmd->add_option("--window", options->window, "stability window k [frames]");
  cmd->add_option("--debounce-frames", options->debounce_frames,
                  "passing frames in a row before EXECUTE resumes after a HOLD (default 1, or the config's)")
      ->check(CLI::Range(1u, static_cast<std::uint32_t>(core::kMaxDebounceFrames)));
  cmd->add_option("--alpha", options->alpha, "blend factor for short holds");
  cmd->add_option("--rho", options->rho, "blend factor after max-hold held frames");
  cmd->add_option("--max-hold", options->max_hold, "held frames blended with alpha [frames]");
  cmd->add_option("--predictor", options->predictor,
                  "predict theta_hat from the features: ann, onnx, pinhole or a class");
  cmd->add_option("--model", options->model, "model file of the predictor (default: the embedded ANN model)");
  cmd->add_option("--param", options->predictor_params, "key=value for the predictor plugin");
  cmd->add_option("--out", options->decisions_out, "write per-frame decisions (CSV; - for standard output)");
  cmd->add_option("--metrics", options->metrics_out, "write metrics (JSON; - for standard output)");
  cmd->add_option("--prediction-limit", options->prediction_limit_deg,
                  "reject predictions with |theta_hat| above this [deg] instead of wrapping them (180 to 1e6)")
      ->check([](const std::string& text) {
        // 180 at least: a tighter limit rejects real headings (and NaN or 0 would reject every frame).
        const std::optional<double> v = core::parse_double(text);
        return v && *v >= 180.0 && *v <= 1e6
                   ? std::string()
                   : "--prediction-limit takes a number of degrees from 180 to 1e6, got " + core::quote_field(text);
      });
  cmd->add_option("--escalate-after", options->escalate_after_s,
                  "a HOLD period longer than this (by the stamp column) becomes SAFE, as in a gate node [s]")
      ->check(CLI::Range(0.0, 1e9));
  cmd->add_option("--resume-frames", options->resume_frames, "consecutive EXECUTE frames that end SAFE")
      ->check(CLI::Range(1, 1000000));
  cmd->add_flag("-q,--quiet", options->quiet, "print nothing on success");
  cmd->add_flag("--strict", options->strict,
                "stop at the first bad sample (NaN/Inf, area outside (0,1], centre far outside, frame or stamp going "
                "back) instead of rejecting it: the frame HOLDs and is counted");
  cmd->callback([options] {
    if (options->config_reference) {
      std::ostringstream table;
      core::write_gate_config_reference(presets::paper_gate(), table);
      std::fputs(table.str().c_str(), stdout);
      return;
    }
    run(*options);
  });
}

}  // namespace confgate::cli
