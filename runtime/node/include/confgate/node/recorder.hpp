// node.record: every message the node publishes and receives, written to an
// MCAP file as rosbag2 lays it out (profile ros2; one channel per ROS topic
// name with its ros2msg schema, cdr encoding and offered QoS in the channel
// metadata), so ros2 bag info / play and Foxglove read it. A topic the node
// both writes and reads is recorded once, from the writer.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "confgate/dds/sample_tap.hpp"
#include "confgate/io/mcap.hpp"

namespace confgate::node {

/// rosbag2's offered_qos_profiles YAML for one endpoint (rmw enum values,
/// as Humble and later read them). history_unknown: a peer's endpoint, whose
/// history discovery does not carry (rmw reports it UNKNOWN, depth 0).
std::string rosbag2_qos_yaml(const dds::EndpointQos& qos, int history_depth, bool history_unknown = false);
/// "rt/uav1/detections" -> "/uav1/detections".
std::string ros_topic_name(const std::string& dds_topic);

class Recorder : public dds::SampleTap {
 public:
  /// Throws std::runtime_error when the file cannot be written.
  Recorder(const std::filesystem::path& file, const std::string& compression);
  ~Recorder() override;

  void declare(const std::string& topic, const std::string& dds_type, bool is_writer, const dds::EndpointQos& qos,
               int history_depth) override;
  void sample(const std::string& topic, bool is_writer, const std::uint8_t* payload,
              std::size_t size) noexcept override;
  /// Channel metadata of `topic` beside offered_qos_profiles (before its first sample).
  void describe(const std::string& topic, const std::string& key, const std::string& value) noexcept override;
  /// The QoS the peers' writers offer on a topic (discovery data): a topic the
  /// node only reads is recorded with them, as rosbag2 records a subscription.
  using PeerWriters = std::function<std::vector<dds::EndpointQos>(const std::string& topic)>;
  void set_peer_writers(PeerWriters lookup) { peer_writers_ = std::move(lookup); }
  /// Finishes the file (summary, footer); later samples are dropped.
  void close();

  std::uint64_t recorded() const noexcept { return recorded_.load(); }
  /// Samples that could not be written (I/O error), counted, never thrown.
  std::uint64_t failed() const noexcept { return failed_.load(); }
  const std::filesystem::path& file() const noexcept { return file_; }

 private:
  struct Topic {
    std::string type;           // "pkg/msg/Type"
    std::string schema;         // its ros2msg text, made once at declaration
    std::string offered_qos;    // our writer's, in rosbag2's YAML; empty when we only read it
    std::uint16_t channel = 0;  // 0 until its first sample (every endpoint is declared by then)
    bool from_writer = false;   // recorded from our writer; received copies are skipped
    std::uint32_t sequence = 0;
    io::mcap::StringMap metadata;  // describe()'s
  };
  PeerWriters peer_writers_;
  std::filesystem::path file_;
  std::mutex mutex_;
  std::unique_ptr<io::mcap::Writer> writer_;
  std::map<std::string, std::uint16_t, std::less<>> schemas_;
  std::map<std::string, Topic, std::less<>> topics_;
  std::atomic<std::uint64_t> recorded_{0}, failed_{0};
};

}  // namespace confgate::node
