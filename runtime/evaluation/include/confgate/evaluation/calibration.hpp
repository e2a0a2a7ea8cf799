// Threshold calibration: the Pareto front of a grid over the free
// thresholds of a gate's proxies, and the rule that picks one point from it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "confgate/evaluation/experiment.hpp"

namespace confgate::runtime {

/// One grid point scored on the calibration part.
struct GridPoint {
  std::vector<double> thresholds;  // one per swept threshold, in the gate's proxy order
  double exec_frac = 0;
  std::optional<double> mae_exec, mean_jerk;  // null when nothing executed
  bool pareto = false;
};

/// Sets `pareto` on every point not dominated in (exec_frac up, mae_exec
/// down, mean_jerk down); points without mae_exec/mean_jerk never are.
void mark_pareto_front(std::vector<GridPoint>& grid);

/// Marks the front, then applies the rule:
/// - max_exec: the front point with the largest exec_frac whose mae_exec is
///   at most mae_ratio x always-execute's (ties: lower mae_exec); if none
///   qualifies, the front point with the lowest mae_exec;
/// - knee: the front point farthest from the chord joining the front's
///   highest-exec_frac and lowest-mae_exec ends (in exec_frac, mae_exec).
/// `how` receives a one-line explanation. Throws std::invalid_argument when
/// no point executes anything.
const GridPoint& select_thresholds(std::vector<GridPoint>& grid, const CalibrationSettings& settings,
                                   std::optional<double> always_mae_exec, std::string& how);

}  // namespace confgate::runtime
