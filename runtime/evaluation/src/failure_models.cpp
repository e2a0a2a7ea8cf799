#include "confgate/evaluation/failure_models.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "confgate/sdk/angles.hpp"

namespace confgate::evaluation {

namespace {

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

void occlude(sdk::Observation& o, int burst_side, bool burst_edge, double burst_hidden) noexcept {
  Box b = box_of(o);
  const double w = b.x1 - b.x0, h = b.y1 - b.y0;
  if (burst_edge) {
    // Leaving the frame: the box slides past the nearest edge by `hidden` of its size.
    const double to_edge[4] = {b.x0, 1.0 - b.x1, b.y0, 1.0 - b.y1};
    const int side = static_cast<int>(std::min_element(to_edge, to_edge + 4) - to_edge);
    const double dx = side == 0 ? -(b.x0 + burst_hidden * w) : side == 1 ? (1.0 - b.x1) + burst_hidden * w : 0.0;
    const double dy = side == 2 ? -(b.y0 + burst_hidden * h) : side == 3 ? (1.0 - b.y1) + burst_hidden * h : 0.0;
    b = {b.x0 + dx, b.y0 + dy, b.x1 + dx, b.y1 + dy};
  } else {
    switch (burst_side) {
      case 0:
        b.x0 += burst_hidden * w;
        break;
      case 1:
        b.x1 -= burst_hidden * w;
        break;
      case 2:
        b.y0 += burst_hidden * h;
        break;
      default:
        b.y1 -= burst_hidden * h;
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

BurstProcess::BurstProcess(const FailureModel& model, double level, double fps, std::uint64_t seed)
    : kind_(model.kind), state_(seed) {
  if (level > 0 && fps > 0) start_ = std::min(1.0, level / fps);  // a burst starts on a frame
  stop_ = 1.0 / std::max(1.0, model.mean_frames);                 // geometric length, mean mean_frames
}

// splitmix64: small, seedable, the same on every platform.
std::uint64_t BurstProcess::draw() noexcept {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double BurstProcess::uniform() noexcept { return (static_cast<double>(draw() >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)

bool BurstProcess::step() noexcept {
  if (start_ <= 0) return false;
  if (left_ == 0 && uniform() < start_) {
    left_ = 1;
    while (uniform() >= stop_ && left_ < 100000) ++left_;
    burst_.cx = uniform(0.05, 0.95);
    burst_.cy = uniform(0.05, 0.95);
    burst_.area_scale = std::exp(uniform(std::log(0.25), std::log(4.0)));
    burst_.aspect_scale = std::exp(uniform(std::log(0.5), std::log(2.0)));
    burst_.side = static_cast<int>(draw() % 4);
    burst_.edge = uniform() < 0.5;
    burst_.hidden = uniform(0.3, 0.8);
  }
  if (left_ == 0) return false;
  --left_;
  return true;
}

FrameFault BurstProcess::next_without_box() noexcept {
  if (!step()) return FrameFault::kNone;
  const FrameFault fault[] = {FrameFault::kOutlier, FrameFault::kFlip, FrameFault::kDropped, FrameFault::kOccluded};
  return fault[static_cast<int>(kind_)];
}

FrameFault BurstProcess::next(sdk::Observation& o) noexcept {
  const FrameFault mark = next_without_box();
  if (mark == FrameFault::kOutlier) {
    o.cx = burst_.cx;
    o.cy = burst_.cy;
    o.area = std::clamp(o.area * burst_.area_scale, 1e-12, 1.0);
    o.aspect_ratio *= burst_.aspect_scale;
    o.box_angle = std::numeric_limits<double>::quiet_NaN();
    o.box_elongation = std::numeric_limits<double>::quiet_NaN();
  } else if (mark == FrameFault::kOccluded) {
    occlude(o, burst_.side, burst_.edge, burst_.hidden);
  }
  return mark;
}

void inject_before_prediction(const FailureModel& model, double level, double fps, std::uint64_t seed,
                              std::span<sdk::Observation> obs, std::vector<FrameFault>& marks) {
  marks.assign(obs.size(), FrameFault::kNone);
  BurstProcess bursts(model, level, fps, seed);
  for (std::size_t i = 0; i < obs.size(); ++i) marks[i] = bursts.next(obs[i]);
}

void inject_after_prediction(std::span<sdk::Observation> obs, std::span<const FrameFault> marks) noexcept {
  for (std::size_t i = 0; i < obs.size() && i < marks.size(); ++i) {
    if (marks[i] == FrameFault::kFlip) obs[i].theta_hat = sdk::wrap_deg(obs[i].theta_hat + 180.0);
    if (marks[i] == FrameFault::kDropped) obs[i].theta_hat = std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace confgate::evaluation
