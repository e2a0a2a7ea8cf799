// Failures of real perception, injected into a stream's observations in
// bursts (`experiment.perturbations`): the ones a gate exists for and a
// low-pass filter smears into the command.
//   outlier_burst  the detector locks onto a distractor: the box jumps to a
//                  random place, its area and aspect ratio rescaled
//                  (log-uniform in [1/4, 4] and [1/2, 2]), for the burst;
//   flip           the prediction is off by 180 deg (an almost square box
//                  read front to back);
//   dropout        no detection at all (no prediction: the gate holds, the
//                  predictor never sees the frame);
//   occlusion      the box is cut on one side by an occluder, or by the
//                  image edge as the vehicle leaves the frame (a fraction
//                  uniform in [0.3, 0.8] of it hidden), the centre moving
//                  with what stays visible.
// A level is bursts per second; a burst's length is geometric with mean
// mean_frames. Each stream's bursts come from the trial's seed alone.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "confgate/sdk/observation.hpp"

namespace confgate::evaluation {

enum class FailureKind : std::uint8_t { kOutlierBurst, kFlip, kDropout, kOcclusion };
inline constexpr int kFailureKinds = 4;

struct FailureModel {
  FailureKind kind = FailureKind::kOutlierBurst;
  std::vector<double> levels;  // bursts per second
  double mean_frames = 5;      // mean burst length
  std::string where;           // file:line or "built-in default"
};

/// "outlier_burst", "flip", "dropout", "occlusion".
std::string_view failure_name(FailureKind kind) noexcept;
std::optional<FailureKind> parse_failure_kind(std::string_view name) noexcept;

/// The defaults, one per kind, at levels from rare to frequent.
std::vector<FailureModel> default_failure_models();

/// What a burst did to one frame.
enum class FrameFault : std::uint8_t { kNone, kOutlier, kFlip, kDropped, kOccluded };

/// One stream's bursts, frame by frame (the closed loop draws them as the
/// frames come). Every frame advances it, with or without a box, so every
/// composition of a trial sees the same bursts.
class BurstProcess {
 public:
  BurstProcess(const FailureModel& model, double level, double frames_per_second, std::uint64_t seed);
  /// The next frame: whether it falls in a burst; an outlier's or an
  /// occlusion's box is changed in place.
  FrameFault next(sdk::Observation& o) noexcept;
  /// The next frame, which has no box.
  FrameFault next_without_box() noexcept;

 private:
  struct Burst {
    double cx = 0, cy = 0, area_scale = 1, aspect_scale = 1;  // outlier
    int side = 0;                                             // occlusion: 0 left, 1 right, 2 top, 3 bottom
    bool edge = false;                                        // occlusion by the image edge
    double hidden = 0;                                        // occluded fraction
  };
  bool step() noexcept;  // true while in a burst
  std::uint64_t draw() noexcept;
  double uniform() noexcept;
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }

  FailureKind kind_;
  double start_ = 0, stop_ = 1;
  std::uint64_t state_;
  int left_ = 0;
  Burst burst_;
};

/// Marks the frames of one stream that fall in a burst and changes the box
/// of outlier and occlusion frames in place, before the predictor runs.
/// frames_per_second converts the rate; marks gets one entry per frame.
void inject_before_prediction(const FailureModel& model, double level, double frames_per_second, std::uint64_t seed,
                              std::span<sdk::Observation> obs, std::vector<FrameFault>& marks);

/// After the predictor ran: a flipped frame's prediction turns by 180 deg,
/// a dropped frame has none (NaN).
void inject_after_prediction(std::span<sdk::Observation> obs, std::span<const FrameFault> marks) noexcept;

/// The frame rate of a stream from its stamps (the median step), else 30.
double frames_per_second(std::span<const sdk::Observation> obs);

}  // namespace confgate::evaluation
