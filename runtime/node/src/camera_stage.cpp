#include "camera_stage.hpp"

#include <algorithm>
#include <exception>
#include <sstream>
#include <thread>

#include "confgate/core/features.hpp"
#include "stage_support.hpp"

namespace confgate::node {
using namespace detail;
using confgate_msgs::msg::Detection;

namespace {
// Offers 0.5 s (readers request >= 0.5 s); slower cameras offer 5 frame periods.
dds::QosTiming timing(const CameraStage& s) { return {std::max(0.5, 5.0 / s.rate_hz), 1.0}; }
}  // namespace

Camera::Camera(const CameraStage& s, core::PluginLoader& loader, dds::Participant& p) : stage_(s), participant_(p) {
  if (s.output == CameraStage::Output::kVisionMsgs) {
    topic_ = dds::ros_topic(s.ns, "detections_2d");
    vision_writer_ =
        std::make_unique<dds::Writer<vision_msgs::msg::Detection2DArray, vision_msgs::msg::Detection2DArrayPubSubType>>(
            p, topic_, dds::QosKind::kSensor, timing(s));
    vision_msg_.detections().resize(1);
    auto& box = vision_msg_.detections()[0];
    box.results().resize(1);
    box.results()[0].hypothesis().class_id(s.class_id);
    box.results()[0].pose().pose().orientation().w(1.0);  // a valid (identity) quaternion
  } else {
    topic_ = dds::ros_topic(s.ns, "detections");
    writer_ = std::make_unique<dds::Writer<Detection, confgate_msgs::msg::DetectionPubSubType>>(
        p, topic_, dds::QosKind::kSensor, timing(s));
    msg_.stream_id(stage_.ns);
  }
  try {
    source_ = loader.create<sdk::DetectionSource>(s.source, s.source_params);
  } catch (const core::PluginError& e) {
    throw std::runtime_error("camera source " + s.source + ": " + e.what());
  }
  if (s.predictor) predictor_ = make_predictor(loader, *s.predictor);  // node_config: never with vision_msgs
}

eprosima::fastdds::dds::DataWriter& Camera::dds_writer() { return writer_ ? writer_->get() : vision_writer_->get(); }

void Camera::wait_for_subscribers(const std::atomic<bool>& stop) {
  const auto begin = Clock::now();
  eprosima::fastdds::dds::PublicationMatchedStatus matched;
  while (!stop && since(begin) < stage_.wait_for_subscribers_s) {
    dds_writer().get_publication_matched_status(matched);
    if (matched.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  waited_s_ = since(begin);
}

bool Camera::publish_detection(const sdk::Detection& d) {
  const sdk::BoxFeatures f = core::features_of(d);
  set_stamp_ns(msg_.header().stamp(), wall_now_ns());
  msg_.header().frame_id(stage_.ns + "/camera");
  msg_.sequence_number(++sequence_);
  msg_.cx(f.cx);
  msg_.cy(f.cy);
  msg_.area(f.area);
  msg_.aspect_ratio(f.aspect_ratio);
  msg_.score(d.score);
  msg_.image_width(static_cast<std::uint32_t>(d.image_width));
  msg_.image_height(static_cast<std::uint32_t>(d.image_height));
  const bool oriented = std::isfinite(d.box_angle) && std::isfinite(d.box_elongation);
  msg_.has_oriented_box(oriented);
  msg_.box_angle(oriented ? d.box_angle : 0.0);
  msg_.box_elongation(oriented ? d.box_elongation : 0.0);
  // A failing predictor sends NaN: the gate then predicts itself or holds.
  double prediction = kNaN;
  if (predictor_) {
    sdk::PredictionContext context = core::context_of(d);
    context.stamp_ns = core::stamp_from_ros(msg_.header().stamp().sec(), msg_.header().stamp().nanosec());
    context.dt =
        previous_stamp_ns_ == core::kNoStamp ? kNaN : static_cast<double>(context.stamp_ns - previous_stamp_ns_) * 1e-9;
    previous_stamp_ns_ = context.stamp_ns;
    context.frame = static_cast<std::int64_t>(sequence_);
    last_predictor_error_.clear();
    prediction = guarded_predict(*predictor_, context, &last_predictor_error_).heading;
    // A fault is counted; "cannot know" (NaN without a fault) is the predictor's answer.
    if (!last_predictor_error_.empty() || std::isinf(prediction)) ++predictor_faults_;
  }
  msg_.prediction(prediction);
  msg_.has_prediction(std::isfinite(prediction));  // a failed UAV prediction: the gate may predict itself
  msg_.ground_truth(d.theta_gt);
  return writer_->write(msg_);
}

// One Detection2D in pixels, or none when the source saw no box (a ROS 2
// detector publishes empty arrays too: the gate holds NO_DETECTION).
bool Camera::publish_vision(const sdk::Detection& d) {
  if (!described_ && d.image_width > 0 && d.image_height > 0) {
    // What `confgate replay` needs to normalise the boxes, in the recording.
    if (dds::SampleTap* tap = participant_.tap()) {
      tap->describe(topic_, "confgate.image_width", std::to_string(d.image_width));
      tap->describe(topic_, "confgate.image_height", std::to_string(d.image_height));
      tap->describe(topic_, "confgate.class_id", stage_.class_id);
    }
    described_ = true;
  }
  set_stamp_ns(vision_msg_.header().stamp(), wall_now_ns());
  vision_msg_.header().frame_id(stage_.ns + "/camera");
  const bool box = core::has_box(d);
  vision_msg_.detections().resize(box ? 1 : 0);
  if (box) {
    auto& det = vision_msg_.detections()[0];
    det.header() = vision_msg_.header();
    det.id(stage_.class_id + "_1");
    auto& bbox = det.bbox();
    bbox.center().position().x(0.5 * (d.x1 + d.x2));
    bbox.center().position().y(0.5 * (d.y1 + d.y2));
    const core::OrientedSides sides = core::oriented_sides_of(d);
    bbox.center().theta(sides.theta_rad);  // 0: axis-aligned
    bbox.size_x(sides.size_x);
    bbox.size_y(sides.size_y);
    if (det.results().size() != 1) {
      det.results().resize(1);
      det.results()[0].hypothesis().class_id(stage_.class_id);
      det.results()[0].pose().pose().orientation().w(1.0);
    }
    det.results()[0].hypothesis().score(std::isfinite(d.score) ? d.score : 1.0);
  } else {
    ++empty_frames_;
  }
  return vision_writer_->write(vision_msg_);
}

void Camera::run(const std::atomic<bool>& stop, double duration_s) {
  if (stage_.wait_for_subscribers_s > 0) wait_for_subscribers(stop);
  const auto period = std::chrono::duration<double>(1.0 / stage_.rate_hz);
  auto next = Clock::now();
  const auto start = Clock::now();
  auto next_xcdr2_check = start;
  while (!stop && (duration_s <= 0 || since(start) < duration_s)) {
    // Readers that take XCDR2 only get a copy in XCDR2, once seen (twice a second).
    if (Clock::now() >= next_xcdr2_check) {
      if (writer_) writer_->serve_xcdr2_readers();
      if (vision_writer_) vision_writer_->serve_xcdr2_readers();
      next_xcdr2_check = Clock::now() + std::chrono::milliseconds(500);
    }
    sdk::Detection d;
    sdk::SourceStatus status;
    try {
      status = source_->next(d);
    } catch (const std::exception& e) {
      error_ = std::string("source threw: ") + e.what();
      break;
    } catch (...) {
      error_ = "source threw a non-standard exception";
      break;
    }
    if (status == sdk::SourceStatus::kEnd) break;
    if (status == sdk::SourceStatus::kError) {
      error_ = source_->error_message();
      break;
    }
    if (vision_writer_) {
      if (publish_vision(d)) ++published_;
    } else if (core::has_box(d)) {
      if (publish_detection(d)) ++published_;
    } else {
      ++no_box_;
    }
    next += std::chrono::duration_cast<Clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
}

nlohmann::ordered_json Camera::report() const {
  return {{"namespace", stage_.ns},
          {"output", writer_ ? "confgate" : "vision_msgs"},
          {"topic", topic_},
          {"published", published_},
          {"no_box", no_box_},
          {"empty_frames", empty_frames_},  // vision_msgs: arrays published without a box
          {"xcdr2_copies", writer_ ? writer_->xcdr2_written() : vision_writer_->xcdr2_written()},
          {"predictor_faults", predictor_faults_},
          {"last_predictor_error", last_predictor_error_},
          {"waited_for_subscribers_s", waited_s_},
          {"error", error_}};
}

}  // namespace confgate::node
