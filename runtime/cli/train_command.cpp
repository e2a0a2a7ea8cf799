// confgate train DATA.csv --out model.yml: the `ann` predictor, fitted on the
// calibration part only.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "confgate/core/input_error.hpp"
#include "confgate/evaluation/ann_training.hpp"
#include "confgate/evaluation/split.hpp"
#include "confgate/io/output_file.hpp"
#include "confgate/io/replay_input.hpp"
#include "confgate/predictors/ann_model.hpp"
#include "confgate/sdk/angles.hpp"
#include "module_commands.hpp"

namespace confgate::cli {
namespace {

// A single RPROP run reports nothing until it ends (OpenCV has no callback):
// a line every `period` on standard error says it is still fitting.
class Heartbeat {
 public:
  Heartbeat(std::string what, std::chrono::seconds period)
      : start_(clock::now()), thread_([this, what = std::move(what), period](const std::stop_token& stop) {
          std::mutex mutex;
          std::condition_variable_any never_notified;  // wakes on the stop request or the period
          std::unique_lock lock(mutex);
          // true once stop is requested; false when the period passed.
          while (!never_notified.wait_for(lock, stop, period, [&stop] { return stop.stop_requested(); }))
            std::fprintf(stderr, "confgate train: %s, %.0f s so far\n", what.c_str(), seconds());
        }) {}
  double seconds() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

 private:
  using clock = std::chrono::steady_clock;
  clock::time_point start_;
  std::jthread thread_;  // its destructor asks the loop to stop and joins it
};

struct TrainOptions {
  std::string input, out, hidden = "48,48";
  double calibration_fraction = 0.5;
  predictors::AnnTrainingOptions defaults;
  int iterations = defaults.max_iterations;
  double epsilon = defaults.epsilon;
  double validation_fraction = defaults.validation_fraction;
  int patience = defaults.patience;
  long long seed = 1;
  bool quiet = false;
};

void run(const TrainOptions& o) {
  const io::NamedPath inputs[] = {{"the input", o.input}};
  const io::NamedPath outputs[] = {{"--out", o.out}};
  io::check_distinct_paths(inputs, outputs);
  io::ReplayInput input = io::read_replay_input(o.input, {.require_theta_hat = false});
  if (!input.has_ground_truth)
    throw core::InputError(o.input, 1, "theta_gt", "is required to train (the heading each box should map to)");
  // 1: every row (a training run of its own, disjoint from what is evaluated).
  const std::vector<bool> calibration = o.calibration_fraction == 1.0
                                            ? std::vector<bool>(input.rows.size(), true)
                                            : evaluation::calibration_mask(input, o.calibration_fraction);
  predictors::AnnTrainingOptions options;
  options.hidden_layers.clear();
  std::stringstream layers(o.hidden);
  for (std::string item; std::getline(layers, item, ',');) {
    const int n = std::stoi(item);
    if (n < 2) throw std::invalid_argument("--hidden layers need at least 2 neurons each, got " + item);
    options.hidden_layers.push_back(n);
  }
  options.max_iterations = o.iterations;
  options.epsilon = o.epsilon;
  options.validation_fraction = o.validation_fraction;
  options.patience = o.patience;
  options.seed = static_cast<unsigned long long>(o.seed);
  // Progress on standard error: standard output may be the model itself (--out -).
  if (!o.quiet)
    options.progress = [](const predictors::AnnTrainingProgress& p) {
      std::fprintf(stderr, "confgate train: iteration %6d  training MAE %.4f deg  held-out MAE %.4f deg%s\n",
                   p.iteration, p.training_mae_deg, p.validation_mae_deg, p.best ? "  (best so far)" : "");
    };
  std::vector<std::size_t> trained_rows;
  for (std::size_t r = 0; r < input.rows.size(); ++r)
    if (calibration[r]) trained_rows.push_back(r);
  predictors::AnnTrainingResult result;
  std::string layout = "4";
  for (int h : options.hidden_layers) layout += "-" + std::to_string(h);
  layout += "-1";
  std::optional<Heartbeat> heartbeat;
  if (!o.quiet) {
    std::fprintf(stderr, "confgate train: fitting %zu frames, layers %s, up to %d RPROP iterations%s\n",
                 trained_rows.size(), layout.c_str(), options.max_iterations,
                 options.validation_fraction > 0 ? ", early stopping on held-out blocks" : "");
    if (options.validation_fraction == 0) heartbeat.emplace("fitting (one RPROP run)", std::chrono::seconds(10));
  }
  predictors::AnnModel model;
  if (io::is_stream_target(o.out)) {
    // OpenCV writes models by file name: write a temporary file, then copy it
    // into the device, FIFO or standard output as it is.
    const auto temporary =
        std::filesystem::temp_directory_path() / ("confgate_model_" + std::to_string(::getpid()) + ".yml");
    model = evaluation::train_ann_model(input, trained_rows, options, temporary, &result);
    {
      std::ifstream in(temporary, std::ios::binary);
      io::OutputFile out(o.out);
      out.stream() << in.rdbuf();
      out.commit();
    }
    std::filesystem::remove(temporary);
  } else {
    model = evaluation::train_ann_model(input, trained_rows, options, o.out, &result);
  }
  if (!o.quiet) {
    const double seconds = heartbeat ? heartbeat->seconds() : 0.0;
    heartbeat.reset();
    if (result.reason == predictors::AnnStopReason::kSinglePass)
      std::fprintf(stderr, "confgate train: stopped after %.0f s: %s (at most %d iterations, epsilon %g)\n", seconds,
                   predictors::describe(result.reason), result.iterations, options.epsilon);
    else
      std::fprintf(stderr,
                   "confgate train: stopped after %d iterations: %s; kept the weights of iteration %d "
                   "(held-out MAE %.4f deg on %zu frames)\n",
                   result.iterations, predictors::describe(result.reason), result.best_iteration,
                   result.best_validation_mae_deg, result.validation_rows);
  }
  if (o.out == "-") return;  // the model is on standard output: no report mixed into it
  if (o.quiet) return;
  double err[2] = {0, 0}, sq[2] = {0, 0};
  double n[2] = {0, 0};
  for (std::size_t r = 0; r < input.rows.size(); ++r) {
    const auto& x = input.rows[r];
    const double f[4] = {x.cx, x.cy, x.area, x.aspect_ratio};
    const double e = sdk::angular_error_deg(input.theta_gt[r], model.predict(f));
    const int part = calibration[r] ? 0 : 1;
    err[part] += e;
    sq[part] += e * e;
    n[part] += 1.0;
  }
  std::printf("confgate train: %.0f calibration frames -> %s (layers 4", n[0], o.out.c_str());
  for (int h : options.hidden_layers) std::printf("-%d", h);
  std::printf("-1, heading centre %.3f deg)\n", model.centre_deg());
  std::printf("  calibration part: MAE %.4f deg, RMSE %.4f deg\n", err[0] / n[0], std::sqrt(sq[0] / n[0]));
  if (n[1] > 0)
    std::printf("  test part (%.0f frames, not used for training): MAE %.4f deg, RMSE %.4f deg\n", n[1], err[1] / n[1],
                std::sqrt(sq[1] / n[1]));
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", module_command_description("train"));
  cmd->add_option("input", o->input, "CSV with cx,cy,area,aspect_ratio,theta_gt")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "model file (OpenCV FileStorage YAML)")->required();
  cmd->add_option("--calibration-fraction", o->calibration_fraction,
                  "leading fraction of each stream used for training (1: every row)")
      ->capture_default_str();
  cmd->add_option("--hidden", o->hidden, "hidden layer sizes, comma-separated")->capture_default_str();
  cmd->add_option("--iterations", o->iterations, "RPROP iterations at most")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--epsilon", o->epsilon, "end an RPROP run when an iteration improves the error by less than this")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--validation-fraction", o->validation_fraction,
                  "share of the training rows held out (blocks of consecutive frames) to stop when their heading "
                  "error no longer improves, keeping the best weights; 0: one run on every row to --iterations")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.5));
  cmd->add_option("--patience", o->patience, "rounds of 500 iterations without a better held-out error before stopping")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o->seed, "weight initialisation seed")->capture_default_str();
  cmd->add_flag("-q,--quiet", o->quiet, "print nothing on success");
  cmd->callback([o] { run(*o); });
}

}  // namespace confgate::cli
