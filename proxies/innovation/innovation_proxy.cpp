// Consistency proxy: does the new prediction agree with where the heading
// was going? A constant-turn-rate Kalman filter tracks x = [heading, rate];
// a prediction passes when its normalised innovation squared
//   NIS = wrap(z - H x_pred)^2 / S,   S = H P_pred H' + r^2
// is at most max_nis (chi-square, 1 degree of freedom: 3.841 = 95%,
// 6.635 = 99%). Only passing predictions are fused, so an outlier cannot
// drag the track; after max_rejections failures in a row the track restarts
// on the newest prediction (a real manoeuvre the model missed). A run of
// failures that all sit within flip_window_deg of the track's opposite is
// the 180 deg ambiguity of a box, not a manoeuvre (no vehicle reverses in
// a frame): an established track (fused max_flip_rejections times) restarts
// on it only after max_flip_rejections; a younger one, which may have
// started on a flip itself, after max_rejections. Angles are
// wrapped at every step, so the track crosses +-180 like any other heading.
#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>

#include "confgate/sdk/angles.hpp"
#include "confgate/sdk/export.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::proxies {

class InnovationProxy final : public sdk::ReliabilityProxy {
 public:
  void configure(const sdk::ParameterSet& p) override {
    max_nis_ = p.number("max_nis");
    const double r = p.number("measurement_std_deg");
    r2_ = r * r;
    const double q = p.number("turn_accel_std_deg_s2");
    q2_ = q * q;
    const double rate0 = p.number("initial_rate_std_deg_s");
    rate0_var_ = rate0 * rate0;
    nominal_dt_ = p.number("nominal_dt_s");
    max_gap_ = p.number("max_gap_s");
    warmup_ = static_cast<std::uint32_t>(p.integer("warmup_frames"));
    max_rejections_ = static_cast<std::uint32_t>(p.integer("max_rejections"));
    max_flip_rejections_ = static_cast<std::uint32_t>(p.integer("max_flip_rejections"));
    flip_window_ = p.number("flip_window_deg");
    if (!(r2_ > 0.0)) throw sdk::ConfigError("measurement_std_deg must be > 0");
    if (!(nominal_dt_ > 0.0)) throw sdk::ConfigError("nominal_dt_s must be > 0");
    reset();
  }

  void reset() noexcept override {
    tracking_ = false;
    fused_ = 0;
    rejections_ = 0;
    unflipped_rejections_ = 0;
    last_stamp_ = std::numeric_limits<double>::quiet_NaN();
  }

  void evaluate_batch(std::span<const sdk::Observation> in, std::span<sdk::ProxyVerdict> out) noexcept override {
    sdk::evaluate_each(*this, in, out);
  }

  sdk::ProxyVerdict evaluate(const sdk::Observation& o) noexcept override {
    const double z = o.theta_hat;
    const double stamp = o.stamp;
    const bool stamped = std::isfinite(stamp) && std::isfinite(last_stamp_);
    const double dt = stamped && stamp > last_stamp_ ? stamp - last_stamp_ : nominal_dt_;
    if (std::isfinite(stamp)) last_stamp_ = stamp;
    if (!tracking_ || (stamped && dt > max_gap_)) {  // first frame, or a gap the model cannot bridge
      start(z);
      return {std::numeric_limits<double>::quiet_NaN(), false, false};
    }
    // Predict: heading advances by rate * dt; white turn acceleration of
    // std q enters through G = [dt^2/2, dt] (Q = q^2 G G').
    Eigen::Matrix2d f;
    f << 1.0, dt, 0.0, 1.0;
    const Eigen::Vector2d g(0.5 * dt * dt, dt);
    x_ = f * x_;
    x_(0) = sdk::wrap_deg(x_(0));
    p_ = f * p_ * f.transpose() + q2_ * g * g.transpose();

    const double innovation = sdk::wrap_deg(z - x_(0));
    const double s = p_(0, 0) + r2_;
    const double nis = innovation * innovation / s;
    const bool ready = fused_ >= warmup_;
    const bool pass = nis <= max_nis_;
    if (!ready || pass) {
      // Joseph form: stays symmetric positive definite in floating point.
      const Eigen::Vector2d k = p_.col(0) / s;
      Eigen::Matrix2d i_kh = Eigen::Matrix2d::Identity();
      i_kh.col(0) -= k;
      x_ += k * innovation;
      x_(0) = sdk::wrap_deg(x_(0));
      p_ = i_kh * p_ * i_kh.transpose() + r2_ * k * k.transpose();
      ++fused_;
      rejections_ = 0;
      unflipped_rejections_ = 0;
    } else {
      ++rejections_;
      // Flipped: the prediction is nearer the track's opposite than flip_window_deg.
      if (!(flip_window_ > 0.0) || std::fabs(innovation) < 180.0 - flip_window_) ++unflipped_rejections_;
      // Only an established track (fused at least max_flip_rejections times)
      // outlasts flips: a young one may itself have started on a flip.
      const bool hold_through = unflipped_rejections_ == 0 && fused_ >= max_flip_rejections_;
      if (rejections_ >= (hold_through ? max_flip_rejections_ : max_rejections_))
        start(z);  // this frame's verdict still fails; the next ones judge the new track
    }
    return {nis, ready, ready && pass};
  }

 private:
  void start(double z) noexcept {
    x_ << z, 0.0;
    p_ << r2_, 0.0, 0.0, rate0_var_;
    tracking_ = true;
    fused_ = 1;
    rejections_ = 0;
    unflipped_rejections_ = 0;
  }

  double max_nis_ = 6.635, r2_ = 1.0, q2_ = 900.0, rate0_var_ = 8100.0, nominal_dt_ = 1.0 / 30.0, max_gap_ = 1.0;
  double flip_window_ = 30.0;
  std::uint32_t warmup_ = 3, max_rejections_ = 15, max_flip_rejections_ = 90;
  std::uint32_t unflipped_rejections_ = 0;  // of the current run of rejections
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d p_ = Eigen::Matrix2d::Identity();
  bool tracking_ = false;
  std::uint32_t fused_ = 0, rejections_ = 0;
  double last_stamp_ = std::numeric_limits<double>::quiet_NaN();
};

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
const confgate_param_spec kParams[] = {
    {"max_nis", CONFGATE_PARAM_NUMBER, "6.635", "",
     "Largest normalised innovation squared that passes: the chi-square quantile with 1 degree of "
     "freedom (3.841 = 95%, 6.635 = 99%).",
     0.0, kInf, CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_BELOW},
    {"measurement_std_deg", CONFGATE_PARAM_NUMBER, "1.0", "deg",
     "Standard deviation r of a prediction around the true heading (the predictor's noise).", 1e-6, 180.0,
     CONFGATE_ROLE_PLAIN},
    {"turn_accel_std_deg_s2", CONFGATE_PARAM_NUMBER, "30", "deg/s^2",
     "Standard deviation q of the turn-rate change per second (process noise): how hard the vehicle may "
     "start or stop turning.",
     0.0, 1e6, CONFGATE_ROLE_PLAIN},
    {"initial_rate_std_deg_s", CONFGATE_PARAM_NUMBER, "90", "deg/s",
     "Uncertainty of the turn rate when a track starts (its rate is taken as 0).", 0.0, 1e5, CONFGATE_ROLE_PLAIN},
    {"nominal_dt_s", CONFGATE_PARAM_NUMBER, "0.0333333", "s",
     "Frame interval used when stamps are missing or not increasing (30 Hz).", 1e-6, 10.0, CONFGATE_ROLE_PLAIN},
    {"max_gap_s", CONFGATE_PARAM_NUMBER, "1.0", "s",
     "A gap between stamped frames longer than this restarts the track (not ready again).", 0.0, kInf,
     CONFGATE_ROLE_PLAIN},
    {"warmup_frames", CONFGATE_PARAM_INTEGER, "3", "frames",
     "Predictions fused into a new track before its verdicts are ready (the first one starts it).", 1.0, 100000.0,
     CONFGATE_ROLE_PLAIN},
    {"max_rejections", CONFGATE_PARAM_INTEGER, "15", "frames",
     "Failing frames in a row after which the track restarts on the newest prediction (0.5 s at 30 Hz).", 1.0,
     4294967295.0, CONFGATE_ROLE_PLAIN},
    {"flip_window_deg", CONFGATE_PARAM_NUMBER, "30", "deg",
     "A failing prediction within this of the track's opposite (180 deg away) is a flip (0: none is).", 0.0, 90.0,
     CONFGATE_ROLE_PLAIN},
    {"max_flip_rejections", CONFGATE_PARAM_INTEGER, "90", "frames",
     "Failing frames in a row, all flips, after which a track fused at least as many times restarts on the "
     "newest prediction (3 s at 30 Hz): a box's 180 deg ambiguity outlasts a missed manoeuvre.",
     1.0, 4294967295.0, CONFGATE_ROLE_PLAIN},
};
}  // namespace

}  // namespace confgate::proxies

CONFGATE_EXPORT_PLUGIN(confgate::proxies::InnovationProxy, confgate::sdk::ReliabilityProxy, "confgate/InnovationProxy",
                       "Consistency proxy: passes iff a constant-turn-rate Kalman filter's normalised innovation "
                       "squared of the prediction is <= max_nis.",
                       confgate::proxies::kParams)
