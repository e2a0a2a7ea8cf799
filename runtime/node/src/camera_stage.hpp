// UAV side of a node: a detection source (+ optional predictor) published as
// rt/<ns>/detections at a fixed rate, or as a ROS 2 detector would publish
// it (vision_msgs/Detection2DArray on rt/<ns>/detections_2d).
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <string>

#include "confgate/core/loader.hpp"
#include "confgate/core/stamp.hpp"
#include "confgate/dds/endpoints.hpp"
#include "confgate/node/node_config.hpp"
#include "confgate/sdk/detection_source.hpp"
#include "confgate/sdk/heading_predictor.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"
#include "vision_msgs/msg/Detection2DArrayPubSubTypes.h"

namespace confgate::node {

class Camera {
 public:
  Camera(const CameraStage& s, core::PluginLoader& loader, dds::Participant& p);
  /// Until the source ends or fails, stop is set, or duration_s has passed
  /// (counted from the first frame, after the subscriber wait).
  void run(const std::atomic<bool>& stop, double duration_s);
  nlohmann::ordered_json report() const;

 private:
  void wait_for_subscribers(const std::atomic<bool>& stop);
  bool publish_detection(const sdk::Detection& d);
  bool publish_vision(const sdk::Detection& d);
  eprosima::fastdds::dds::DataWriter& dds_writer();

  CameraStage stage_;
  dds::Participant& participant_;
  std::string topic_;
  std::unique_ptr<dds::Writer<confgate_msgs::msg::Detection, confgate_msgs::msg::DetectionPubSubType>> writer_;
  std::unique_ptr<dds::Writer<vision_msgs::msg::Detection2DArray, vision_msgs::msg::Detection2DArrayPubSubType>>
      vision_writer_;
  confgate_msgs::msg::Detection msg_;
  vision_msgs::msg::Detection2DArray vision_msg_;
  bool described_ = false;  // the recording knows the image size
  core::PluginPtr<sdk::DetectionSource> source_;
  core::PluginPtr<sdk::HeadingPredictor> predictor_;
  std::int64_t previous_stamp_ns_ = core::kNoStamp;  // the last published detection's, for the predictor's dt
  std::uint64_t sequence_ = 0, published_ = 0, no_box_ = 0, predictor_faults_ = 0, empty_frames_ = 0;
  double waited_s_ = 0.0;
  std::string error_, last_predictor_error_;
};

}  // namespace confgate::node
