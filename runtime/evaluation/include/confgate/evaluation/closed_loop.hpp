// Closed-loop evaluation: in the simulator, the UGV is steered by the issued
// command (VehicleModel), so its pose, what the camera sees next and the
// ground truth (the UAV-to-UGV bearing) all follow from the gate's
// decisions; the UAV flies a path with turns (FollowingUav). Every gate x policy and every baseline, clean and at each
// perturbation level, over seeded trials that start along the evaluation
// tour; the same noise for every composition within a trial.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "confgate/evaluation/following_uav.hpp"
#include "confgate/evaluation/statistics.hpp"
#include "confgate/evaluation/vehicle_model.hpp"

namespace confgate::evaluation {

struct ClosedLoopSettings {
  std::optional<bool> enabled;  // unset: on for the embedded default data, off for --data
  int trials = 8;               // per condition and level
  double duration_s = 20.0;     // per trial
  double realign_deg = 3.0;     // re-aligned once |heading - truth| is within this
  VehicleParameters vehicle;
  PathSettings path;  // the UAV's flight, which sets the target bearing
};

struct ClosedLoopRow {
  std::string condition;  // clean, centroid, area, or a failure model's kind
  double level = 0;       // noise sd, or bursts per second
  std::string gate, policy;
  int trials = 0;
  // Alignment error psi - theta* [deg]; yaw rate [deg/s]; reversals per
  // trial; seconds from the end of a disturbance (occlusion, detour, lost
  // box) that left the vehicle misaligned until re-aligned (censored at the
  // trial's end; undefined in a trial without such a disturbance).
  Summary align_mae, align_rmse, align_p95, yaw_rate_rms, reversals, realign_s;
  // The largest |error| of a trial; seconds of it more than 10 and 20 deg off.
  Summary align_max, time_over_10_s, time_over_20_s;
  // Seconds more than 10 deg off, trial by trial: every composition's trial
  // t sees the same noise, so two compositions compare pair by pair.
  std::vector<double> time_over_10_s_by_trial;
};

/// The vehicle's path in the first trial at the highest centroid noise (clean without one).
struct Trajectory {
  std::string gate, policy;
  std::vector<double> x, y, yaw, truth, command;
  std::vector<int> disturbed;  // occlusion, detour, no box or a failure burst this frame
};

struct ClosedLoopResult {
  bool ran = false;
  std::string note;  // why it did not run, or what it ran on
  std::vector<ClosedLoopRow> rows;
  std::vector<Trajectory> trajectories;
  std::string trajectory_condition;  // e.g. "centroid 0.02"

  std::size_t frames_per_trial = 0;
  double seconds = 0;
};

}  // namespace confgate::evaluation
