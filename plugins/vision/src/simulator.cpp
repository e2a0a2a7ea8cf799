#include "confgate/vision/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace confgate::vision {
namespace {
constexpr std::int64_t kLongestEpisode = 120;  // frames; see the schedule() calls
}  // namespace

Simulator::Simulator(SimConfig config)
    : config_(std::move(config)),
      scenario_(config_.scenario, config_.camera, config_.fps, config_.ugv_speed),
      rng_(config_.seed) {
  if (config_.frames < 0) throw std::invalid_argument("frames must be >= 0");
  if (config_.camera.width <= 0 || config_.camera.height <= 0)
    throw std::invalid_argument("image size must be positive");
  for (double& phase : drift_phase_) phase = 2.0 * M_PI * unit_uniform_(rng_);
  if (!config_.degradations) return;
  // Episodes are drawn up front so the schedule does not depend on how the
  // per-frame noise is consumed.
  const double minutes = static_cast<double>(config_.frames) / config_.fps / 60.0;
  const auto schedule = [&](double per_minute, int kind, int min_len, int max_len, double min_fraction,
                            double max_fraction) {
    const auto count = static_cast<int>(std::round(per_minute * minutes));
    for (int i = 0; i < count; ++i) {
      Episode e;
      e.start = static_cast<std::int64_t>(unit_uniform_(rng_) * static_cast<double>(config_.frames));
      e.length = min_len + static_cast<std::int64_t>(unit_uniform_(rng_) * (max_len - min_len));
      e.kind = kind;
      e.side = static_cast<int>(unit_uniform_(rng_) * 4.0) % 4;
      e.fraction = min_fraction + (max_fraction - min_fraction) * unit_uniform_(rng_);
      episodes_.push_back(e);
    }
  };
  schedule(config_.jitter_per_minute, 0, 10, 30, 0.0, 0.0);
  schedule(config_.occlusion_per_minute, 1, 15, 45, 0.2, 0.5);
  schedule(config_.leave_per_minute, 2, 60, 120, 1.6, 2.2);  // fraction = detour amplitude [m]
  std::sort(episodes_.begin(), episodes_.end(), [](const Episode& a, const Episode& b) { return a.start < b.start; });
}

bool Simulator::next(SimFrame& out) {
  if (frame_ >= config_.frames) return false;
  const std::int64_t frame = frame_++;
  observe(frame, scenario_.ugv_at(frame), out);
  return true;
}

void Simulator::observe(std::int64_t frame, const UgvPose& pose, SimFrame& out) {
  observe(frame, pose, config_.camera.position, out);
}

void Simulator::observe(std::int64_t frame, const UgvPose& pose, const cv::Vec3d& camera_position, SimFrame& out) {
  const double t = static_cast<double>(frame) / config_.fps;

  out.camera = config_.camera;
  out.camera.position = camera_position;
  // Hover drift: slow sinusoids, amplitude uav_drift, periods of 7-13 s.
  const double periods[3] = {11.0, 13.0, 7.0};
  for (int i = 0; i < 3; ++i)
    out.camera.position[i] += config_.uav_drift * std::sin(2.0 * M_PI * t / periods[i] + drift_phase_[i]);
  out.ugv = pose;
  out.occlusion = 0.0;
  out.jitter = false;
  out.detour = 0.0;
  // Episodes are sorted by start and last at most kLongestEpisode frames, so
  // only those starting in the last kLongestEpisode frames can be active.
  auto first = std::lower_bound(episodes_.begin(), episodes_.end(), frame - kLongestEpisode,
                                [](const Episode& e, std::int64_t f) { return e.start < f; });
  for (auto it = first; it != episodes_.end() && it->start <= frame; ++it) {
    const Episode& e = *it;
    if (frame >= e.start + e.length) continue;
    if (e.kind == 0) out.jitter = true;
    if (e.kind == 1) {
      out.occlusion = e.fraction;
      out.occlusion_side = e.side;
    }
    if (e.kind == 2) {
      // Out towards one side of the image and back, smoothly.
      const double s = static_cast<double>(frame - e.start) / static_cast<double>(e.length);
      out.detour = (e.side % 2 == 0 ? 1.0 : -1.0) * e.fraction * std::sin(M_PI * s);
    }
  }
  if (out.detour != 0.0) {
    const double psi = out.camera.yaw_deg * M_PI / 180.0;  // camera right = (sin psi, -cos psi)
    out.ugv.x += out.detour * std::sin(psi);
    out.ugv.y -= out.detour * std::cos(psi);
  }
  out.projection = project_ugv(out.camera, out.ugv, config_.ugv);

  sdk::Detection& d = out.detection;
  d = sdk::Detection{};
  d.frame = frame;
  d.stamp = t;
  d.image_width = out.camera.width;
  d.image_height = out.camera.height;
  d.theta_gt = bearing_deg(out.camera.position, out.ugv.x, out.ugv.y);

  // Draw every random number every frame so episodes do not shift the stream.
  double noise[4];
  for (double& n : noise) n = unit_normal_(rng_);
  const bool dropout = unit_uniform_(rng_) < config_.dropout_probability;
  if (!out.projection.in_front) return;

  BoxPx box = out.projection.box;
  if (out.occlusion > 0.0) {
    const double w = box.width(), h = box.height(), f = out.occlusion;
    switch (out.occlusion_side) {
      case 0:
        box.x1 += f * w;
        break;
      case 1:
        box.x2 -= f * w;
        break;
      case 2:
        box.y1 += f * h;
        break;
      default:
        box.y2 -= f * h;
        break;
    }
  }
  const double sigma = out.jitter ? config_.jitter_noise_px : config_.edge_noise_px;
  box.x1 += sigma * noise[0];
  box.y1 += sigma * noise[1];
  box.x2 += sigma * noise[2];
  box.y2 += sigma * noise[3];
  if (box.x1 > box.x2) std::swap(box.x1, box.x2);
  if (box.y1 > box.y2) std::swap(box.y1, box.y2);
  if (dropout || !clip_to_image(box, out.camera.width, out.camera.height)) return;
  d.detected = true;
  d.x1 = box.x1;
  d.y1 = box.y1;
  d.x2 = box.x2;
  d.y2 = box.y2;
  d.score = std::clamp(0.95 - out.occlusion - (out.jitter ? 0.2 : 0.0), 0.05, 1.0);
}

}  // namespace confgate::vision
