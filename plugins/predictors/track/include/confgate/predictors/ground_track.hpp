// The track of a box centre on the ground: pixels through an image-to-ground
// homography (identity for a top-down camera whose heading is read in image
// axes), then a constant-velocity Kalman filter per axis pair, so a heading
// can be read from the filtered velocity with its uncertainty. Shared by the
// motion and oriented-box predictors and the speed proxy; header-only, no
// allocation after configure.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "confgate/sdk/parameters.hpp"

namespace confgate::predictors {

/// Image [px] -> ground [any unit]: (x, y) = (H [u v 1]')_xy / (H [u v 1]')_z,
/// with H scaled so that image points on the ground have (H [u v 1]')_z > 0
/// (points with z <= 0 lie on or beyond the horizon).
class GroundMap {
 public:
  /// "h11 h12 h13 h21 h22 h23 h31 h32 h33" (spaces or commas), row-major.
  static GroundMap parse(const std::string& text, double image_width, double image_height) {
    GroundMap m;
    std::string spaced = text;
    for (char& c : spaced)
      if (c == ',' || c == ';') c = ' ';
    std::istringstream in(spaced);
    std::array<double, 9> h{};
    std::size_t n = 0;
    for (double v; n < 9 && in >> v; ++n) h[n] = v;
    std::string rest;
    if (n != 9 || (in >> rest) || !in.eof())
      throw sdk::ConfigError("homography must be 9 numbers (row-major 3x3, image px -> ground), got '" + text + "'");
    for (std::size_t i = 0; i < 9; ++i) {
      if (!std::isfinite(h[i])) throw sdk::ConfigError("homography has a non-finite entry: '" + text + "'");
      m.h_(static_cast<Eigen::Index>(i / 3), static_cast<Eigen::Index>(i % 3)) = h[i];
    }
    if (!(std::fabs(m.h_.determinant()) > 1e-12))
      throw sdk::ConfigError("homography '" + text + "' is singular: it maps the image onto a line");
    if (!(image_width > 0 && image_height > 0)) throw sdk::ConfigError("image_width and image_height must be > 0");
    m.width_ = image_width;
    m.height_ = image_height;
    return m;
  }

  /// Ground point of a normalised image point (cx, cy); false when it lies
  /// on or beyond the horizon.
  bool ground(double cx, double cy, double& x, double& y) const noexcept {
    const Eigen::Vector3d p = h_ * Eigen::Vector3d(cx * width_, cy * height_, 1.0);
    if (!(p.z() > 1e-12)) return false;
    x = p.x() / p.z();
    y = p.y() / p.z();
    return std::isfinite(x) && std::isfinite(y);
  }

  /// The ground direction [rad] of an image direction [rad] leaving the
  /// normalised image point (cx, cy): the homography's Jacobian there.
  double ground_direction(double cx, double cy, double image_angle_rad) const noexcept {
    const double u = cx * width_, v = cy * height_;
    const Eigen::Vector3d p = h_ * Eigen::Vector3d(u, v, 1.0);
    const double du = std::cos(image_angle_rad), dv = std::sin(image_angle_rad);
    const Eigen::Vector3d dp = h_ * Eigen::Vector3d(du, dv, 0.0);
    // d(x/z) = (dx z - x dz) / z^2
    const double gx = (dp.x() * p.z() - p.x() * dp.z()), gy = (dp.y() * p.z() - p.y() * dp.z());
    return std::atan2(gy, gx);
  }

 private:
  Eigen::Matrix3d h_ = Eigen::Matrix3d::Identity();
  double width_ = 1.0, height_ = 1.0;
};

/// Constant-velocity Kalman filter of a ground point, state [x, y, vx, vy],
/// driven by white acceleration noise of density accel_std^2.
class GroundTrack {
 public:
  struct Settings {
    double accel_std = 0.5;         // [unit / s^2 / sqrt(Hz)]
    double measurement_std = 0.05;  // [unit]
    double initial_speed_std = 5;   // [unit / s], the first velocity's prior
    double nominal_dt = 1.0 / 30;   // [s], when frames carry no time
    double max_gap = 1.0;           // [s], a longer gap restarts the track
  };

  void configure(const Settings& s) {
    if (!(s.accel_std > 0 && s.measurement_std > 0 && s.initial_speed_std > 0 && s.nominal_dt > 0 && s.max_gap > 0))
      throw sdk::ConfigError("the track filter's noise levels, nominal_dt and max_gap must all be > 0");
    settings_ = s;
    reset();
  }
  void reset() noexcept { started_ = false; }
  bool started() const noexcept { return started_; }
  /// Frames fused since the (re)start; 1 after the first.
  int updates() const noexcept { return updates_; }

  /// Fuses a ground point dt seconds after the previous one (NaN: unknown).
  void update(double x, double y, double dt) noexcept {
    if (!(dt == dt)) dt = settings_.nominal_dt;
    if (!started_ || !(dt >= 0) || dt > settings_.max_gap) {
      start(x, y);
      return;
    }
    Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
    f(0, 2) = f(1, 3) = dt;
    const double q = settings_.accel_std * settings_.accel_std;
    const double q11 = q * dt * dt * dt / 3, q12 = q * dt * dt / 2, q22 = q * dt;
    Eigen::Matrix4d qm = Eigen::Matrix4d::Zero();
    qm(0, 0) = qm(1, 1) = q11;
    qm(0, 2) = qm(2, 0) = qm(1, 3) = qm(3, 1) = q12;
    qm(2, 2) = qm(3, 3) = q22;
    state_ = f * state_;
    cov_ = f * cov_ * f.transpose() + qm;
    const double r = settings_.measurement_std * settings_.measurement_std;
    Eigen::Matrix2d s = cov_.topLeftCorner<2, 2>();
    s(0, 0) += r;
    s(1, 1) += r;
    const Eigen::Matrix<double, 4, 2> k = cov_.leftCols<2>() * s.inverse();
    const Eigen::Vector2d innovation(x - state_(0), y - state_(1));
    state_ += k * innovation;
    const Eigen::Matrix4d joseph = Eigen::Matrix4d::Identity() - k * Eigen::Matrix<double, 2, 4>::Identity();
    cov_ = joseph * cov_;
    cov_ = 0.5 * (cov_ + cov_.transpose());
    ++updates_;
  }

  double speed() const noexcept { return std::hypot(state_(2), state_(3)); }
  /// Direction of the filtered velocity [rad] and its standard deviation
  /// [rad] (first-order, from the velocity covariance).
  double direction() const noexcept { return std::atan2(state_(3), state_(2)); }
  double direction_std() const noexcept {
    const double vx = state_(2), vy = state_(3), s2 = vx * vx + vy * vy;
    if (!(s2 > 0)) return std::numeric_limits<double>::infinity();
    const double var = (vy * vy * cov_(2, 2) + vx * vx * cov_(3, 3) - 2 * vx * vy * cov_(2, 3)) / (s2 * s2);
    return std::sqrt(std::max(var, 0.0));
  }

 private:
  void start(double x, double y) noexcept {
    state_ << x, y, 0, 0;
    cov_.setZero();
    const double r = settings_.measurement_std * settings_.measurement_std;
    const double v = settings_.initial_speed_std * settings_.initial_speed_std;
    cov_(0, 0) = cov_(1, 1) = r;
    cov_(2, 2) = cov_(3, 3) = v;
    started_ = true;
    updates_ = 1;
  }

  Settings settings_;
  Eigen::Vector4d state_ = Eigen::Vector4d::Zero();
  Eigen::Matrix4d cov_ = Eigen::Matrix4d::Zero();
  bool started_ = false;
  int updates_ = 0;
};

}  // namespace confgate::predictors
