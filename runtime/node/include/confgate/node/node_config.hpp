// One confgate process, composed from a YAML file (`confgate node --config`):
// a camera, a gate and/or a consumer stage, e.g.
//
//   node:
//     name: uav1-gate
//     domain: 7
//     gate: {namespaces: [uav1], config: gate.yaml, stale_timeout_s: 0.5}
//
// Every key, with its type, range, unit and default, is in the table the
// reader walks (node_config.cpp), printed by `confgate node
// --config-reference` and in docs/configuration.md.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "confgate/core/escalation.hpp"
#include "confgate/core/parameter_input.hpp"
#include "confgate/dds/participant.hpp"
#include "confgate/node/vision_input.hpp"

namespace confgate::node {

struct PredictorSpec {
  std::string name;   // ann, onnx, pinhole, or a class
  std::string model;  // "default" = the embedded default model
  std::vector<std::string> params;
};

struct CameraStage {
  std::string ns = "uav1";
  double rate_hz = 30.0;
  std::string source = "confgate/SimulatedCamera";
  core::ParameterInputs source_params;
  std::optional<PredictorSpec> predictor;
  // Frames sent before discovery has matched a reader are heard by nobody;
  // a camera may wait for its first subscriber (then streams regardless).
  double wait_for_subscribers_s = 0.0;
  /// confgate: confgate_msgs/Detection on rt/NS/detections; vision_msgs:
  /// vision_msgs/Detection2DArray on rt/NS/detections_2d (what a ROS 2
  /// detector publishes: one Detection2D per box, in pixels, with class_id
  /// and the detector's score; no prediction).
  enum class Output { kConfgate, kVisionMsgs } output = Output::kConfgate;
  std::string class_id = "ugv";
};

struct GateStage {
  std::vector<std::string> namespaces{"uav1"};
  /// confgate: confgate_msgs/Detection on rt/NS/detections; vision_msgs:
  /// vision_msgs/Detection2DArray on rt/NS/detections_2d (see vision_input.hpp).
  enum class Input { kConfgate, kVisionMsgs } input = Input::kConfgate;
  VisionInput vision;
  std::filesystem::path config;                  // empty: default gate
  std::optional<std::uint32_t> debounce_frames;  // overrides the gate config's
  std::optional<PredictorSpec> predictor;
  double stale_timeout_s = 0.5;
  double status_period_s = 0.2;
  // A plugin call (predictor, proxies, policy) longer than this is a hang:
  // health ERROR and freeze HOLDs until it returns (noticed within a status period).
  double plugin_budget_ms = 100.0;
  // Detections stamped further ahead of this host's clock are rejected.
  double max_clock_skew_s = 0.5;
  // Detections captured longer ago than this are stale perception: rejected.
  double max_sample_age_s = 1.0;
  // A detection numbered further ahead of the stream's last one is forged or
  // corrupt (9 h at 30 Hz without a stale spell): rejected, the stream unmoved.
  std::uint64_t max_sequence_jump = 1'000'000;
  // thread: plugins run on a worker per namespace (a hang stalls only its
  // namespace); inline: on the DDS thread (no hand-over, so cheaper per
  // detection, but a hang also stalls the node's other namespaces); auto: inline for
  // one namespace and no camera stage in the node (nothing else to stall),
  // thread otherwise.
  std::string isolation = "auto";
  // isolation thread: worker threads for all namespaces (0 = one per core).
  std::size_t workers = 0;
  // shard {index, count}: this process gates the namespaces at positions
  // index, index + count, ... of the list; every shard reads the same list,
  // so `count` processes on one host or many split a fleet without overlap.
  std::size_t shard_index = 0, shard_count = 1;
  std::size_t fleet_namespaces = 0;  // the list before sharding
  // More namespaces than this: their input readers listen on a UDP port per
  // group of this many (dds::Participant::reserve_receive_port); 0 = all on
  // the participant's port.
  std::size_t namespaces_per_receive_port = 32;
  double prediction_limit_deg = 360.0;
  core::EscalationOptions escalation;
  bool exclusive_ownership = false;  // command_ownership: exclusive
  std::int32_t ownership_strength = 0;
};

struct ConsumerStage {
  std::string ns = "uav1";
  double deadline_s = 0.3;
  double max_yaw_rate_deg_s = 90.0;   // the simulated vehicle's yaw follows commands at most this fast
  std::filesystem::path command_log;  // CSV of every command received (written at the end); empty: none
  bool stop_when_safe = false;        // safe_behaviour: stop (else keep_heading)
  bool exclusive_ownership = false;   // command_ownership: exclusive
};

struct NodeConfig {
  std::string name = "confgate";
  dds::DdsSettings dds;
  double duration_s = 0.0;
  std::filesystem::path report;
  /// node.record: MCAP file (rosbag2 layout) of every message published and received; empty: none.
  std::filesystem::path record;
  std::string record_compression = "zstd";  // "", "zstd" or "lz4"
  /// node.ros_graph: publish ros_discovery_info so `ros2 node list` shows
  /// this node; the distribution sets rmw_dds_common's GID size.
  bool ros_graph = true;
  /// node.xcdr2_readers: Cyclone DDS readers beside Fast DDS's for writers
  /// that offer XCDR2 only (dds/xcdr2_reader.hpp). Off with DDS Security.
  bool xcdr2_readers = true;
  std::string ros_distro = "jazzy";
  std::optional<CameraStage> camera;
  std::optional<GateStage> gate;
  std::optional<ConsumerStage> consumer;
};

/// Throws core::InputError naming file, line and key.
NodeConfig read_node_config(const std::filesystem::path& file);

/// The node config's keys as a Markdown table (the configuration reference).
void write_node_config_reference(std::ostream& out);
/// Every key path the reader accepts (`node.gate.shard.index`, `<parameter>` for user-named keys).
std::vector<std::string> node_config_keys();

}  // namespace confgate::node
