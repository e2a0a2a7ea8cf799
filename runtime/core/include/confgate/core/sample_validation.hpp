// What makes a detection sample acceptable to the gate, checked the same way
// for replayed CSV rows and for DDS detections. The checks never allocate;
// describe_rejection() (cold) turns a failed check into a message.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "confgate/core/stamp.hpp"
#include "confgate/sdk/observation.hpp"

namespace confgate::core {

/// One detection as the gate sees it, before any prediction is made.
struct Sample {
  std::uint64_t sequence = 0;                               // +1 per frame of a stream
  double stamp = std::numeric_limits<double>::quiet_NaN();  // capture time [s] for arithmetic; NaN if unknown
  std::int64_t stamp_ns = kNoStamp;  // the same capture time as the input gave it, echoed exactly (stamp.hpp)
  double cx = 0.0, cy = 0.0;         // box centre / image size
  double area = 0.0;                 // box area / image area
  double aspect_ratio = 0.0;         // box height / width
  double score = std::numeric_limits<double>::quiet_NaN();         // detector confidence in [0, 1]; NaN if unknown
  double prediction = std::numeric_limits<double>::quiet_NaN();    // heading [deg]; NaN: the gate predicts
  double ground_truth = std::numeric_limits<double>::quiet_NaN();  // [deg]; NaN if unknown
  /// The oriented box (sdk::Observation::box_angle, box_elongation); NaN
  /// for an axis-aligned detector.
  double box_angle = std::numeric_limits<double>::quiet_NaN();
  double box_elongation = std::numeric_limits<double>::quiet_NaN();
  /// With a prediction made before the gate (replay's batch): its sigma
  /// [deg, NaN: none], and whether the predictor said it cannot know the
  /// heading (prediction NaN; the frame HOLDs with NO_HEADING).
  double prediction_sigma = std::numeric_limits<double>::quiet_NaN();
  bool heading_unknown = false;
  /// A vision_msgs frame with more detections than its input allows: the
  /// count and the limit (0: not such a frame).
  std::size_t detections_in_frame = 0, max_detections_in_frame = 0;
};

/// Replay frames are signed; sequences unsigned. This map keeps the order
/// (INT64_MIN -> 0), so one order check serves both.
constexpr std::uint64_t sequence_of_frame(std::int64_t frame) noexcept {
  return static_cast<std::uint64_t>(frame) ^ (std::uint64_t{1} << 63);
}
constexpr std::int64_t frame_of_sequence(std::uint64_t sequence) noexcept {
  return static_cast<std::int64_t>(sequence ^ (std::uint64_t{1} << 63));
}

/// An observation as the gate's sample: its frame as the sequence, the
/// box, the oriented box, the score and any prediction with its sigma.
/// heading_unknown and ground_truth stay for the caller to set.
Sample sample_of_observation(const sdk::Observation& o, std::int64_t stamp_ns = kNoStamp) noexcept;

/// Why a sample was rejected.
enum class SampleRejection : std::uint8_t {
  kNone,
  kNonFinite,          // NaN/Inf in a field that must be finite
  kArea,               // area outside (0, 1]
  kAspectRatio,        // aspect_ratio <= 0 (zero or negative box size)
  kCentre,             // cx or cy outside [-0.5, 1.5]: far outside the image
  kPredictionRange,    // |prediction| above SampleLimits::prediction_limit_deg
  kScoreRange,         // score outside [0, 1]
  kNoPrediction,       // no prediction and no predictor to make one
  kStampFuture,        // stamp further ahead of the receive time than max_clock_skew_s
  kStampTooOld,        // stamp further behind the receive time than max_age_s: stale perception
  kSequenceOrder,      // sequence number repeated or going back within the stream
  kStampBackwards,     // stamp going back within the stream
  kSequenceJump,       // sequence number further ahead than SampleLimits::max_sequence_jump: forged or corrupt
  kBoxAngleRange,      // box_angle outside [-90, 90]
  kElongationRange,    // box_elongation below 1
  kTooManyDetections,  // a Detection2DArray with more detections than vision_msgs.max_detections
  kCount
};

enum class SampleField : std::uint8_t {
  kNone,
  kSequence,
  kStamp,
  kCx,
  kCy,
  kArea,
  kAspectRatio,
  kScore,
  kPrediction,
  kGroundTruth,
  kBoxAngle,
  kBoxElongation,
  kDetections,
  kCount
};

/// Field names as the user wrote them: replay CSV columns or Detection message fields.
enum class FieldNaming : std::uint8_t { kReplayCsv, kDetectionMessage };

/// A sample as the engine judges it (sample_of_observation's inverse),
/// with the prediction and sigma decided on: its frame is the replay
/// frame (kReplayCsv) or the sequence number (kDetectionMessage).
sdk::Observation observation_of_sample(const Sample& s, double prediction, double sigma, FieldNaming naming) noexcept;

struct SampleLimits {
  double prediction_limit_deg = 360.0;  // |prediction| above this is garbage, not an angle to wrap
  double max_clock_skew_s = 0.5;        // stamps further ahead of the receive clock are rejected
  /// Samples captured longer ago than this (by the receive clock) are stale
  /// perception, however they got here (a replayed bag, a stamp left at 0).
  double max_age_s = std::numeric_limits<double>::infinity();
  bool ground_truth_required = false;  // reject a non-finite ground truth (a replay file with theta_gt)
  /// A sequence number further ahead of the stream's last one than this is
  /// implausible (a forged 2^64-1, a corrupt field): rejected, and the
  /// stream's order and counters stay where they were. A source that
  /// restarts with other numbers is taken after a stale spell, as before.
  /// No limit by default (replay frames are the user's numbers); nodes set
  /// node.gate.max_sequence_jump.
  std::uint64_t max_sequence_jump = std::numeric_limits<std::uint64_t>::max();
};

struct SampleCheck {
  SampleRejection reason = SampleRejection::kNone;
  SampleField field = SampleField::kNone;
  constexpr bool ok() const noexcept { return reason == SampleRejection::kNone; }
};

/// The order of one stream's accepted samples so far.
struct StreamOrder {
  bool seen = false;
  std::uint64_t last_sequence = 0;
  double last_stamp = std::numeric_limits<double>::quiet_NaN();
  std::int64_t last_stamp_ns = kNoStamp;  // the last accepted sample's, as it came (kNoStamp: it had none)
  void advance(const Sample& s) noexcept {
    seen = true;
    last_sequence = s.sequence;
    if (s.stamp == s.stamp) last_stamp = s.stamp;
    last_stamp_ns = s.stamp_ns;
  }
};

/// The sample's own fields. receive_wall_time NaN: no future-stamp check
/// (replay). A NaN prediction passes here (the gate may predict it);
/// check_prediction() judges it once it exists.
SampleCheck check_sample_content(const Sample& sample, const SampleLimits& limits, double receive_wall_time) noexcept;
/// A prediction to be gated: finite and within the limit.
SampleCheck check_prediction(double prediction, const SampleLimits& limits) noexcept;
/// Sequence and stamp against the stream's last accepted sample.
SampleCheck check_order(const Sample& sample, const StreamOrder& order,
                        std::uint64_t max_sequence_jump = std::numeric_limits<std::uint64_t>::max()) noexcept;

/// Stable key for reports and CSV ("area_out_of_range", ...).
const char* sample_rejection_key(SampleRejection reason) noexcept;
const char* sample_field_name(SampleField field, FieldNaming naming) noexcept;

/// "1.5 is outside (0, 1] ..." for messages (the caller names the field);
/// values in full precision, never the raw text of a field. Allocates (cold path).
std::string describe_rejection(const SampleCheck& check, const Sample& sample, const StreamOrder& order,
                               const SampleLimits& limits, FieldNaming naming);

}  // namespace confgate::core
