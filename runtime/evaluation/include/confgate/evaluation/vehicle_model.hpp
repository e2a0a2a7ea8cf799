// The UGV as the closed-loop evaluation steers it: its yaw follows the
// issued heading command through a first-order lag with a bounded yaw rate,
// and it drives on along its yaw at the speed it is given.
//
//   state x = [p_x, p_y, psi]  (metres, metres, degrees)
//   psi_{k+1} = psi_k + clamp(wrap(u_k - psi_k) (1 - exp(-dt / tau)), -r_max dt, r_max dt)
//   p_{k+1}   = p_k + v_k dt [cos psi_{k+1}, sin psi_{k+1}]
//
// The lag is discretised exactly (a step response is psi_k = u (1 - e^{-k dt / tau})
// while the rate bound does not bind), the turn takes the shorter way round.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "confgate/sdk/angles.hpp"

namespace confgate::evaluation {

struct VehicleParameters {
  double yaw_time_constant_s = 0.3;  // tau: first-order lag of the yaw towards the command
  double max_yaw_rate_deg_s = 90.0;  // r_max: the steering's rate bound
};

class VehicleModel {
 public:
  VehicleModel(const VehicleParameters& p, double dt)
      : params_(p), dt_(dt), gain_(-std::expm1(-dt / p.yaw_time_constant_s)) {}

  void reset(double x, double y, double yaw_deg) {
    state_ << x, y, sdk::wrap_deg(yaw_deg);
    yaw_rate_ = 0.0;
  }

  /// One frame with command u [deg] at speed v [m/s]; a non-finite command
  /// (no command issued yet) keeps the yaw.
  void step(double command_deg, double speed_mps) {
    double turn = std::isfinite(command_deg) ? sdk::wrap_deg(command_deg - state_(2)) * gain_ : 0.0;
    const double limit = params_.max_yaw_rate_deg_s * dt_;
    turn = std::clamp(turn, -limit, limit);
    yaw_rate_ = turn / dt_;
    state_(2) = sdk::wrap_deg(state_(2) + turn);
    const double psi = state_(2) * M_PI / 180.0;
    state_.head<2>() += speed_mps * dt_ * Eigen::Vector2d(std::cos(psi), std::sin(psi));
  }

  const Eigen::Vector3d& state() const noexcept { return state_; }
  double yaw_deg() const noexcept { return state_(2); }
  double yaw_rate_deg_s() const noexcept { return yaw_rate_; }  // of the last step

 private:
  VehicleParameters params_;
  double dt_, gain_;
  Eigen::Vector3d state_ = Eigen::Vector3d::Zero();
  double yaw_rate_ = 0.0;
};

}  // namespace confgate::evaluation
