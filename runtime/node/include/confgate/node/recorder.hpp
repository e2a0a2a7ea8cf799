// node.record: every message the node publishes and receives, written to an
// MCAP file as rosbag2 lays it out (profile ros2; one channel per ROS topic
// name with its ros2msg schema, cdr encoding and offered QoS in the channel
// metadata), so ros2 bag info / play and Foxglove read it. A topic the node
// both writes and reads is recorded once, from the writer.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "confgate/dds/sample_tap.hpp"
#include "confgate/io/mcap.hpp"

namespace confgate::node {

/// rosbag2's offered_qos_profiles YAML for one endpoint (rmw enum values,
/// as Humble and later read them). history_unknown: a peer's endpoint, whose
/// history discovery does not carry (rmw reports it UNKNOWN, depth 0).
std::string rosbag2_qos_yaml(const dds::EndpointQos& qos, int history_depth, bool history_unknown = false);
/// The recording of restart N of a node: run.mcap -> run.restart2.mcap.
std::filesystem::path restart_recording(const std::filesystem::path& record, int restart);

/// "rt/uav1/detections" -> "/uav1/detections".
std::string ros_topic_name(const std::string& dds_topic);

/// Records on a thread of its own: a DDS or worker thread only copies the
/// sample into a bounded queue (kMaxQueuedBytes); when the disk is slow or
/// full the queue fills and the recorder drops (and counts) its own
/// records, never delaying a command. A chunk closes at 1 MiB or after
/// kChunkSeconds, and each closed chunk is handed to the kernel at once: a
/// node killed with SIGKILL leaves every chunk closed before it, which
/// `confgate replay` and `bag info` read (a cut bag, as `mcap recover` does).
class Recorder : public dds::SampleTap {
 public:
  static constexpr std::size_t kMaxQueuedBytes = std::size_t{32} << 20;
  static constexpr double kChunkSeconds = 1.0;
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
  /// Waits (at most `limit_s`) until every queued sample is written.
  void drain(double limit_s) noexcept;
  /// Writes what is queued and finishes the file (summary, footer); later samples are dropped.
  void close();

  std::uint64_t recorded() const noexcept { return recorded_.load(); }
  /// Samples that could not be written (I/O error), counted, never thrown.
  std::uint64_t failed() const noexcept { return failed_.load(); }
  /// Samples dropped because the queue was full (the disk did not keep up).
  std::uint64_t dropped() const noexcept { return dropped_.load(); }
  const std::filesystem::path& file() const noexcept { return file_; }

 private:
  struct Topic {
    std::string dds_topic;      // "rt/uav1/detections"
    std::string type;           // "pkg/msg/Type"
    std::string schema;         // its ros2msg text, made once at declaration
    std::string offered_qos;    // our writer's, in rosbag2's YAML; empty when we only read it
    std::uint16_t channel = 0;  // 0 until its first sample (every endpoint is declared by then)
    bool from_writer = false;   // recorded from our writer; received copies are skipped
    std::uint32_t sequence = 0;
    io::mcap::StringMap metadata;  // describe()'s
  };
  struct Queued {
    Topic* topic;
    std::uint64_t time_ns;
    std::vector<std::uint8_t> payload;
  };
  void run() noexcept;
  void write_one(Queued& q);

  std::filesystem::path file_;
  PeerWriters peer_writers_;
  std::mutex mutex_;  // topics_ and the queue
  std::condition_variable wake_;
  std::deque<Queued> queue_;
  std::size_t queued_bytes_ = 0;
  bool closing_ = false, writing_ = false;
  std::unique_ptr<io::mcap::Writer> writer_;  // the writing thread's (and close()'s after it ended)
  std::map<std::string, std::uint16_t, std::less<>> schemas_;
  std::map<std::string, Topic, std::less<>> topics_;
  std::atomic<std::uint64_t> recorded_{0}, failed_{0}, dropped_{0};
  std::thread thread_;  // last: started when everything else exists
};

}  // namespace confgate::node
