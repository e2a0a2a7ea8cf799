#include "confgate/vision/camera_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "confgate/vision/ugv_model.hpp"

namespace {
using namespace confgate::vision;

TEST(CameraModel, OpticalAxisProjectsToPrincipalPoint) {
  CameraModel cam;
  const double psi = cam.yaw_deg * M_PI / 180.0, theta = cam.pitch_deg * M_PI / 180.0;
  const cv::Vec3d point = cam.position + 3.0 * cv::Vec3d(std::cos(psi) * std::cos(theta),
                                                         std::sin(psi) * std::cos(theta), -std::sin(theta));
  const cv::Vec3d pc = cam.rotation() * point + cam.translation();
  EXPECT_NEAR(pc[0], 0.0, 1e-12);
  EXPECT_NEAR(pc[1], 0.0, 1e-12);
  EXPECT_NEAR(pc[2], 3.0, 1e-12);
}

TEST(CameraModel, RotationIsOrthonormal) {
  CameraModel cam;
  cam.yaw_deg = 37.0;
  cam.pitch_deg = 12.0;
  const cv::Matx33d should_be_identity = cam.rotation() * cam.rotation().t();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(should_be_identity(r, c), r == c ? 1.0 : 0.0, 1e-12);
}

TEST(CameraModel, CentreColumnLooksAlongTheYaw) {
  CameraModel cam;
  for (double v : {200.0, 320.0, 600.0}) EXPECT_NEAR(cam.bearing_of_pixel(cam.cx, v), cam.yaw_deg, 1e-9);
  // Right of centre is clockwise (smaller heading) with z up.
  EXPECT_LT(cam.bearing_of_pixel(cam.cx + 100, 400), cam.yaw_deg);
}

TEST(CameraModel, BearingOfPixelInvertsProjection) {
  // A ground point projected with cv::projectPoints, back through bearing_of_pixel.
  CameraModel cam;
  cam.yaw_deg = 170.0;  // near the seam
  UgvSize flat{0.001, 0.001, 0.001};
  for (double lateral : {-0.8, 0.0, 0.5}) {
    const double psi = cam.yaw_deg * M_PI / 180.0;
    const double x = cam.position[0] + 2.5 * std::cos(psi) + lateral * std::sin(psi);
    const double y = cam.position[1] + 2.5 * std::sin(psi) - lateral * std::cos(psi);
    const Projection p = project_ugv(cam, {x, y, 0.0}, flat);
    ASSERT_TRUE(p.in_front);
    const double u = (p.box.x1 + p.box.x2) / 2, v = (p.box.y1 + p.box.y2) / 2;
    EXPECT_NEAR(cam.bearing_of_pixel(u, v), bearing_deg(cam.position, x, y), 0.01) << lateral;
  }
}

// The ground homography takes the pixel of a ground point (projected by the
// independent path, project_ugv with cv::projectPoints) back to that point.
TEST(CameraModel, TheGroundHomographyInvertsTheProjectionOfGroundPoints) {
  CameraModel cam;
  cam.yaw_deg = 60.0;
  const cv::Matx33d h = cam.ground_homography();
  EXPECT_DOUBLE_EQ(std::fabs(h(2, 2)), 1.0);
  // In view below the horizon w > 0, above it w < 0 (the predictors' horizon test).
  EXPECT_GT((h * cv::Vec3d(cam.cx, cam.height - 1.0, 1.0))[2], 0.0);
  EXPECT_LT((h * cv::Vec3d(cam.cx, cam.horizon_row() - 20.0, 1.0))[2], 0.0);
  UgvSize flat{0.001, 0.001, 0.001};
  for (const auto& [ahead, lateral] : {std::pair{2.0, 0.0}, {3.5, -0.7}, {1.5, 0.4}}) {
    const double psi = cam.yaw_deg * M_PI / 180.0;
    const double x = cam.position[0] + ahead * std::cos(psi) + lateral * std::sin(psi);
    const double y = cam.position[1] + ahead * std::sin(psi) - lateral * std::cos(psi);
    const Projection p = project_ugv(cam, {x, y, 0.0}, flat);
    ASSERT_TRUE(p.in_front);
    const cv::Vec3d g = h * cv::Vec3d((p.box.x1 + p.box.x2) / 2, (p.box.y1 + p.box.y2) / 2, 1.0);
    EXPECT_NEAR(g[0] / g[2], x, 2e-3) << ahead << " " << lateral;
    EXPECT_NEAR(g[1] / g[2], y, 2e-3) << ahead << " " << lateral;
  }
}

TEST(UgvModel, BoxStraightAheadIsCentredAndShrinksWithDistance) {
  CameraModel cam;
  const double psi = cam.yaw_deg * M_PI / 180.0;
  double previous_width = 1e9;
  for (double d : {2.0, 3.0, 4.5}) {
    const Projection p = project_ugv(cam, {d * std::cos(psi), d * std::sin(psi), cam.yaw_deg}, UgvSize{});
    ASSERT_TRUE(p.in_front);
    EXPECT_NEAR((p.box.x1 + p.box.x2) / 2, cam.cx, 1e-6);  // symmetric about the optical axis
    EXPECT_LT(p.box.width(), previous_width);
    previous_width = p.box.width();
  }
}

TEST(UgvModel, BehindTheCameraIsNotInFront) {
  CameraModel cam;
  const double psi = cam.yaw_deg * M_PI / 180.0;
  EXPECT_FALSE(project_ugv(cam, {-2 * std::cos(psi), -2 * std::sin(psi), 0}, UgvSize{}).in_front);
}

TEST(UgvModel, ClipToImage) {
  BoxPx b{-10, 100, 50, 700};
  EXPECT_TRUE(clip_to_image(b, 640, 640));
  EXPECT_DOUBLE_EQ(b.x1, 0);
  EXPECT_DOUBLE_EQ(b.y2, 640);
  BoxPx outside{700, 10, 800, 20};
  EXPECT_FALSE(clip_to_image(outside, 640, 640));
}
}  // namespace
