#include "confgate/evaluation/failure_models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace confgate::evaluation {
namespace {

// A stream at 30 Hz with a box of area 0.01 (0.1 x 0.1) in the middle.
std::vector<sdk::Observation> stream(std::size_t n) {
  std::vector<sdk::Observation> obs(n);
  for (std::size_t i = 0; i < n; ++i) {
    obs[i].frame = static_cast<std::int64_t>(i);
    obs[i].stamp = static_cast<double>(i) / 30.0;
    obs[i].cx = 0.5;
    obs[i].cy = 0.5;
    obs[i].area = 0.01;
    obs[i].aspect_ratio = 1.0;
    obs[i].theta_hat = 170.0;
  }
  return obs;
}

FailureModel model(FailureKind kind, double mean_frames) { return {kind, {0.2}, mean_frames, "test"}; }

TEST(FailureModels, BurstsStartAtTheRateAndLastTheirMeanLength) {
  auto obs = stream(600000);  // 20000 s
  std::vector<FrameFault> marks;
  inject_before_prediction(model(FailureKind::kFlip, 8), 0.2, 30.0, 7, obs, marks);
  std::size_t bursts = 0, in_burst = 0;
  for (std::size_t i = 0; i < marks.size(); ++i) {
    in_burst += marks[i] != FrameFault::kNone;
    bursts += marks[i] != FrameFault::kNone && (i == 0 || marks[i - 1] == FrameFault::kNone);
  }
  // Bursts of mean 8 frames: back-to-back bursts merge now and then, so the
  // measured length is a little above 8.
  EXPECT_NEAR(static_cast<double>(in_burst) / static_cast<double>(bursts), 8.0, 0.4);
  // A burst starts with probability 0.2 / 30 on each frame outside a burst.
  const double quiet_seconds = static_cast<double>(marks.size() - in_burst) / 30.0;
  EXPECT_NEAR(static_cast<double>(bursts) / quiet_seconds, 0.2, 0.02);
}

TEST(FailureModels, TheSameSeedGivesTheSameBurstsAndAnotherSeedOthers) {
  auto a = stream(30000), b = stream(30000), c = stream(30000);
  std::vector<FrameFault> ma, mb, mc;
  inject_before_prediction(model(FailureKind::kOutlierBurst, 5), 0.5, 30.0, 11, a, ma);
  inject_before_prediction(model(FailureKind::kOutlierBurst, 5), 0.5, 30.0, 11, b, mb);
  inject_before_prediction(model(FailureKind::kOutlierBurst, 5), 0.5, 30.0, 12, c, mc);
  EXPECT_EQ(ma, mb);
  EXPECT_NE(ma, mc);
}

// The closed loop draws bursts frame by frame, some frames without a box:
// the same bursts as the batch over the whole stream.
TEST(FailureModels, FrameByFrameBurstsAreTheBatchsWithOrWithoutABox) {
  auto obs = stream(3000), boxes = stream(3000);
  std::vector<FrameFault> marks;
  const FailureModel flip = model(FailureKind::kOutlierBurst, 5);
  inject_before_prediction(flip, 1.0, 30.0, 21, obs, marks);
  BurstProcess bursts(flip, 1.0, 30.0, 21);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const FrameFault mark = i % 7 == 3 ? bursts.next_without_box() : bursts.next(boxes[i]);
    EXPECT_EQ(mark, marks[i]) << i;
    if (i % 7 != 3) {
      EXPECT_EQ(boxes[i].cx, obs[i].cx) << i;
    }
  }
}

TEST(FailureModels, AnOutlierJumpsToADistractorAndRescalesTheBox) {
  auto obs = stream(30000);
  std::vector<FrameFault> marks;
  inject_before_prediction(model(FailureKind::kOutlierBurst, 5), 1.0, 30.0, 3, obs, marks);
  std::size_t outliers = 0;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (marks[i] == FrameFault::kNone) {
      EXPECT_EQ(obs[i].cx, 0.5);
      continue;
    }
    ++outliers;
    EXPECT_EQ(marks[i], FrameFault::kOutlier);
    EXPECT_GE(obs[i].cx, 0.05);
    EXPECT_LE(obs[i].cx, 0.95);
    EXPECT_GE(obs[i].area, 0.01 * 0.25 - 1e-15);
    EXPECT_LE(obs[i].area, 0.01 * 4 + 1e-15);
    EXPECT_GE(obs[i].aspect_ratio, 0.5 - 1e-12);
    EXPECT_LE(obs[i].aspect_ratio, 2.0 + 1e-12);
  }
  EXPECT_GT(outliers, 100u);
}

TEST(FailureModels, FlipsTurnThePredictionAndDropoutsRemoveIt) {
  auto obs = stream(4);
  const std::vector<FrameFault> marks{FrameFault::kNone, FrameFault::kFlip, FrameFault::kDropped,
                                      FrameFault::kOccluded};
  inject_after_prediction(obs, marks);
  EXPECT_EQ(obs[0].theta_hat, 170.0);
  EXPECT_DOUBLE_EQ(obs[1].theta_hat, -10.0);  // 170 + 180 = 350 = -10
  EXPECT_TRUE(std::isnan(obs[2].theta_hat));
  EXPECT_EQ(obs[3].theta_hat, 170.0);  // an occluded box is predicted from, not overwritten
}

TEST(FailureModels, AnOcclusionHidesPartOfTheBoxAndMovesItsCentreWithWhatIsVisible) {
  auto obs = stream(30000);
  std::vector<FrameFault> marks;
  inject_before_prediction(model(FailureKind::kOcclusion, 15), 1.0, 30.0, 5, obs, marks);
  std::size_t occluded = 0, at_an_edge = 0;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (marks[i] != FrameFault::kOccluded) continue;
    ++occluded;
    const double w = std::sqrt(obs[i].area / obs[i].aspect_ratio), h = obs[i].aspect_ratio * w;
    // 30-80% hidden: the visible box is 20-70% of the area (a cut on one side).
    EXPECT_GE(obs[i].area, 0.01 * 0.2 - 1e-12);
    EXPECT_LE(obs[i].area, 0.01 * 0.7 + 1e-12);
    EXPECT_GE(obs[i].cx - w / 2, -1e-12);  // inside the image
    EXPECT_LE(obs[i].cx + w / 2, 1 + 1e-12);
    EXPECT_GE(obs[i].cy - h / 2, -1e-12);
    EXPECT_LE(obs[i].cy + h / 2, 1 + 1e-12);
    at_an_edge += obs[i].cx - w / 2 < 1e-9 || obs[i].cx + w / 2 > 1 - 1e-9 || obs[i].cy - h / 2 < 1e-9 ||
                  obs[i].cy + h / 2 > 1 - 1e-9;
  }
  EXPECT_GT(occluded, 1000u);
  // About half the bursts are the vehicle leaving the frame.
  EXPECT_GT(at_an_edge, occluded / 4);
  EXPECT_LT(at_an_edge, 3 * occluded / 4);
}

TEST(FailureModels, TheFrameRateComesFromTheStamps) {
  EXPECT_NEAR(frames_per_second(stream(100)), 30.0, 1e-9);
  std::vector<sdk::Observation> no_stamps(10);
  EXPECT_EQ(frames_per_second(no_stamps), 30.0);
}

TEST(FailureModels, NamesRoundTrip) {
  for (const char* name : {"outlier_burst", "flip", "dropout", "occlusion"}) {
    const auto kind = parse_failure_kind(name);
    ASSERT_TRUE(kind) << name;
    EXPECT_EQ(failure_name(*kind), name);
  }
  EXPECT_FALSE(parse_failure_kind("gaussian"));
}

}  // namespace
}  // namespace confgate::evaluation
