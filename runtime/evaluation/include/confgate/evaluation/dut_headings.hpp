// Heading on real drone footage, predictor family by predictor family: the
// DUT tracks' corners become what a detector would give (an axis-aligned
// box, or an oriented one), with Gaussian noise on every corner as
// perturbation levels, and every family runs through the gate the way a
// node runs it (GateCore per vehicle track: validation, per-stream
// predictor, proxies, hold policy). Training clips (the `ann`'s) are kept
// apart from the evaluated ones by the same rule as the protocol's, and
// gate thresholds are chosen on the training clips only.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "confgate/core/loader.hpp"

namespace confgate::evaluation {

struct DutHeadingSettings {
  std::vector<double> corner_noise_px{0.0, 1.0, 2.0, 4.0};
  double moving_speed = 1.0;  // [m/s] a frame is "moving" at or above this EKF speed
  /// Gate thresholds: the loosest UncertaintyProxy max_sigma whose
  /// executed-frame MAE on the training clips' moving frames is at most
  /// this [deg] (per input kind): the risk a user accepts.
  double target_mae_axis_aligned = 4.0, target_mae_oriented = 2.5;
  std::vector<double> sigma_grid{0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 7.0, 8.5, 10.0, 15.0};
  std::uint64_t seed = 2026;
  /// The failure models on the test clips (oriented input, no corner
  /// noise): every kind at this many bursts per second, with the defaults'
  /// burst lengths, over this many trials (seeds).
  double failure_level = 0.2;
  int failure_trials = 20;
};

/// One composition under one failure model on the test clips: the p95 of
/// the issued command's error on moving frames, per trial, summarised.
struct DutFailureRow {
  std::string failure;      // failure_name()
  std::string composition;  // "always", "always + ema", "gate: innovation", ...
  std::string parameter;    // a baseline's "time_constant_s=0.2"; empty otherwise
  bool gated = false;
  double p95 = 0, p95_lo = 0, p95_hi = 0;  // mean over trials, 95% interval
  double executed_moving = 0;              // fraction of moving frames executed, mean over trials
};

/// One family on one split at one noise level.
struct DutHeadingRow {
  std::string family;  // "ann", "motion", "oriented", "fusion", "motion+ann", "gate: ..."
  std::string input;   // "axis-aligned" or "oriented"
  std::string split;   // "test" (clips never trained on) or "training"
  double noise_px = 0.0;
  double max_sigma = 0.0;  // the gate's threshold; 0 for a plain predictor (no proxy)
  std::size_t frames = 0, moving_frames = 0;
  double executed_all = 0.0, mae_all = 0.0;  // fraction of frames executed; their MAE [deg]
  double executed_moving = 0.0, mae_moving = 0.0, p95_moving = 0.0;
  double standing_executed = 0.0;  // fraction of standing frames (below moving_speed) executed
  /// A gate's row at the threshold chosen on the training clips (false: a
  /// point of the threshold sweep, in headings.csv only).
  bool chosen = true;
};

struct DutHeadingResult {
  std::vector<std::string> training_clips, test_clips;
  std::vector<DutHeadingRow> rows;
  double ann_training_mae = 0.0;  // the ANN's, on its training clips: its sigma in the fusion is 1.25x
  /// Every composition under every failure model; the innovation proxy's
  /// measurement_std_deg (1.25 x fusion motion+oriented's moving MAE on the
  /// training clips) and the uncertainty gate's max_sigma it used.
  std::vector<DutFailureRow> failures;
  double innovation_std_deg = 0.0, failure_max_sigma = 0.0;
  double seconds = 0.0;
};

/// ann_model: the `ann` trained on the training clips (prepare_dut_source's).
DutHeadingResult run_dut_headings(core::PluginLoader& loader, const std::filesystem::path& dut_dir,
                                  const std::filesystem::path& ann_model, const DutHeadingSettings& settings = {},
                                  const std::function<void(const std::string&)>& say = {});

/// OUT_DIR/headings.csv (every row), failures.csv (every composition under
/// every failure model) and headings.md (the test split).
void write_dut_headings(const DutHeadingResult& result, const DutHeadingSettings& settings,
                        const std::filesystem::path& out_dir);

}  // namespace confgate::evaluation
