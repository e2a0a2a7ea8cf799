// UAV side of a node: a detection source (+ optional predictor) published as
// rt/<ns>/detections at a fixed rate.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <string>

#include "confgate/core/loader.hpp"
#include "confgate/dds/endpoints.hpp"
#include "confgate/node/node_config.hpp"
#include "confgate/sdk/detection_source.hpp"
#include "confgate/sdk/heading_predictor.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"

namespace confgate::node {

class Camera {
 public:
  Camera(const CameraStage& s, runtime::PluginLoader& loader, dds::Participant& p);
  /// Until the source ends or fails, stop is set, or duration_s has passed
  /// (counted from the first frame, after the subscriber wait).
  void run(const std::atomic<bool>& stop, double duration_s);
  nlohmann::ordered_json report() const;

 private:
  void wait_for_subscribers(const std::atomic<bool>& stop);

  CameraStage stage_;
  dds::Writer<confgate_msgs::msg::Detection, confgate_msgs::msg::DetectionPubSubType> writer_;
  runtime::PluginPtr<sdk::DetectionSource> source_;
  runtime::PluginPtr<sdk::HeadingPredictor> predictor_;
  std::uint64_t sequence_ = 0, published_ = 0, no_box_ = 0, predictor_faults_ = 0;
  double waited_s_ = 0.0;
  std::string error_, last_predictor_error_;
};

}  // namespace confgate::node
