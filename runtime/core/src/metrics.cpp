#include "confgate/core/metrics.hpp"

#include <cmath>

#include "confgate/sdk/angles.hpp"

namespace confgate::core {

void MetricsAccumulator::merge(const MetricsAccumulator& other) noexcept {
  frames_ += other.frames_;
  executed_ += other.executed_;
  truth_frames_ += other.truth_frames_;
  truth_executed_ += other.truth_executed_;
  truth_issued_ += other.truth_issued_;
  sum_err_pred_ += other.sum_err_pred_;
  sum_sq_err_pred_ += other.sum_sq_err_pred_;
  sum_err_exec_ += other.sum_err_exec_;
  sum_err_issued_ += other.sum_err_issued_;
  sum_jerk_ += other.sum_jerk_;
  jerk_terms_ += other.jerk_terms_;
}

Metrics MetricsAccumulator::result() const noexcept {
  Metrics m;
  m.frames = frames_;
  m.executed = executed_;
  const auto ratio = [](double sum, std::uint64_t n) -> std::optional<double> {
    if (n == 0) return std::nullopt;
    return sum / static_cast<double>(n);
  };
  m.exec_frac = ratio(static_cast<double>(executed_), frames_);
  m.mae_exec = ratio(sum_err_exec_, truth_executed_);
  m.mae_issued = ratio(sum_err_issued_, truth_issued_);
  m.mean_jerk = ratio(sum_jerk_, jerk_terms_);
  m.mae_pred = ratio(sum_err_pred_, truth_frames_);
  if (auto ms = ratio(sum_sq_err_pred_, truth_frames_)) m.rmse_pred = std::sqrt(*ms);
  return m;
}

}  // namespace confgate::core
