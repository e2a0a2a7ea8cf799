#include "confgate/evaluation/failure_models.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "confgate/sdk/angles.hpp"

namespace confgate::runtime {
namespace {

// splitmix64: small, seedable, the same on every platform.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() noexcept { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  double log_uniform(double lo, double hi) noexcept { return std::exp(uniform(std::log(lo), std::log(hi))); }

 private:
  std::uint64_t state_;
};

struct Box {
  double x0, y0, x1, y1;
};

Box box_of(const sdk::Observation& o) noexcept {
  // area = w h and aspect_ratio = h / w, in image fractions.
  const double w = std::sqrt(o.area / o.aspect_ratio), h = o.aspect_ratio * w;
  return {o.cx - w / 2, o.cy - h / 2, o.cx + w / 2, o.cy + h / 2};
}

// The visible part of `b` inside the image, as the observation's box.
void set_visible(sdk::Observation& o, Box b) noexcept {
  b.x0 = std::clamp(b.x0, 0.0, 1.0);
  b.x1 = std::clamp(b.x1, 0.0, 1.0);
  b.y0 = std::clamp(b.y0, 0.0, 1.0);
  b.y1 = std::clamp(b.y1, 0.0, 1.0);
  // At least a sliver stays: a box of no area is no detection (that is dropout's).
  const double w = std::max(b.x1 - b.x0, 1e-4), h = std::max(b.y1 - b.y0, 1e-4);
  o.cx = std::clamp((b.x0 + b.x1) / 2, 0.0, 1.0);
  o.cy = std::clamp((b.y0 + b.y1) / 2, 0.0, 1.0);
  o.area = std::clamp(w * h, 1e-12, 1.0);
  o.aspect_ratio = h / w;
  o.box_angle = std::numeric_limits<double>::quiet_NaN();  // an occluded box's orientation is not the vehicle's
  o.box_elongation = std::numeric_limits<double>::quiet_NaN();
}

// One burst's distractor or occluder, drawn when it starts.
struct Burst {
  double cx = 0, cy = 0, area_scale = 1, aspect_scale = 1;  // outlier
  int side = 0;                                             // occlusion: 0 left, 1 right, 2 top, 3 bottom
  bool edge = false;                                        // occlusion by the image edge
  double hidden = 0;                                        // occluded fraction
};

void occlude(sdk::Observation& o, const Burst& burst) noexcept {
  Box b = box_of(o);
  const double w = b.x1 - b.x0, h = b.y1 - b.y0;
  if (burst.edge) {
    // Leaving the frame: the box slides past the nearest edge by `hidden` of its size.
    const double to_edge[4] = {b.x0, 1.0 - b.x1, b.y0, 1.0 - b.y1};
    const int side = static_cast<int>(std::min_element(to_edge, to_edge + 4) - to_edge);
    const double dx = side == 0 ? -(b.x0 + burst.hidden * w) : side == 1 ? (1.0 - b.x1) + burst.hidden * w : 0.0;
    const double dy = side == 2 ? -(b.y0 + burst.hidden * h) : side == 3 ? (1.0 - b.y1) + burst.hidden * h : 0.0;
    b = {b.x0 + dx, b.y0 + dy, b.x1 + dx, b.y1 + dy};
  } else {
    switch (burst.side) {
      case 0:
        b.x0 += burst.hidden * w;
        break;
      case 1:
        b.x1 -= burst.hidden * w;
        break;
      case 2:
        b.y0 += burst.hidden * h;
        break;
      default:
        b.y1 -= burst.hidden * h;
        break;
    }
  }
  set_visible(o, b);
}

}  // namespace

std::string_view failure_name(FailureKind kind) noexcept {
  switch (kind) {
    case FailureKind::kOutlierBurst:
      return "outlier_burst";
    case FailureKind::kFlip:
      return "flip";
    case FailureKind::kDropout:
      return "dropout";
    case FailureKind::kOcclusion:
      return "occlusion";
  }
  return "?";
}

std::optional<FailureKind> parse_failure_kind(std::string_view name) noexcept {
  for (int k = 0; k < kFailureKinds; ++k)
    if (failure_name(static_cast<FailureKind>(k)) == name) return static_cast<FailureKind>(k);
  return std::nullopt;
}

std::vector<FailureModel> default_failure_models() {
  // Rates from rare (one burst in 20 s) to frequent (one a second); lengths
  // of a few frames (a distractor, a flip) to half a second (a dropout or an
  // occlusion), at 30 Hz.
  return {{FailureKind::kOutlierBurst, {0.05, 0.2, 1.0}, 5, "built-in default"},
          {FailureKind::kFlip, {0.05, 0.2, 1.0}, 8, "built-in default"},
          {FailureKind::kDropout, {0.05, 0.2, 1.0}, 15, "built-in default"},
          {FailureKind::kOcclusion, {0.05, 0.2, 1.0}, 15, "built-in default"}};
}

double frames_per_second(std::span<const sdk::Observation> obs) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < obs.size(); ++i) {
    const double dt = obs[i].stamp - obs[i - 1].stamp;
    if (std::isfinite(dt) && dt > 0) steps.push_back(dt);
  }
  if (steps.empty()) return 30.0;
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double median = steps[steps.size() / 2];
  return median > 0 ? 1.0 / median : 30.0;
}

void inject_before_prediction(const FailureModel& model, double level, double fps, std::uint64_t seed,
                              std::span<sdk::Observation> obs, std::vector<FrameFault>& marks) {
  marks.assign(obs.size(), FrameFault::kNone);
  if (!(level > 0) || !(fps > 0)) return;
  Random random(seed);
  const double start = std::min(1.0, level / fps);             // a burst starts on a frame
  const double stop = 1.0 / std::max(1.0, model.mean_frames);  // geometric length, mean mean_frames
  const FrameFault fault[] = {FrameFault::kOutlier, FrameFault::kFlip, FrameFault::kDropped, FrameFault::kOccluded};
  int left = 0;
  Burst burst;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (left == 0 && random.uniform() < start) {
      left = 1;
      while (random.uniform() >= stop && left < 100000) ++left;
      burst.cx = random.uniform(0.05, 0.95);
      burst.cy = random.uniform(0.05, 0.95);
      burst.area_scale = random.log_uniform(0.25, 4.0);
      burst.aspect_scale = random.log_uniform(0.5, 2.0);
      burst.side = static_cast<int>(random.next() % 4);
      burst.edge = random.uniform() < 0.5;
      burst.hidden = random.uniform(0.3, 0.8);
    }
    if (left == 0) continue;
    --left;
    sdk::Observation& o = obs[i];
    marks[i] = fault[static_cast<int>(model.kind)];
    if (model.kind == FailureKind::kOutlierBurst) {
      o.cx = burst.cx;
      o.cy = burst.cy;
      o.area = std::clamp(o.area * burst.area_scale, 1e-12, 1.0);
      o.aspect_ratio *= burst.aspect_scale;
      o.box_angle = std::numeric_limits<double>::quiet_NaN();
      o.box_elongation = std::numeric_limits<double>::quiet_NaN();
    } else if (model.kind == FailureKind::kOcclusion) {
      occlude(o, burst);
    }
  }
}

void inject_after_prediction(std::span<sdk::Observation> obs, std::span<const FrameFault> marks) noexcept {
  for (std::size_t i = 0; i < obs.size() && i < marks.size(); ++i) {
    if (marks[i] == FrameFault::kFlip) obs[i].theta_hat = sdk::wrap_deg(obs[i].theta_hat + 180.0);
    if (marks[i] == FrameFault::kDropped) obs[i].theta_hat = std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace confgate::runtime
