#include "confgate/vision/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

namespace confgate::vision {
namespace {
constexpr int kTexturePx = 1024;
constexpr double kTextureMetres = 10.0;  // the texture covers 10 m x 10 m around the arena centre
}  // namespace

Renderer::Renderer(const CameraModel& nominal, const SimConfig& sim, const RenderConfig& config)
    : config_(config), ugv_(sim.ugv) {
  // Floor: grey tiles with grout lines and low-frequency stains, seeded.
  cv::RNG rng(config.seed);
  floor_texture_.create(kTexturePx, kTexturePx, CV_8UC3);
  const int tile = kTexturePx / 20;  // 0.5 m tiles
  for (int r = 0; r < kTexturePx; r += tile)
    for (int c = 0; c < kTexturePx; c += tile) {
      const int g = 120 + rng.uniform(-12, 12);
      cv::rectangle(floor_texture_, {c, r, tile, tile}, cv::Scalar(g + 5, g, g - 8), cv::FILLED);
    }
  for (int i = 0; i <= kTexturePx; i += tile) {
    cv::line(floor_texture_, {i, 0}, {i, kTexturePx}, cv::Scalar(70, 70, 70), 2);
    cv::line(floor_texture_, {0, i}, {kTexturePx, i}, cv::Scalar(70, 70, 70), 2);
  }
  cv::Mat stains(kTexturePx / 32, kTexturePx / 32, CV_8UC3);
  rng.fill(stains, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(10));
  cv::resize(stains, stains, floor_texture_.size(), 0, 0, cv::INTER_CUBIC);
  cv::add(floor_texture_, stains, floor_texture_);
  // Texture pixel (u, v) -> world (x, y): centred on the arena, u along +x, v along -y.
  const double s = kTextureMetres / kTexturePx;
  const cv::Vec2d centre = arena_centre(nominal);
  const double cx = centre[0], cy = centre[1];
  floor_to_world_ = {s, 0.0, cx - kTextureMetres / 2, 0.0, -s, cy + kTextureMetres / 2, 0.0, 0.0, 1.0};

  // Sensor noise: a few precomputed fields, added with saturation.
  std::mt19937_64 noise_rng(config.seed ^ 0x9e3779b97f4a7c15ULL);
  for (int i = 0; i < 4 && config.noise_sigma > 0.0; ++i) {
    cv::Mat n(nominal.height, nominal.width, CV_16SC3);
    cv::RNG r(noise_rng());
    r.fill(n, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(config.noise_sigma));
    cv::Mat plus, minus;
    cv::max(n, 0, plus);
    cv::max(-n, 0, minus);
    plus.convertTo(plus, CV_8UC3);
    minus.convertTo(minus, CV_8UC3);
    noise_plus_.push_back(plus);
    noise_minus_.push_back(minus);
  }
}

void Renderer::render_floor(const CameraModel& camera) {
  // Re-warp only when the camera moved by more than 0.5 mm: a hovering UAV
  // sees the same floor for many frames.
  if (cv::norm(camera.position - floor_pose_) < 5e-4 && !floor_.empty()) return;
  floor_pose_ = camera.position;
  const cv::Matx33d R = camera.rotation();
  const cv::Vec3d t = camera.translation();
  // Ground plane z = 0: image ~ K [r1 r2 t] [x y 1]^T.
  const cv::Matx33d plane(R(0, 0), R(0, 1), t[0], R(1, 0), R(1, 1), t[1], R(2, 0), R(2, 1), t[2]);
  const cv::Matx33d H = camera.intrinsics() * plane * floor_to_world_;
  cv::warpPerspective(floor_texture_, floor_, cv::Mat(H), {camera.width, camera.height}, cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(90, 90, 90));
  const int horizon = std::clamp(static_cast<int>(std::ceil(camera.horizon_row())) + 1, 0, camera.height);
  if (horizon > 0) floor_.rowRange(0, horizon).setTo(cv::Scalar(185, 190, 200));  // wall
}

const cv::Mat& Renderer::render(const SimFrame& frame) {
  const CameraModel& camera = frame.camera;
  render_floor(camera);
  floor_.copyTo(image_);
  const Projection& p = frame.projection;
  if (p.in_front) {
    // Faces (indices into the 8 corners) with outward normals in the body frame.
    const std::array<std::array<int, 4>, 5> faces = {{
        {4, 5, 6, 7},  // top
        {0, 1, 5, 4},  // front
        {1, 2, 6, 5},  // right
        {2, 3, 7, 6},  // rear
        {3, 0, 4, 7},  // left
    }};
    const auto corners = ugv_corners(frame.ugv, ugv_);
    struct Face {
      double depth;
      int index;
    };
    std::array<Face, 5> order{};
    const cv::Vec3d cam = camera.position;
    for (int i = 0; i < 5; ++i) {
      cv::Point3d c(0, 0, 0);
      for (int k : faces[i]) c += corners[k] * 0.25;
      order[i] = {cv::norm(cv::Vec3d(c.x, c.y, c.z) - cam), i};
    }
    std::sort(order.begin(), order.end(), [](const Face& a, const Face& b) { return a.depth > b.depth; });
    const cv::Scalar colours[5] = {{40, 40, 230}, {20, 20, 90}, {30, 30, 190}, {35, 35, 170}, {30, 30, 200}};
    for (const Face& f : order) {
      std::array<cv::Point, 4> polygon;
      for (int k = 0; k < 4; ++k) {
        const cv::Point2d q = p.corners[faces[f.index][k]];
        polygon[k] = {static_cast<int>(std::lround(q.x * 16)), static_cast<int>(std::lround(q.y * 16))};
      }
      cv::fillConvexPoly(image_, polygon.data(), 4, colours[f.index], cv::LINE_AA, 4);
    }
    if (frame.occlusion > 0.0) {
      // A grey pillar in front of the UGV hides the scripted fraction of its box.
      BoxPx b = p.box;
      const double w = b.width(), h = b.height(), f = frame.occlusion;
      cv::Rect2d r;
      switch (frame.occlusion_side) {
        case 0:
          r = {b.x1 - 2, b.y1 - 2, f * w + 2, h + 4};
          break;
        case 1:
          r = {b.x2 - f * w, b.y1 - 2, f * w + 2, h + 4};
          break;
        case 2:
          r = {b.x1 - 2, b.y1 - 2, w + 4, f * h + 2};
          break;
        default:
          r = {b.x1 - 2, b.y2 - f * h, w + 4, f * h + 2};
          break;
      }
      cv::rectangle(image_, cv::Rect(r), cv::Scalar(110, 115, 120), cv::FILLED);
    }
  }
  if (!noise_plus_.empty()) {
    const std::size_t k = frames_ % noise_plus_.size();
    cv::add(image_, noise_plus_[k], image_);
    cv::subtract(image_, noise_minus_[k], image_);
  }
  if (config_.blur_sigma > 0.0) cv::GaussianBlur(image_, image_, {3, 3}, config_.blur_sigma);
  ++frames_;
  return image_;
}

}  // namespace confgate::vision
