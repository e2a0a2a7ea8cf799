// confgate eval [--config experiment.yaml] [--data DATA.csv] --out DIR
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <system_error>

#include "commands.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/evaluation/dut_headings.hpp"
#include "confgate/evaluation/eval_report.hpp"
#include "confgate/evaluation/evaluation.hpp"
#include "confgate/evaluation/experiment.hpp"
#include "confgate/evaluation/risk_validity.hpp"
#include "confgate/evaluation/source_comparison.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/io/output_file.hpp"
#include "module_commands.hpp"

namespace confgate::cli {
namespace {

struct EvalOptions {
  std::string config, data, out = "eval-output", dut, cache;
  bool vision = false, config_reference = false;
  std::optional<int> trials;
  std::optional<double> tau_area, tau_sigma;
  bool no_figures = false, quiet = false, no_closed_loop = false;
  std::optional<int> risk_validity;  // pairs of simulated tours
};

// A progress bar with ETA on a terminal; nothing in CI or when piped.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO) && std::getenv("CI") == nullptr) {}
  void operator()(std::size_t done, std::size_t total) {
    if (!enabled_) return;
    std::lock_guard lock(mutex_);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done > 0 ? elapsed * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
    const int width = 40, filled = static_cast<int>(width * done / total);
    std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu trials  %.1f s elapsed, ETA %.1f s ", filled,
                 "########################################", width - filled, "", done, total, elapsed, eta);
    if (done == total) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

void run(const EvalOptions& o) {
  evaluation::ExperimentConfig config =
      o.config.empty() ? evaluation::default_experiment() : evaluation::read_experiment_config(o.config);
  if (!o.data.empty()) {
    config.data = o.data;
    if (config.predictor == "ann" && config.predictor_model.empty())
      throw std::invalid_argument(
          "--data with the ann predictor needs its model: set experiment.predictor.model in "
          "a --config file (train one with `confgate train`)");
  }
  if (o.trials) config.trials = *o.trials;
  if (o.no_closed_loop) config.closed_loop.enabled = false;
  if (o.vision) config.sources.vision.enabled = true;
  if (!o.dut.empty()) config.sources.dut = o.dut;
  if (!o.cache.empty()) config.sources.cache = o.cache;
  if (o.tau_area || o.tau_sigma) {
    if (!(o.tau_area && o.tau_sigma)) throw std::invalid_argument("--tau-area and --tau-sigma go together");
    config.tau_area = o.tau_area;
    config.tau_sigma = o.tau_sigma;
  }
  // Every file the run writes into --out, against every file it reads.
  const std::filesystem::path out(o.out);
  const io::NamedPath inputs[] = {
      {"the data", config.data}, {"--config", o.config}, {"the predictor model", config.predictor_model}};
  const io::NamedPath outputs[] = {{"--out (results.csv)", out / "results.csv"},
                                   {"--out (results.json)", out / "results.json"},
                                   {"--out (calibration.csv)", out / "calibration.csv"},
                                   {"--out (timeseries.csv)", out / "timeseries.csv"},
                                   {"--out (tables.md)", out / "tables.md"},
                                   {"--out (report.md)", out / "report.md"},
                                   {"--out (closed_loop.csv)", out / "closed_loop.csv"},
                                   {"--out (closed_loop_trajectories.csv)", out / "closed_loop_trajectories.csv"},
                                   {"--out (sources.md)", out / "sources.md"},
                                   {"--out (sources.csv)", out / "sources.csv"}};
  io::check_distinct_paths(inputs, outputs);
  // Before the run: a folder that cannot be made is said in words, not as a filesystem_error after minutes.
  {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec || !std::filesystem::is_directory(out))
      throw std::invalid_argument("--out " + out.string() + ": " +
                                  (std::filesystem::exists(out) && !std::filesystem::is_directory(out)
                                       ? std::string("is not a folder (a file or device is there)")
                                       : "cannot be made as a folder (" + ec.message() + ")") +
                                  "; name a folder for the results");
  }
  core::PluginLoader loader(core::PluginLoader::default_search_path());
  if (o.risk_validity) {
    // Only the certificate's validity study: calibrate on one tour, test on another, pair after pair.
    evaluation::RiskValiditySettings settings;
    settings.pairs = *o.risk_validity;
    if (config.calibration.method == "risk") settings.risk = config.calibration.risk;
    Progress progress(!o.quiet);
    const evaluation::RiskValidityResult r = evaluation::run_risk_validity(
        loader, settings, [&](int done, int total) { progress(static_cast<std::size_t>(done), total); });
    evaluation::write_risk_validity(r, out);
    char oracle[64];
    if (r.oracle.found)
      std::snprintf(oracle, sizeof oracle, "%.1f%%", 100 * r.oracle.mean_exec);
    else
      std::snprintf(oracle, sizeof oracle, "none valid");
    if (!o.quiet)
      std::printf(
          "confgate eval: risk validity: test risk above %g in %zu of %zu pairs (95%% interval %.1f-%.1f%%), "
          "mean executed %.1f%% (hindsight bound %.1f%%; population oracle %s) -> %s\n",
          settings.risk.alpha, r.exceeded, r.pairs.size(), 100 * r.exceed_lo, 100 * r.exceed_hi, 100 * r.mean_exec,
          100 * r.mean_hindsight, oracle, (out / "risk_validity.md").string().c_str());
    return;
  }
  const bool more_sources = config.sources.vision.enabled || !config.sources.dut.empty();
  if (more_sources && config.predictor != "ann")
    throw std::invalid_argument(
        "vision and dut sources train an ann predictor of their own: experiment.predictor "
        "must be ann to compare like with like (it is '" +
        config.predictor + "')");
  const auto say = [&](const std::string& stage) {
    if (!o.quiet) std::fprintf(stderr, "confgate eval: %s\n", stage.c_str());
  };
  const auto run_one = [&](const evaluation::ExperimentConfig& c, const std::filesystem::path& dir) {
    Progress progress(!o.quiet);
    evaluation::ExperimentResult r =
        evaluation::run_experiment(c, loader, [&](std::size_t d, std::size_t t) { progress(d, t); });
    evaluation::write_experiment(r, c, dir);
    return r;
  };
  const evaluation::ExperimentResult result = run_one(config, out);
  std::vector<evaluation::SourceRun> runs;
  if (more_sources) {
    runs.push_back({"", config.data.empty() ? "sim geometric" : config.data.filename().string(),
                    config.data.empty() ? "a simulated tour of its own (seed 1; evaluated: seed 2026)" : "", false, 0.0,
                    result});
    const std::filesystem::path cache =
        config.sources.cache.empty() ? evaluation::default_cache_directory() : config.sources.cache;
    const auto add = [&](const evaluation::PreparedSource& source, const char* closed_loop_note) {
      evaluation::ExperimentConfig c = config;
      c.data = source.data;
      c.predictor_model = source.model.string();
      c.predictor_params.clear();
      c.closed_loop.enabled = false;
      say(source.id + ": running the protocol on " + source.data.string());
      evaluation::SourceRun run{source.id,         source.title,   source.training_rule,
                                source.from_cache, source.seconds, run_one(c, out / source.id)};
      run.result.closed_loop.note = closed_loop_note;
      runs.push_back(std::move(run));
    };
    if (config.sources.vision.enabled)
      add(evaluation::prepare_vision_source(config.sources.vision, config.sources.training_iterations, cache, loader,
                                            say),
          "not run: the closed loop steers the geometric simulator; rendering each trial's frames is not built");
    if (!config.sources.dut.empty()) {
      const evaluation::PreparedSource dut =
          evaluation::prepare_dut_source(config.sources.dut, config.sources.training_iterations, cache, say);
      add(dut, "not run: recorded tracks cannot be steered");
      // Every predictor family on the same clips, through the gate: headings.md beside the protocol's tables.
      const evaluation::DutHeadingSettings settings;
      const evaluation::DutHeadingResult headings =
          evaluation::run_dut_headings(loader, config.sources.dut, dut.model, settings, say);
      evaluation::write_dut_headings(headings, settings, out / dut.id);
      say("dut: heading by predictor family -> " + (out / dut.id / "headings.md").string() + " (" +
          core::format_double(std::round(headings.seconds * 10) / 10) + " s)");
    }
    evaluation::write_source_comparison(runs, out);
    // The DUT's heading table, beside the protocol's comparison.
    if (!config.sources.dut.empty()) {
      std::ifstream headings(out / "dut" / "headings.md");
      std::ofstream sources(out / "sources.md", std::ios::app);
      sources << "\n#" << headings.rdbuf();
    }
  } else {
    // A comparison left by an earlier run would be plotted and read as this run's.
    for (const char* stale : {"sources.md", "sources.csv", "sources.png"}) std::filesystem::remove(out / stale);
  }
  std::string figures = "figures skipped";
  if (!o.no_figures) {
    for (const auto& r : runs)
      if (!r.id.empty())
        if (const std::string problem = evaluation::plot_experiment(out / r.id); !problem.empty())
          throw std::runtime_error(problem);
    const std::string problem = evaluation::plot_experiment(o.out);
    if (!problem.empty()) throw std::runtime_error(problem);
    figures = "figures written";
  }
  if (o.quiet) return;
  std::string thresholds;
  for (const auto& t : result.calibration.thresholds)
    thresholds += " " + t.proxy + "." + t.parameter + "=" + core::format_double(t.value);
  std::printf("confgate eval: %zu calibration + %zu test frames, %zu gates x %zu policies,%s (%s)\n",
              result.calibration_frames, result.test_frames, result.gates.size(), result.policies.size(),
              thresholds.c_str(), result.calibration.how.c_str());
  std::printf("  %zu result rows in %.1f s on %u threads (closed loop: %s); %s -> %s/report.md\n", result.rows.size(),
              result.seconds, result.threads,
              result.closed_loop.ran ? (std::to_string(result.closed_loop.rows.size()) + " rows in " +
                                        core::format_double(std::round(result.closed_loop.seconds * 10) / 10) + " s")
                                           .c_str()
                                     : result.closed_loop.note.c_str(),
              figures.c_str(), o.out.c_str());
  for (const auto& f : evaluation::protocol_findings(result))
    if (f.rfind("**", 0) == 0) std::printf("  %s\n", f.c_str());  // warnings and flags
  for (const auto& c : evaluation::check_paper_claims(result))
    std::printf("  [%s] %s (%s)\n", c.holds ? "holds" : "FAILS", c.claim.c_str(), c.evidence.c_str());
  for (const auto& r : runs) {
    if (r.id.empty()) continue;
    std::size_t holds = 0;
    const auto claims = evaluation::check_paper_claims(r.result);
    for (const auto& c : claims) holds += c.holds;
    std::printf("  %s: %zu calibration + %zu test frames, %zu of %zu claims hold -> %s/report.md\n", r.title.c_str(),
                r.result.calibration_frames, r.result.test_frames, holds, claims.size(), (out / r.id).string().c_str());
  }
  if (!runs.empty()) std::printf("  side by side -> %s\n", (out / "sources.md").string().c_str());
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand("eval", module_command_description("eval"));
  cmd->add_option("--config", o->config, "experiment YAML (keys: confgate eval --config-reference)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--config-reference", o->config_reference,
                "print every key of the experiment YAML (type, values, default, meaning) as a Markdown table");
  cmd->add_option("--data", o->data, "CSV with features and theta_gt; default: the embedded default dataset")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--trials", o->trials, "Monte Carlo trials per noise level (default 50)")->check(CLI::PositiveNumber);
  cmd->add_option("--tau-area", o->tau_area, "fix tau_area instead of calibrating (with --tau-sigma)");
  cmd->add_option("--tau-sigma", o->tau_sigma, "fix tau_sigma [deg] instead of calibrating (with --tau-area)");
  cmd->add_flag("--no-figures", o->no_figures, "skip the matplotlib figures");
  cmd->add_flag("--no-closed-loop", o->no_closed_loop, "skip the closed-loop evaluation");
  cmd->add_flag("--vision", o->vision,
                "also run on vision-mode data (rendered and detected; generated once, then cached)");
  cmd->add_option("--dut", o->dut, "also run on the DUT tracks in this folder (imported once, then cached)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--cache", o->cache, "cache folder for generated sources (default ~/.cache/confgate/eval)");
  cmd->add_option("--risk-validity", o->risk_validity,
                  "only the risk certificate's validity study: this many pairs of simulated tours, calibrated with "
                  "method risk on one and tested on the other (risk_validity.md, .csv); the --config's "
                  "calibration.error_deg/alpha/delta/block_frames when it sets method: risk")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("-q,--quiet", o->quiet, "print nothing on success");
  cmd->callback([o] {
    if (o->config_reference) {
      std::ostringstream table;
      evaluation::write_experiment_config_reference(table);
      std::fputs(table.str().c_str(), stdout);
      return;
    }
    run(*o);
  });
}

}  // namespace confgate::cli
