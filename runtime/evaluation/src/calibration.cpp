#include "confgate/evaluation/calibration.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace confgate::runtime {
namespace {

bool scored(const GridPoint& p) { return p.mae_exec && p.mean_jerk; }

bool dominates(const GridPoint& a, const GridPoint& b) {
  const bool no_worse = a.exec_frac >= b.exec_frac && *a.mae_exec <= *b.mae_exec && *a.mean_jerk <= *b.mean_jerk;
  const bool better = a.exec_frac > b.exec_frac || *a.mae_exec < *b.mae_exec || *a.mean_jerk < *b.mean_jerk;
  return no_worse && better;
}

}  // namespace

void mark_pareto_front(std::vector<GridPoint>& grid) {
  for (auto& p : grid) {
    p.pareto = scored(p);
    for (const auto& q : grid)
      if (p.pareto && scored(q) && dominates(q, p)) p.pareto = false;
  }
}

const GridPoint& select_thresholds(std::vector<GridPoint>& grid, const CalibrationSettings& settings,
                                   std::optional<double> always_mae_exec, std::string& how) {
  mark_pareto_front(grid);
  std::vector<const GridPoint*> front;
  for (const auto& p : grid)
    if (p.pareto) front.push_back(&p);
  if (front.empty()) throw std::invalid_argument("no grid point executes any calibration frame");
  const GridPoint* chosen = nullptr;
  char buffer[256];
  if (settings.rule == "max_exec") {
    const double bound = settings.mae_ratio * always_mae_exec.value_or(0.0);
    for (const GridPoint* p : front)
      if (*p->mae_exec <= bound && (!chosen || p->exec_frac > chosen->exec_frac ||
                                    (p->exec_frac == chosen->exec_frac && *p->mae_exec < *chosen->mae_exec)))
        chosen = p;
    if (chosen) {
      std::snprintf(
          buffer, sizeof buffer,
          "max_exec: largest exec_frac on the Pareto front with mae_exec <= %.3g x always-execute's (%.6g deg)",
          settings.mae_ratio, bound);
    } else {
      for (const GridPoint* p : front)
        if (!chosen || *p->mae_exec < *chosen->mae_exec) chosen = p;
      std::snprintf(buffer, sizeof buffer,
                    "max_exec: no Pareto point met mae_exec <= %.6g deg; took the lowest mae_exec", bound);
    }
  } else if (settings.rule == "knee") {
    const GridPoint* hi = front.front();
    const GridPoint* lo = front.front();
    for (const GridPoint* p : front) {
      if (p->exec_frac > hi->exec_frac) hi = p;
      if (*p->mae_exec < *lo->mae_exec) lo = p;
    }
    const double dx = lo->exec_frac - hi->exec_frac, dy = *lo->mae_exec - *hi->mae_exec;
    double best = -1.0;
    for (const GridPoint* p : front) {
      const double d = std::fabs(dy * (p->exec_frac - hi->exec_frac) - dx * (*p->mae_exec - *hi->mae_exec));
      if (d > best) {
        best = d;
        chosen = p;
      }
    }
    std::snprintf(buffer, sizeof buffer, "knee: Pareto point farthest from the chord between its extremes");
  } else {
    throw std::invalid_argument("unknown calibration rule '" + settings.rule + "' (max_exec or knee)");
  }
  how = buffer;
  return *chosen;
}

}  // namespace confgate::runtime
