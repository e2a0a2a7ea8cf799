// The data sources `confgate eval` can run the protocol on besides its
// primary data: simulated footage rendered and detected by the OpenCV
// pipeline (vision mode), and the DUT drone-view tracks (real data). Each is
// prepared as an evaluation CSV plus an `ann` predictor trained by eval on
// rows disjoint from it, and cached, so a rerun reuses both.
//
//   experiment:
//     vision:                 # or `confgate eval --vision`
//       enabled: true
//       frames: 12000         # the evaluation tour (calibration + test)
//       seed: 2026
//       training_frames: 12000
//       training_seed: 1      # the training tour: another seed
//     dut: ../shared/datasets/dut   # or `confgate eval --dut DIR`
//     training_iterations: 15000    # RPROP iterations of the ann fits eval makes
//     cache: ~/.cache/confgate/eval # or --cache; default $XDG_CACHE_HOME/confgate/eval
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "confgate/core/loader.hpp"

namespace confgate::evaluation {

struct VisionSourceSettings {
  bool enabled = false;
  int frames = 12000, training_frames = 12000;
  std::uint64_t seed = 2026, training_seed = 1;
};

struct SourceSettings {
  VisionSourceSettings vision;
  std::filesystem::path dut;  // the DUT folder (frames.csv, trajectories/...); empty: off
  int training_iterations = 15000;
  std::filesystem::path cache;  // empty: default_cache_directory()
};

/// A source ready for run_experiment: its evaluation CSV and a model trained
/// on other rows (the model file records which).
struct PreparedSource {
  std::string id;     // "vision", "dut": the output subfolder
  std::string title;  // for reports
  std::filesystem::path data, model, training;
  std::string training_rule;  // how the training rows were kept apart
  bool from_cache = false;
  double seconds = 0;  // to prepare (near zero from the cache)
};

/// $XDG_CACHE_HOME/confgate/eval, else ~/.cache/confgate/eval, else a
/// folder in the system's temporary directory.
std::filesystem::path default_cache_directory();

using StageReporter = std::function<void(const std::string&)>;

/// Simulates the training and evaluation tours in vision mode (SimulatedCamera
/// with mode=vision), trains the ann on the training tour. Cached by every
/// setting and by the build of the simulator and the trainer.
PreparedSource prepare_vision_source(const VisionSourceSettings& settings, int training_iterations,
                                     const std::filesystem::path& cache, core::PluginLoader& loader,
                                     const StageReporter& say = {});

/// Imports the DUT tracks, keeps alternate clips (by name) for training and
/// evaluation, one stream per clip and vehicle ("clip/vehicle"), trains the
/// ann on the training clips. Cached by the content of the DUT files.
PreparedSource prepare_dut_source(const std::filesystem::path& dut_dir, int training_iterations,
                                  const std::filesystem::path& cache, const StageReporter& say = {});

/// The clips of a DUT import (file stems, sorted) that train the predictor:
/// every second one, so each location has clips on both sides.
std::vector<std::string> dut_training_clips(const std::vector<std::string>& sorted_clips);

}  // namespace confgate::evaluation
