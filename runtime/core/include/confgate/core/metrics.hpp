// The paper's evaluation metrics, accumulated frame by frame.
// err(x, y) = |wrap(x - y)|; jerk J_t = |wrap(u_t - u_{t-1}) - wrap(u_{t-1} - u_{t-2})|.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>

#include "confgate/sdk/angles.hpp"

namespace confgate::core {

struct Metrics {
  std::uint64_t frames = 0;
  std::uint64_t executed = 0;
  std::optional<double> exec_frac;   // executed / frames (null without frames)
  std::optional<double> mae_exec;    // mean err(g, p) over executed frames (null if none or no ground truth)
  std::optional<double> mae_issued;  // mean err(g, u)
  std::optional<double> mean_jerk;   // over t = 3..T of each stream (null if no such t)
  std::optional<double> mae_pred;    // mean err(g, p) over frames with a prediction
  std::optional<double> rmse_pred;   // sqrt(mean err(g, p)^2)
};

/// One accumulator per stream (jerk differences never cross streams);
/// merge() pools streams frame-weighted.
class MetricsAccumulator {
 public:
  /// theta_gt NaN means "no ground truth for this frame".
  void add(double theta_hat, double theta_gt, double command, bool executed) noexcept;
  void merge(const MetricsAccumulator& other) noexcept;
  Metrics result() const noexcept;

 private:
  std::uint64_t frames_ = 0;
  std::uint64_t executed_ = 0;
  std::uint64_t truth_frames_ = 0;
  std::uint64_t truth_executed_ = 0;
  std::uint64_t truth_issued_ = 0;  // frames with ground truth and a finite command
  double sum_err_pred_ = 0.0;
  double sum_sq_err_pred_ = 0.0;
  double sum_err_exec_ = 0.0;
  double sum_err_issued_ = 0.0;
  double sum_jerk_ = 0.0;
  std::uint64_t jerk_terms_ = 0;
  double u1_ = 0.0;                  // u_{t-1}
  double u2_ = 0.0;                  // u_{t-2}
  std::uint64_t stream_frames_ = 0;  // frames of the stream with a finite command
};

// Inline: called once per frame per gate and policy in evaluation sweeps.
inline void MetricsAccumulator::add(double theta_hat, double theta_gt, double command, bool executed) noexcept {
  ++frames_;
  executed_ += executed ? 1 : 0;
  // A frame without a prediction (a missed detection) or before any command
  // has no error of that kind; it still counts in exec_frac.
  const bool predicted = std::isfinite(theta_hat), issued = std::isfinite(command);
  if (!std::isnan(theta_gt)) {
    if (predicted) {
      const double err_pred = sdk::angular_error_deg(theta_gt, theta_hat);
      ++truth_frames_;
      sum_err_pred_ += err_pred;
      sum_sq_err_pred_ += err_pred * err_pred;
      if (executed) {
        ++truth_executed_;
        sum_err_exec_ += err_pred;
      }
    }
    if (issued) {
      ++truth_issued_;
      sum_err_issued_ += sdk::angular_error_deg(theta_gt, command);
    }
  }
  if (!issued) return;
  if (stream_frames_ >= 2) {
    sum_jerk_ += std::fabs(sdk::wrap_deg(command - u1_) - sdk::wrap_deg(u1_ - u2_));
    ++jerk_terms_;
  }
  u2_ = u1_;
  u1_ = command;
  ++stream_frames_;
}

}  // namespace confgate::core
