#include "confgate/node/recorder.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "confgate/dds/endpoints.hpp"
#include "confgate/ros/message_definition.hpp"

namespace confgate::node {
namespace {

void duration_yaml(std::ostringstream& o, const char* key, double seconds) {
  // rmw's infinite duration, as rosbag2 writes it.
  std::int64_t sec = 2147483647;
  std::int64_t nsec = 4294967295;
  if (std::isfinite(seconds)) {
    sec = static_cast<std::int64_t>(std::floor(seconds));
    nsec = static_cast<std::int64_t>(std::llround((seconds - std::floor(seconds)) * 1e9));
  }
  o << "  " << key << ":\n    sec: " << sec << "\n    nsec: " << nsec << "\n";
}

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

}  // namespace

std::string rosbag2_qos_yaml(const dds::EndpointQos& qos, int history_depth, bool history_unknown) {
  std::ostringstream o;
  o << "- history: " << (history_unknown ? 3 : 1) << "\n";  // 1 keep last, 3 unknown (a peer's)
  o << "  depth: " << history_depth << "\n";
  o << "  reliability: " << (qos.reliable ? 1 : 2) << "\n";       // 1 reliable, 2 best effort
  o << "  durability: " << (qos.durability > 0 ? 1 : 2) << "\n";  // 1 transient local, 2 volatile
  duration_yaml(o, "deadline", qos.deadline_s);
  duration_yaml(o, "lifespan", std::numeric_limits<double>::infinity());
  o << "  liveliness: " << (qos.liveliness == 0 ? 1 : 3) << "\n";  // 1 automatic, 3 manual by topic
  duration_yaml(o, "liveliness_lease_duration", qos.lease_s);
  o << "  avoid_ros_namespace_conventions: false";
  return o.str();
}

std::string ros_topic_name(const std::string& dds_topic) {
  if (dds_topic.rfind("rt/", 0) == 0) return dds_topic.substr(2);
  return dds_topic;  // not a ROS topic (e.g. ros_discovery_info): as it is
}

Recorder::Recorder(const std::filesystem::path& file, const std::string& compression) : file_(file) {
  io::mcap::WriterOptions o;
  o.profile = "ros2";
  o.library = "confgate";
  o.compression = compression;
  writer_ = std::make_unique<io::mcap::Writer>(file, o);
}

Recorder::~Recorder() {
  try {
    close();
  } catch (...) {
  }
}

void Recorder::declare(const std::string& topic, const std::string& dds_type, bool is_writer,
                       const dds::EndpointQos& qos, int history_depth) {
  std::lock_guard lock(mutex_);
  if (!writer_) return;
  Topic& t = topics_[topic];
  t.type = dds::message_name_of_dds_type(dds_type);
  t.schema = ros::MessageRegistry::builtin().ros2msg_schema(t.type);  // an unknown type fails here, at configuration
  // Written and read here: the writer's copy (and QoS) is the one on the wire.
  if (is_writer) {
    t.from_writer = true;
    t.offered_qos = rosbag2_qos_yaml(qos, history_depth);
  }
}

void Recorder::sample(const std::string& topic, bool is_writer, const std::uint8_t* payload,
                      std::size_t size) noexcept {
  try {
    std::lock_guard lock(mutex_);
    if (!writer_) return;
    const auto it = topics_.find(topic);
    if (it == topics_.end() || (it->second.from_writer && !is_writer)) return;
    Topic& t = it->second;
    if (t.channel == 0) {
      auto schema = schemas_.find(t.type);
      if (schema == schemas_.end()) {
        const io::mcap::Bytes text(t.schema.begin(), t.schema.end());
        schema = schemas_.emplace(t.type, writer_->add_schema(t.type, "ros2msg", text)).first;
      }
      if (t.offered_qos.empty() && peer_writers_) {
        // Read only: the offers of the writers that matched, as rosbag2 lists
        // a subscription's publishers (their history is not in discovery data).
        for (const dds::EndpointQos& q : peer_writers_(topic)) {
          if (!t.offered_qos.empty()) t.offered_qos += "\n";
          t.offered_qos += rosbag2_qos_yaml(q, 0, true);
        }
      }
      io::mcap::StringMap metadata = t.metadata;
      metadata["offered_qos_profiles"] = t.offered_qos;
      t.channel = writer_->add_channel(schema->second, ros_topic_name(topic), "cdr", metadata);
    }
    const std::uint64_t now = now_ns();
    writer_->write(t.channel, t.sequence++, now, now, payload, size);
    ++recorded_;
  } catch (...) {
    ++failed_;
  }
}

void Recorder::describe(const std::string& topic, const std::string& key, const std::string& value) noexcept {
  try {
    std::lock_guard lock(mutex_);
    const auto it = topics_.find(topic);
    if (it != topics_.end() && it->second.channel == 0) it->second.metadata[key] = value;
  } catch (...) {
  }
}

void Recorder::close() {
  std::lock_guard lock(mutex_);
  if (!writer_) return;
  auto w = std::move(writer_);
  w->close();
}

}  // namespace confgate::node
