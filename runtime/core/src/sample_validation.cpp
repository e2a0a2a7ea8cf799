#include "confgate/core/sample_validation.hpp"

#include <cmath>

#include "confgate/core/features.hpp"
#include "confgate/core/text.hpp"

namespace confgate::core {

Sample sample_of_observation(const sdk::Observation& o, std::int64_t stamp_ns) noexcept {
  Sample s;
  s.sequence = sequence_of_frame(o.frame);
  s.stamp = o.stamp;
  s.stamp_ns = stamp_ns;
  s.cx = o.cx;
  s.cy = o.cy;
  s.area = o.area;
  s.aspect_ratio = o.aspect_ratio;
  s.score = o.score;
  s.prediction = o.theta_hat;
  s.box_angle = o.box_angle;
  s.box_elongation = o.box_elongation;
  s.prediction_sigma = o.heading_sigma;
  return s;
}
sdk::Observation observation_of_sample(const Sample& s, double prediction, double sigma, FieldNaming naming) noexcept {
  sdk::Observation o;
  o.frame = naming == FieldNaming::kReplayCsv ? frame_of_sequence(s.sequence) : static_cast<std::int64_t>(s.sequence);
  o.cx = s.cx;
  o.cy = s.cy;
  o.area = s.area;
  o.aspect_ratio = s.aspect_ratio;
  o.theta_hat = prediction;
  o.stamp = s.stamp;
  o.score = s.score;
  o.box_angle = s.box_angle;
  o.box_elongation = s.box_elongation;
  o.heading_sigma = sigma;
  return o;
}

namespace {
constexpr SampleCheck reject(SampleRejection r, SampleField f) noexcept { return {r, f}; }
}  // namespace

SampleCheck check_sample_content(const Sample& s, const SampleLimits& limits, double receive_wall_time) noexcept {
  if (s.detections_in_frame > s.max_detections_in_frame)
    return reject(SampleRejection::kTooManyDetections, SampleField::kDetections);
  // Finite first: every comparison below is then meaningful.
  if (!std::isfinite(s.cx)) return reject(SampleRejection::kNonFinite, SampleField::kCx);
  if (!std::isfinite(s.cy)) return reject(SampleRejection::kNonFinite, SampleField::kCy);
  if (!std::isfinite(s.area)) return reject(SampleRejection::kNonFinite, SampleField::kArea);
  if (!std::isfinite(s.aspect_ratio)) return reject(SampleRejection::kNonFinite, SampleField::kAspectRatio);
  if (std::isinf(s.stamp)) return reject(SampleRejection::kNonFinite, SampleField::kStamp);
  if (std::isinf(s.score)) return reject(SampleRejection::kNonFinite, SampleField::kScore);
  if (std::isinf(s.prediction)) return reject(SampleRejection::kNonFinite, SampleField::kPrediction);
  if (std::isinf(s.box_angle)) return reject(SampleRejection::kNonFinite, SampleField::kBoxAngle);
  if (std::isinf(s.box_elongation)) return reject(SampleRejection::kNonFinite, SampleField::kBoxElongation);
  if (std::isinf(s.prediction_sigma) || s.prediction_sigma < 0.0)
    return reject(SampleRejection::kNonFinite, SampleField::kPrediction);
  if (std::isinf(s.ground_truth) || (limits.ground_truth_required && std::isnan(s.ground_truth)))
    return reject(SampleRejection::kNonFinite, SampleField::kGroundTruth);
  if (!(s.area > 0.0 && s.area <= 1.0)) return reject(SampleRejection::kArea, SampleField::kArea);
  if (!(s.aspect_ratio > 0.0)) return reject(SampleRejection::kAspectRatio, SampleField::kAspectRatio);
  if (!centre_plausible(s.cx, 0.5)) return reject(SampleRejection::kCentre, SampleField::kCx);
  if (!centre_plausible(0.5, s.cy)) return reject(SampleRejection::kCentre, SampleField::kCy);
  if (!std::isnan(s.score) && !(s.score >= 0.0 && s.score <= 1.0))
    return reject(SampleRejection::kScoreRange, SampleField::kScore);
  if (!std::isnan(s.box_angle) && !(s.box_angle >= -90.0 && s.box_angle <= 90.0))
    return reject(SampleRejection::kBoxAngleRange, SampleField::kBoxAngle);
  if (!std::isnan(s.box_elongation) && !(s.box_elongation >= 1.0))
    return reject(SampleRejection::kElongationRange, SampleField::kBoxElongation);
  if (!std::isnan(s.prediction) && !(std::fabs(s.prediction) <= limits.prediction_limit_deg))
    return reject(SampleRejection::kPredictionRange, SampleField::kPrediction);
  if (std::isfinite(receive_wall_time) && std::isfinite(s.stamp) &&
      s.stamp > receive_wall_time + limits.max_clock_skew_s)
    return reject(SampleRejection::kStampFuture, SampleField::kStamp);
  if (std::isfinite(receive_wall_time) && std::isfinite(s.stamp) && s.stamp < receive_wall_time - limits.max_age_s)
    return reject(SampleRejection::kStampTooOld, SampleField::kStamp);
  return {};
}

SampleCheck check_prediction(double prediction, const SampleLimits& limits) noexcept {
  if (!std::isfinite(prediction)) return reject(SampleRejection::kNonFinite, SampleField::kPrediction);
  if (!(std::fabs(prediction) <= limits.prediction_limit_deg))
    return reject(SampleRejection::kPredictionRange, SampleField::kPrediction);
  return {};
}

SampleCheck check_order(const Sample& s, const StreamOrder& order, std::uint64_t max_sequence_jump) noexcept {
  if (!order.seen) return {};
  if (s.sequence <= order.last_sequence) return reject(SampleRejection::kSequenceOrder, SampleField::kSequence);
  if (s.sequence - order.last_sequence > max_sequence_jump)
    return reject(SampleRejection::kSequenceJump, SampleField::kSequence);
  if (std::isfinite(s.stamp) && std::isfinite(order.last_stamp) && s.stamp < order.last_stamp)
    return reject(SampleRejection::kStampBackwards, SampleField::kStamp);
  return {};
}

const char* sample_rejection_key(SampleRejection r) noexcept {
  switch (r) {
    case SampleRejection::kNone:
      return "none";
    case SampleRejection::kNonFinite:
      return "non_finite";
    case SampleRejection::kArea:
      return "area_out_of_range";
    case SampleRejection::kAspectRatio:
      return "aspect_ratio_not_positive";
    case SampleRejection::kCentre:
      return "centre_far_outside";
    case SampleRejection::kPredictionRange:
      return "prediction_out_of_range";
    case SampleRejection::kScoreRange:
      return "score_out_of_range";
    case SampleRejection::kNoPrediction:
      return "no_prediction";
    case SampleRejection::kStampFuture:
      return "timestamp_from_future";
    case SampleRejection::kStampTooOld:
      return "timestamp_too_old";
    case SampleRejection::kSequenceOrder:
      return "sequence_repeated_or_back";
    case SampleRejection::kSequenceJump:
      return "sequence_jump";
    case SampleRejection::kStampBackwards:
      return "timestamp_backwards";
    case SampleRejection::kBoxAngleRange:
      return "box_angle_out_of_range";
    case SampleRejection::kElongationRange:
      return "box_elongation_below_1";
    case SampleRejection::kTooManyDetections:
      return "too_many_detections";
    case SampleRejection::kCount:
      break;
  }
  return "?";
}

const char* sample_field_name(SampleField f, FieldNaming naming) noexcept {
  const bool csv = naming == FieldNaming::kReplayCsv;
  switch (f) {
    case SampleField::kNone:
      return "";
    case SampleField::kSequence:
      return csv ? "frame" : "sequence_number";
    case SampleField::kStamp:
      return csv ? "stamp" : "header.stamp";
    case SampleField::kCx:
      return "cx";
    case SampleField::kCy:
      return "cy";
    case SampleField::kArea:
      return "area";
    case SampleField::kAspectRatio:
      return "aspect_ratio";
    case SampleField::kScore:
      return "score";
    case SampleField::kPrediction:
      return csv ? "theta_hat" : "prediction";
    case SampleField::kGroundTruth:
      return csv ? "theta_gt" : "ground_truth";
    case SampleField::kBoxAngle:
      return "box_angle";
    case SampleField::kBoxElongation:
      return "box_elongation";
    case SampleField::kDetections:
      return "detections";
    case SampleField::kCount:
      break;
  }
  return "?";
}

std::string describe_rejection(const SampleCheck& c, const Sample& s, const StreamOrder& order,
                               const SampleLimits& limits, FieldNaming naming) {
  const bool csv = naming == FieldNaming::kReplayCsv;
  const auto value = [&]() -> double {
    switch (c.field) {
      case SampleField::kStamp:
        return s.stamp;
      case SampleField::kCx:
        return s.cx;
      case SampleField::kCy:
        return s.cy;
      case SampleField::kArea:
        return s.area;
      case SampleField::kAspectRatio:
        return s.aspect_ratio;
      case SampleField::kScore:
        return s.score;
      case SampleField::kPrediction:
        return s.prediction;
      case SampleField::kGroundTruth:
        return s.ground_truth;
      case SampleField::kBoxAngle:
        return s.box_angle;
      case SampleField::kBoxElongation:
        return s.box_elongation;
      default:
        return 0.0;
    }
  };
  const double raw = value();
  const std::string v = format_double(raw);
  switch (c.reason) {
    case SampleRejection::kNone:
      return "";
    case SampleRejection::kNonFinite:
      // A CSV field such as 1e400 reads as inf: say so, since the file may not show inf.
      return v + " is not finite" +
             (csv && std::isinf(raw) ? std::string(" (inf itself, or a number beyond +-1.8e308)") : "");
    case SampleRejection::kArea:
      return v + " is outside (0, 1]: area is the box area divided by the image area";
    case SampleRejection::kAspectRatio:
      return v + " is not positive: aspect_ratio is box height / width";
    case SampleRejection::kCentre:
      return v + " is far outside the image (box centres lie in [-0.5, 1.5])";
    case SampleRejection::kPredictionRange:
      return v + " deg is beyond +-" + format_double(limits.prediction_limit_deg) +
             " deg: not a heading (a predictor fault upstream?)";
    case SampleRejection::kScoreRange:
      return v + " is outside [0, 1]";
    case SampleRejection::kNoPrediction:
      return csv ? "no prediction (name a --predictor)"
                 : "detection carries no prediction and the gate has no predictor";
    case SampleRejection::kStampFuture:
      return v + " is more than " + format_double(limits.max_clock_skew_s) +
             " s ahead of this host's clock (clocks out of sync?)";
    case SampleRejection::kStampTooOld:
      return v + " is more than " + format_double(limits.max_age_s) +
             " s behind this host's clock: stale perception (clocks out of sync, or a stamp left unset?)";
    case SampleRejection::kSequenceOrder:
      return csv ? std::to_string(frame_of_sequence(s.sequence)) + " does not increase (the previous one was " +
                       std::to_string(frame_of_sequence(order.last_sequence)) + ")"
                 : std::to_string(s.sequence) + " does not increase (the previous one was " +
                       std::to_string(order.last_sequence) + ")";
    case SampleRejection::kStampBackwards:
      return v + " is earlier than the stream's previous stamp " + format_double(order.last_stamp);
    case SampleRejection::kSequenceJump:
      return std::to_string(s.sequence) + " is more than " + std::to_string(limits.max_sequence_jump) +
             " ahead of the previous one (" + std::to_string(order.last_sequence) +
             "): implausible, a forged or corrupt number";
    case SampleRejection::kBoxAngleRange:
      return v + " deg is outside [-90, 90]: box_angle is the oriented box's long axis (NaN: no oriented box)";
    case SampleRejection::kTooManyDetections:
      return std::to_string(s.detections_in_frame) + " detections in one frame: more than max_detections (" +
             std::to_string(s.max_detections_in_frame) + "), a flood rather than a detector's frame";
    case SampleRejection::kElongationRange:
      return v + " is below 1: box_elongation is the oriented box's long side / short side (NaN: none)";
    case SampleRejection::kCount:
      break;
  }
  return "?";
}

}  // namespace confgate::core
