#include "confgate/evaluation/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace confgate::evaluation {

namespace {

bool scored(const GridPoint& p) { return p.mae_exec && p.mean_jerk; }

bool dominates(const GridPoint& a, const GridPoint& b) {
  const bool no_worse = a.exec_frac >= b.exec_frac && *a.mae_exec <= *b.mae_exec && *a.mean_jerk <= *b.mean_jerk;
  const bool better = a.exec_frac > b.exec_frac || *a.mae_exec < *b.mae_exec || *a.mean_jerk < *b.mean_jerk;
  return no_worse && better;
}

}  // namespace

double binomial_cdf(std::size_t k, std::size_t n, double p) noexcept {
  if (k >= n) return 1.0;
  if (!(p > 0.0)) return 1.0;
  if (!(p < 1.0)) return 0.0;
  const double nn = static_cast<double>(n), lp = std::log(p), lq = std::log1p(-p);
  double sum = 0.0;
  for (std::size_t i = 0; i <= k; ++i) {
    const double ii = static_cast<double>(i);
    sum += std::exp(std::lgamma(nn + 1) - std::lgamma(ii + 1) - std::lgamma(nn - ii + 1) + ii * lp + (nn - ii) * lq);
  }
  return std::min(1.0, sum);
}

double risk_upper_bound(std::size_t k, std::size_t n, double delta) noexcept {
  if (n == 0 || k >= n) return 1.0;
  double lo = static_cast<double>(k) / static_cast<double>(n), hi = 1.0;  // cdf falls as p grows
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (binomial_cdf(k, n, mid) > delta ? lo : hi) = mid;
  }
  return hi;
}

const GridPoint* select_risk_certified(std::vector<GridPoint>& grid, const std::vector<std::size_t>& order,
                                       double alpha, double delta, std::string& how) {
  const GridPoint* chosen = nullptr;
  std::size_t tested = 0;
  // A point with fewer tested blocks than this cannot be certified even
  // without a single miss ((1 - alpha)^n > delta): it is left out of the
  // sequence (n depends on the proxies alone, never on the errors), so a
  // strict point that executes a handful of frames does not end the test.
  const double needed = std::log(delta) / std::log1p(-alpha);
  for (std::size_t i : order) {
    GridPoint& p = grid[i];
    if (static_cast<double>(p.risk_blocks) < needed) continue;
    ++tested;
    p.p_value = binomial_cdf(p.risk_errors, p.risk_blocks, alpha);
    if (!(p.p_value <= delta)) break;
    p.certified = true;
    chosen = &p;
  }
  char buffer[320];
  if (chosen)
    std::snprintf(buffer, sizeof buffer,
                  "risk: the loosest of %zu points on the path from the strictest to the loosest thresholds "
                  "certified by fixed-sequence testing: P(error > E | EXECUTE) <= %.3g with probability >= %.3g "
                  "(%zu blocks, %zu errors, p = %.3g)",
                  order.size(), alpha, 1.0 - delta, chosen->risk_blocks, chosen->risk_errors, chosen->p_value);
  else
    std::snprintf(buffer, sizeof buffer,
                  "risk: nothing certified (%zu of the %zu points on the path could be tested; the first fails p "
                  "<= %.3g): the gate holds every frame",
                  tested, order.size(), delta);
  how = buffer;
  return chosen;
}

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

}  // namespace confgate::evaluation
