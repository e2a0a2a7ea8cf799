// Threshold calibration: the Pareto front of a grid over the free
// thresholds of a gate's proxies, and the rule that picks one point from it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "confgate/evaluation/experiment.hpp"

namespace confgate::evaluation {

/// One grid point scored on the calibration part.
struct GridPoint {
  std::vector<double> thresholds;  // one per swept threshold, in the gate's proxy order
  double exec_frac = 0;
  std::optional<double> mae_exec, mean_jerk;  // null when nothing executed
  bool pareto = false;
  /// With calibration.method risk: executed blocks tested, those whose
  /// frame missed by more than error_deg, the p-value of "risk > alpha",
  /// and whether the fixed-sequence test certified the point.
  std::size_t risk_blocks = 0, risk_errors = 0;
  double p_value = 1.0;
  bool certified = false;
};

/// P(X <= k) for X ~ Binomial(n, p): the exact p-value of k errors in n
/// independent executed frames under "the risk is p" (small when the risk is
/// lower than p).
double binomial_cdf(std::size_t k, std::size_t n, double p) noexcept;

/// The Clopper-Pearson upper bound at confidence 1 - delta of a risk
/// observed as k errors in n: the p with binomial_cdf(k, n, p) = delta.
double risk_upper_bound(std::size_t k, std::size_t n, double delta) noexcept;

/// Learn-then-Test by fixed-sequence testing: the grid points of `order`
/// (indices into grid, from the strictest thresholds to the loosest: an
/// order fixed without looking at errors), leaving out those with too few
/// tested blocks to be certified at all, are tested in turn, each rejecting "risk > alpha" when its binomial
/// p-value is at most delta; the first that fails stops the sequence. The
/// last certified point, or nullptr when the first already fails (nothing
/// can be certified: the gate must hold everything). Sets p_value and
/// certified; `how` says what was chosen.
const GridPoint* select_risk_certified(std::vector<GridPoint>& grid, const std::vector<std::size_t>& order,
                                       double alpha, double delta, std::string& how);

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

}  // namespace confgate::evaluation
