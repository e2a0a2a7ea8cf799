// Summaries over Monte Carlo trials.
#pragma once

#include <cmath>
#include <optional>
#include <vector>

namespace confgate::evaluation {

struct Summary {
  std::optional<double> mean, ci_lo, ci_hi;  // null when no trial defined the metric
  int defined = 0;                           // trials that defined it
};

/// Mean and 95% confidence interval of the mean (Student t), over the trials
/// where the value is defined. One trial: the interval is the value itself.
inline Summary summarize(const std::vector<std::optional<double>>& values) {
  Summary s;
  double sum = 0.0;
  for (const auto& v : values)
    if (v) {
      sum += *v;
      ++s.defined;
    }
  if (s.defined == 0) return s;
  const double n = s.defined, mean = sum / n;
  s.mean = mean;
  if (s.defined == 1) {
    s.ci_lo = s.ci_hi = mean;
    return s;
  }
  double ss = 0.0;
  for (const auto& v : values)
    if (v) ss += (*v - mean) * (*v - mean);
  const double sd = std::sqrt(ss / (n - 1.0));
  // t_{0.975, n-1} by the Cornish-Fisher expansion around z = 1.959964.
  const double z = 1.959963984540054, nu = n - 1.0;
  const double t = z + (z * z * z + z) / (4.0 * nu) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96.0 * nu * nu) +
                   (3 * std::pow(z, 7) + 19 * std::pow(z, 5) + 17 * z * z * z - 15 * z) / (384.0 * nu * nu * nu);
  const double half = t * sd / std::sqrt(n);
  s.ci_lo = mean - half;
  s.ci_hi = mean + half;
  return s;
}

}  // namespace confgate::evaluation
