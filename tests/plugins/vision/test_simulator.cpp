#include "confgate/vision/simulator.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "confgate/sdk/angles.hpp"
#include "confgate/vision/detector.hpp"
#include "confgate/vision/renderer.hpp"

namespace {
using namespace confgate::vision;

std::vector<SimFrame> run(SimConfig c) {
  Simulator sim(c);
  std::vector<SimFrame> out;
  SimFrame f;
  while (sim.next(f)) out.push_back(f);
  return out;
}

TEST(Simulator, SameSeedSameSequenceOtherSeedOther) {
  SimConfig c;
  c.frames = 2000;
  const auto a = run(c), b = run(c);
  c.seed = 2;
  const auto other = run(c);
  ASSERT_EQ(a.size(), 2000u);
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].detection.x1, b[i].detection.x1);
    EXPECT_EQ(a[i].detection.theta_gt, b[i].detection.theta_gt);
    differ += a[i].detection.x1 != other[i].detection.x1;
  }
  EXPECT_GT(differ, 1900);
}

// The closed loop observes poses of its own; given the scenario's, observe()
// is next() frame for frame (same draws, same episodes, same boxes).
TEST(Simulator, ObservingTheScenariosPoseIsNext) {
  SimConfig c;
  c.frames = 1500;
  c.seed = 5;
  const auto expected = run(c);
  Simulator sim(c);
  SimFrame f;
  for (std::int64_t k = 0; k < c.frames; ++k) {
    sim.observe(k, sim.scenario().ugv_at(k), f);
    const auto& e = expected[static_cast<std::size_t>(k)];
    ASSERT_EQ(f.detection.detected, e.detection.detected) << k;
    EXPECT_EQ(f.detection.x1, e.detection.x1) << k;
    EXPECT_EQ(f.detection.y2, e.detection.y2) << k;
    EXPECT_EQ(f.detection.theta_gt, e.detection.theta_gt) << k;
    EXPECT_EQ(f.detour, e.detour) << k;
  }
  // A pose of its own moves the box and the ground truth with it.
  UgvPose moved = sim.scenario().ugv_at(10);
  moved.x += 0.5;
  sim.observe(10, moved, f);
  EXPECT_NE(f.detection.theta_gt, expected[10].detection.theta_gt);
}

TEST(Simulator, GroundTruthIsTheBearingFromUavToUgv) {
  SimConfig c;
  c.frames = 300;
  for (const auto& f : run(c)) {
    const double expected = std::atan2(f.ugv.y - f.camera.position[1], f.ugv.x - f.camera.position[0]) * 180.0 / M_PI;
    EXPECT_NEAR(confgate::sdk::wrap_deg(f.detection.theta_gt - expected), 0.0, 1e-9);
  }
}

TEST(Simulator, BoxesStayInsideTheImageAndNearTheProjection) {
  SimConfig c;
  c.frames = 3000;
  c.degradations = false;
  c.dropout_probability = 0.0;
  for (const auto& f : run(c)) {
    const auto& d = f.detection;
    ASSERT_TRUE(d.detected) << d.frame;
    EXPECT_GE(d.x1, 0.0);
    EXPECT_LE(d.x2, 640.0);
    EXPECT_LT(d.x1, d.x2);
    EXPECT_LT(d.y1, d.y2);
    EXPECT_NEAR(d.x1, std::max(0.0, f.projection.box.x1), 5 * c.edge_noise_px);  // 5 sigma
  }
}

TEST(Simulator, EveryScenarioRunsAndUnknownOnesAreNamed) {
  for (const auto& name : scenario_names()) {
    SimConfig c;
    c.scenario = name;
    c.frames = 600;
    EXPECT_EQ(run(c).size(), 600u) << name;
  }
  SimConfig bad;
  bad.scenario = "zigzag";
  try {
    Simulator s(bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("figure8"), std::string::npos);
  }
}

TEST(Simulator, DegradationsHappen) {
  SimConfig c;  // 12,000 frames = 6.7 minutes
  int occluded = 0, jitter = 0, detour = 0, missing = 0;
  for (const auto& f : run(c)) {
    occluded += f.occlusion > 0;
    jitter += f.jitter;
    detour += f.detour != 0.0;
    missing += !f.detection.detected;
  }
  EXPECT_GT(occluded, 100);
  EXPECT_GT(jitter, 100);
  EXPECT_GT(detour, 100);
  EXPECT_GT(missing, 20);  // dropouts plus frames fully outside the image
}

TEST(Renderer, ColourDetectorRecoversTheProjectedBox) {
  SimConfig c;
  c.frames = 200;
  c.degradations = false;
  Simulator sim(c);
  Renderer renderer(c.camera, c, RenderConfig{});
  ColorBlobDetector detector;
  SimFrame f;
  int frames = 0;
  while (sim.next(f)) {
    const PixelDetection d = detector.detect(renderer.render(f));
    ASSERT_TRUE(d.found);
    // Rendering rasterises the exact projection: a pixel or two of blur.
    EXPECT_NEAR(d.box.x1, f.projection.box.x1, 2.5);
    EXPECT_NEAR(d.box.x2, f.projection.box.x2, 2.5);
    EXPECT_NEAR(d.box.y1, f.projection.box.y1, 2.5);
    EXPECT_NEAR(d.box.y2, f.projection.box.y2, 2.5);
    ++frames;
  }
  EXPECT_EQ(frames, 200);
}

// A red rectangle 80 x 30 px turned by 25 deg (image axes, y down): the
// detector's oriented box has that axis and an elongation of 80 / 30, the
// blurring of rasterisation aside.
TEST(Detector, TheBlobsMinimumAreaRectangleGivesTheOrientedBox) {
  cv::Mat image(240, 320, CV_8UC3, cv::Scalar(40, 120, 40));
  const double a = 25.0 * M_PI / 180.0;
  const cv::Point2d centre(160, 120), along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
  std::vector<cv::Point> corners;
  for (const auto& [u, v] : {std::pair{40.0, 15.0}, {-40.0, 15.0}, {-40.0, -15.0}, {40.0, -15.0}}) {
    const cv::Point2d p = centre + u * along + v * across;
    corners.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  }
  cv::fillConvexPoly(image, corners, cv::Scalar(0, 0, 255));
  ColorBlobDetector detector;
  const PixelDetection d = detector.detect(image);
  ASSERT_TRUE(d.found);
  EXPECT_NEAR(d.box_angle, 25.0, 1.5);
  EXPECT_NEAR(d.box_elongation, 80.0 / 30.0, 0.15);
  confgate::sdk::Detection out;
  apply(d, out);
  EXPECT_EQ(out.box_angle, d.box_angle);
}
}  // namespace
