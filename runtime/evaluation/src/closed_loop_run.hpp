// What run_experiment hands the closed loop (private to the evaluation).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "confgate/core/gate_config.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/evaluation/closed_loop.hpp"
#include "confgate/evaluation/failure_models.hpp"
#include "confgate/vision/simulator.hpp"

namespace confgate::evaluation {

struct ClosedLoopPlan {
  ClosedLoopSettings settings;
  std::uint64_t seed = 0;
  // slot -> (0 clean | 1 centroid | 2 area | 3 + FailureKind, sd or bursts per second)
  std::vector<std::pair<int, double>> levels;
  std::vector<const FailureModel*> failures;               // slot -> its failure model, or null
  std::vector<std::pair<std::string, std::string>> names;  // composition -> (gate, policy)
  std::function<core::GateConfig(std::size_t composition, std::size_t slot)> config_of;
  std::string predictor, model;
  std::vector<std::string> predictor_params;
  vision::SimConfig sim;            // the scenario, length and camera the trials start along
  std::size_t trajectory_slot = 0;  // whose first trial's paths are kept
};

/// Tasks the closed loop will run (for the progress bar).
std::size_t closed_loop_tasks(const ClosedLoopPlan& plan);

/// progress(done) after each task, from worker threads.
ClosedLoopResult run_closed_loop(const ClosedLoopPlan& plan, core::PluginLoader& loader,
                                 const std::function<void(std::size_t)>& progress);

}  // namespace confgate::evaluation
