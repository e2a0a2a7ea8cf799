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

Camera::Camera(const CameraStage& s, runtime::PluginLoader& loader, dds::Participant& p)
    : stage_(s), writer_(p, dds::ros_topic(s.ns, "detections"), dds::QosKind::kSensor, timing(s)) {
  try {
    source_ = loader.create<sdk::DetectionSource>(s.source, s.source_params);
  } catch (const runtime::PluginError& e) {
    throw std::runtime_error("camera source " + s.source + ": " + e.what());
  }
  if (s.predictor) predictor_ = make_predictor(loader, *s.predictor);
}

void Camera::wait_for_subscribers(const std::atomic<bool>& stop) {
  const auto begin = Clock::now();
  eprosima::fastdds::dds::PublicationMatchedStatus matched;
  while (!stop && since(begin) < stage_.wait_for_subscribers_s) {
    writer_.get().get_publication_matched_status(matched);
    if (matched.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  waited_s_ = since(begin);
}

void Camera::run(const std::atomic<bool>& stop, double duration_s) {
  if (stage_.wait_for_subscribers_s > 0) wait_for_subscribers(stop);
  const auto period = std::chrono::duration<double>(1.0 / stage_.rate_hz);
  auto next = Clock::now();
  const auto start = Clock::now();
  Detection msg;
  msg.stream_id(stage_.ns);
  while (!stop && (duration_s <= 0 || since(start) < duration_s)) {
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
    if (runtime::has_box(d)) {
      const sdk::BoxFeatures f = runtime::features_of(d);
      set_stamp_ns(msg.header().stamp(), wall_now_ns());
      msg.header().frame_id(stage_.ns + "/camera");
      msg.sequence_number(++sequence_);
      msg.cx(f.cx);
      msg.cy(f.cy);
      msg.area(f.area);
      msg.aspect_ratio(f.aspect_ratio);
      msg.score(d.score);
      msg.image_width(static_cast<std::uint32_t>(d.image_width));
      msg.image_height(static_cast<std::uint32_t>(d.image_height));
      // A failing predictor sends NaN: the gate then predicts itself or holds.
      double prediction = predictor_ ? guarded_predict(*predictor_, f, &last_predictor_error_) : kNaN;
      if (predictor_ && !std::isfinite(prediction)) ++predictor_faults_;
      msg.prediction(prediction);
      msg.has_prediction(std::isfinite(prediction));  // a failed UAV prediction: the gate may predict itself
      msg.ground_truth(d.theta_gt);
      if (writer_.write(msg)) ++published_;
    } else {
      ++no_box_;
    }
    next += std::chrono::duration_cast<Clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
}

nlohmann::ordered_json Camera::report() const {
  return {{"namespace", stage_.ns},
          {"published", published_},
          {"no_box", no_box_},
          {"predictor_faults", predictor_faults_},
          {"last_predictor_error", last_predictor_error_},
          {"waited_for_subscribers_s", waited_s_},
          {"error", error_}};
}

}  // namespace confgate::node
