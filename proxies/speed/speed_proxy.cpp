// Does the track move fast enough for its motion to carry a heading? The box
// centre is mapped to the ground (the same homography parameters as the
// motion predictor) and the speed is the distance covered over the last
// `window` frames divided by their time. Ready once the window is full;
// passes when the speed is at least min_speed.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "confgate/predictors/track_parameters.hpp"
#include "confgate/sdk/export.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::proxies {

class SpeedProxy final : public sdk::ReliabilityProxy {
  static constexpr std::size_t kMaxWindow = 64;

 public:
  void configure(const sdk::ParameterSet& p) override {
    map_ = predictors::ground_map_of(p);
    min_speed_ = p.number("min_speed");
    window_ = static_cast<std::size_t>(p.integer("window"));
    nominal_dt_ = p.number("nominal_dt");
    max_gap_ = p.number("max_gap");
    reset();
  }
  void reset() noexcept override {
    size_ = 0;
    head_ = 0;
    last_stamp_ = std::numeric_limits<double>::quiet_NaN();
    clock_ = 0.0;
  }
  void evaluate_batch(std::span<const sdk::Observation> in, std::span<sdk::ProxyVerdict> out) noexcept override {
    sdk::evaluate_each(*this, in, out);
  }

  sdk::ProxyVerdict evaluate(const sdk::Observation& o) noexcept override {
    double x, y;
    if (!map_.ground(o.cx, o.cy, x, y)) {
      reset();
      return {};
    }
    // Time: the stamps when there are, else nominal_dt a frame; a gap restarts.
    double dt = nominal_dt_;
    if (std::isfinite(o.stamp) && std::isfinite(last_stamp_)) dt = o.stamp - last_stamp_;
    if (std::isfinite(o.stamp)) last_stamp_ = o.stamp;
    if (size_ > 0 && !(dt >= 0.0 && dt <= max_gap_)) {
      size_ = 0;
      dt = 0.0;
    }
    clock_ = size_ == 0 ? 0.0 : clock_ + dt;
    points_[head_] = {x, y, clock_};
    head_ = (head_ + 1) % kMaxWindow;
    if (size_ < window_ + 1) ++size_;
    if (size_ < window_ + 1) return {};
    const Point& newest = points_[(head_ + kMaxWindow - 1) % kMaxWindow];
    const Point& oldest = points_[(head_ + kMaxWindow - 1 - window_) % kMaxWindow];
    const double elapsed = newest.t - oldest.t;
    if (!(elapsed > 0.0)) return {};
    const double speed = std::hypot(newest.x - oldest.x, newest.y - oldest.y) / elapsed;
    return {speed, true, speed >= min_speed_};
  }

 private:
  struct Point {
    double x = 0, y = 0, t = 0;
  };
  predictors::GroundMap map_;
  std::array<Point, kMaxWindow> points_{};
  std::size_t size_ = 0, head_ = 0, window_ = 5;
  double min_speed_ = 0.5, nominal_dt_ = 1.0 / 30, max_gap_ = 1.0, last_stamp_ = 0.0, clock_ = 0.0;
};

namespace {
const confgate_param_spec kParams[] = {
    CONFGATE_GROUND_MAP_PARAMS,
    {"min_speed", CONFGATE_PARAM_NUMBER, "0.5", "unit/s",
     "Slowest ground speed that passes (the homography's unit per second)", 0.0,
     std::numeric_limits<double>::infinity(), CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_ABOVE},
    {"window", CONFGATE_PARAM_INTEGER, "5", "frames", "Frames the speed is measured over", 1, 63, CONFGATE_ROLE_PLAIN},
    {"nominal_dt", CONFGATE_PARAM_NUMBER, "0.0333333", "s", "Time between frames assumed when frames carry no stamps",
     1e-6, 1e3, CONFGATE_ROLE_PLAIN},
    {"max_gap", CONFGATE_PARAM_NUMBER, "1", "s", "A longer gap between frames starts the window again", 1e-6, 1e6,
     CONFGATE_ROLE_PLAIN},
};
}  // namespace

}  // namespace confgate::proxies

CONFGATE_EXPORT_PLUGIN(confgate::proxies::SpeedProxy, confgate::sdk::ReliabilityProxy, "confgate/SpeedProxy",
                       "Motion proxy: passes iff the track's ground speed over the window is >= min_speed.",
                       confgate::proxies::kParams)
