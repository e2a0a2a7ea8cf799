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

std::filesystem::path restart_recording(const std::filesystem::path& record, int restart) {
  std::filesystem::path out = record;
  out.replace_filename(record.stem().string() + ".restart" + std::to_string(restart) + record.extension().string());
  return out;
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
  thread_ = std::thread([this] { run(); });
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
  if (closing_) return;
  Topic& t = topics_[topic];
  t.dds_topic = topic;
  t.type = dds::message_name_of_dds_type(dds_type);
  t.schema = ros::MessageRegistry::builtin().ros2msg_schema(t.type);  // an unknown type fails here, at configuration
  // Written and read here: the writer's copy (and QoS) is the one on the wire.
  if (is_writer) {
    t.from_writer = true;
    t.offered_qos = rosbag2_qos_yaml(qos, history_depth);
  }
}

// DDS and worker threads: a copy into the queue, or a counted drop. Never waits on the disk.
void Recorder::sample(const std::string& topic, bool is_writer, const std::uint8_t* payload,
                      std::size_t size) noexcept {
  try {
    const std::uint64_t now = now_ns();
    std::unique_lock lock(mutex_);
    if (closing_) return;
    const auto it = topics_.find(topic);
    if (it == topics_.end() || (it->second.from_writer && !is_writer)) return;
    if (queued_bytes_ + size > kMaxQueuedBytes) {
      ++dropped_;
      return;
    }
    queue_.push_back({&it->second, now, std::vector<std::uint8_t>(payload, payload + size)});
    queued_bytes_ += size;
    lock.unlock();
    wake_.notify_one();
  } catch (...) {
    ++dropped_;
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

// The writing thread: channels on first use, messages, a chunk closed per second.
void Recorder::write_one(Queued& q) {
  Topic& t = *q.topic;
  if (t.channel == 0) {
    auto schema = schemas_.find(t.type);
    if (schema == schemas_.end()) {
      const io::mcap::Bytes text(t.schema.begin(), t.schema.end());
      schema = schemas_.emplace(t.type, writer_->add_schema(t.type, "ros2msg", text)).first;
    }
    std::string offered_qos;
    io::mcap::StringMap metadata;
    {
      std::lock_guard lock(mutex_);
      offered_qos = t.offered_qos;
      metadata = t.metadata;
    }
    if (offered_qos.empty() && peer_writers_) {
      // Read only: the offers of the writers that matched, as rosbag2 lists
      // a subscription's publishers (their history is not in discovery data).
      for (const dds::EndpointQos& peer : peer_writers_(t.dds_topic)) {
        if (!offered_qos.empty()) offered_qos += "\n";
        offered_qos += rosbag2_qos_yaml(peer, 0, true);
      }
    }
    metadata["offered_qos_profiles"] = offered_qos;
    const std::uint16_t channel = writer_->add_channel(schema->second, ros_topic_name(t.dds_topic), "cdr", metadata);
    std::lock_guard lock(mutex_);
    t.channel = channel;
  }
  writer_->write(t.channel, t.sequence++, q.time_ns, q.time_ns, q.payload.data(), q.payload.size());
}

void Recorder::run() noexcept {
  using Clock = std::chrono::steady_clock;
  auto chunk_opened = Clock::now();
  bool chunk_open = false, broken = false;
  for (;;) {
    std::deque<Queued> batch;
    bool closing;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(200), [this] { return closing_ || !queue_.empty(); });
      batch.swap(queue_);
      queued_bytes_ = 0;
      closing = closing_;
      writing_ = !batch.empty();
    }
    for (Queued& q : batch) {
      if (broken) {
        ++failed_;
        continue;
      }
      try {
        write_one(q);
        ++recorded_;
        if (!chunk_open) chunk_opened = Clock::now();
        chunk_open = true;
      } catch (...) {  // I/O error (disk full): the file stays as far as it got
        ++failed_;
        broken = true;
      }
    }
    {
      std::lock_guard lock(mutex_);
      writing_ = false;
    }
    // Closed chunks reach the kernel at once: a killed node leaves them readable.
    if (chunk_open && !broken && std::chrono::duration<double>(Clock::now() - chunk_opened).count() >= kChunkSeconds) {
      try {
        writer_->close_chunk();
      } catch (...) {
        broken = true;
      }
      chunk_open = false;
    }
    if (closing) return;
  }
}

void Recorder::drain(double limit_s) noexcept {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (queue_.empty() && !writing_) return;
    }
    if (std::chrono::steady_clock::now() >= until) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void Recorder::close() {
  {
    std::lock_guard lock(mutex_);
    if (closing_ && !thread_.joinable()) return;
    closing_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  if (!writer_) return;
  auto w = std::move(writer_);
  w->close();
}

}  // namespace confgate::node
