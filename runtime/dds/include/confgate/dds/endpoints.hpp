// Typed writers and readers with confgate's QoS, set explicitly (Fast DDS's
// defaults differ from ROS 2's).
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "confgate/dds/participant.hpp"
#include "confgate/dds/ros_type.hpp"

namespace confgate::dds {

/// sensor: ROS 2 sensor-data profile (best effort, volatile, keep last 5);
/// reliable: ROS 2 default profile (reliable, volatile, keep last 10).
/// Writers offer DEADLINE and automatic LIVELINESS with the given periods;
/// readers request neither (stock ROS 2 writers offer both infinite, and a
/// reader requesting less than infinite would never match them): the
/// stages time staleness themselves. Readers accept XCDR1 and XCDR2.
enum class QosKind { kSensor, kReliable };

struct QosTiming {
  double deadline_s = 0.5;  // writers only (offered); infinity: none
  double liveliness_lease_s = 1.0;
  /// Keep-last depth; 0 = the kind's ROS 2 default (sensor 5, reliable 10).
  /// Depth is not matched between endpoints, so a deeper one stays ROS 2 compatible.
  int history_depth = 0;
  /// OWNERSHIP EXCLUSIVE: a reader takes each topic from its strongest live
  /// writer only (a standby takes over when the primary dies). Readers and
  /// writers must agree, so stock ROS 2 endpoints (SHARED) cannot match it.
  bool exclusive_ownership = false;
  std::int32_t ownership_strength = 0;  // writers only
  /// Reliable writers only: DdsSettings::nack_suppression_s (a Writer takes
  /// its participant's).
  double nack_suppression_s = 0.0;
  /// Readers only: receive on this UDP port (Participant::reserve_receive_port)
  /// at these addresses instead of on the participant's port (0: the participant's).
  std::uint16_t unicast_port = 0;
  std::vector<std::string> unicast_addresses{};
};

eprosima::fastdds::dds::DataWriterQos writer_qos(QosKind kind, const QosTiming& timing);
eprosima::fastdds::dds::DataReaderQos reader_qos(QosKind kind, const QosTiming& timing);
EndpointQos endpoint_qos(const eprosima::fastdds::dds::DataWriterQos& q);
EndpointQos endpoint_qos(const eprosima::fastdds::dds::DataReaderQos& q);
/// "DURABILITY" for DURABILITY_QOS_POLICY_ID, and so on.
const char* qos_policy_name(eprosima::fastdds::dds::QosPolicyId_t id) noexcept;
/// "prefix|entity" of a DDS GUID, as Fast DDS prints it.
std::string guid_text(const eprosima::fastrtps::rtps::GUID_t& guid);

/// Serializes `sample` (XCDR1, as the writer sends it) for the tap. Allocates:
/// recording is opt-in. Never throws.
template <typename PubSubType, typename T>
void tap_sample_as(SampleTap* tap, const std::string& topic, bool is_writer, const T& sample) noexcept {
  try {
    static thread_local RosType<PubSubType> type;
    auto* data = const_cast<T*>(&sample);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(data)());
    if (type.serialize(data, &payload)) tap->sample(topic, is_writer, payload.data, payload.length);
  } catch (...) {  // the tap counts what it misses; DDS never sees an exception
  }
}

template <typename T, typename PubSubType>
class Writer : private eprosima::fastdds::dds::DataWriterListener {
 public:
  Writer(Participant& p, const std::string& topic, QosKind kind, const QosTiming& timing)
      : diagnostics_(p.diagnostics()), topic_(topic) {
    auto& t = p.topic(topic, eprosima::fastdds::dds::TypeSupport(new RosType<PubSubType>()));
    QosTiming offered = timing;
    if (!p.offers_deadlines()) offered.deadline_s = std::numeric_limits<double>::infinity();
    offered.nack_suppression_s = p.nack_suppression_s();
    const auto qos = writer_qos(kind, offered);
    writer_ = p.publisher().create_datawriter(&t, qos, this, incompatible_qos_mask());
    if (writer_ == nullptr)
      throw std::runtime_error("cannot create a DDS writer on " + topic + p.refusal_hint(topic, "publishing"));
    p.register_endpoint(topic, t.get_type_name(), false, endpoint_qos(qos), writer_->guid());
    tap_ = p.tap();
    if (tap_) tap_->declare(topic, t.get_type_name(), true, endpoint_qos(qos), qos.history().depth);
    if (const auto& outlets = p.xcdr2_outlets())
      outlet_ = outlets(topic, t.get_type_name(), kind == QosKind::kReliable, qos.history().depth);
  }
  ~Writer() override {
    if (writer_) writer_->set_listener(nullptr);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  /// False when DDS refused the sample: callers count it.
  [[nodiscard]] bool write(T& sample) noexcept {
    const bool ok = writer_->write(&sample);
    if (tap_ && ok) tap_sample_as<PubSubType>(tap_, topic_, true, sample);
    if (outlet_ && outlet_->is_open()) write_xcdr2(sample);
    return ok;
  }
  /// Opens the writers for XCDR2-only readers when one is known (a status
  /// tick's work). False when there is no such reader or no outlet.
  bool serve_xcdr2_readers() noexcept { return outlet_ && outlet_->open_when_needed(); }
  bool serves_xcdr2_readers() const noexcept { return outlet_ && outlet_->is_open(); }
  std::uint64_t xcdr2_written() const noexcept { return outlet_ ? outlet_->written() : 0; }
  std::size_t xcdr2_readers() const noexcept { return outlet_ ? outlet_->matched_readers() : 0; }
  eprosima::fastdds::dds::DataWriter& get() noexcept { return *writer_; }

 private:
  static eprosima::fastdds::dds::StatusMask incompatible_qos_mask() {
    return eprosima::fastdds::dds::StatusMask::offered_incompatible_qos();
  }
  // Fast DDS's own verdict (also for policies discovery analysis does not model).
  void on_offered_incompatible_qos(eprosima::fastdds::dds::DataWriter*,
                                   const eprosima::fastdds::dds::OfferedIncompatibleQosStatus& status) override {
    if (status.last_policy_id == eprosima::fastdds::dds::DATAREPRESENTATION_QOS_POLICY_ID &&
        diagnostics_.local_xcdr2_readers)
      return;  // our own Cyclone readers; other peers' representation problems are named from discovery
    try {
      diagnostics_.report(topic_, "incompatible QoS on " + topic_ +
                                      ": a reader requests more than our writer offers (" +
                                      qos_policy_name(status.last_policy_id) + ", Fast DDS)");
    } catch (...) {
    }
  }
  // Only once an XCDR2-only reader is served: the payload Fast DDS sends, for the outlet.
  void write_xcdr2(T& sample) noexcept {
    try {
      std::lock_guard lock(xcdr2_mutex_);
      const std::uint32_t size = xcdr2_type_.getSerializedSizeProvider(&sample)();
      if (xcdr2_payload_.max_size < size) xcdr2_payload_.reserve(size);
      xcdr2_payload_.length = 0;
      xcdr2_payload_.pos = 0;
      if (xcdr2_type_.serialize(&sample, &xcdr2_payload_))
        outlet_->write_xcdr1(xcdr2_payload_.data, xcdr2_payload_.length);
    } catch (...) {
    }
  }
  Diagnostics& diagnostics_;
  std::string topic_;
  SampleTap* tap_ = nullptr;
  std::unique_ptr<Xcdr2Outlet> outlet_;
  std::mutex xcdr2_mutex_;
  RosType<PubSubType> xcdr2_type_;
  eprosima::fastrtps::rtps::SerializedPayload_t xcdr2_payload_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

/// Calls on_sample for every valid sample, on a DDS thread; an exception
/// thrown by the callback is caught and counted, never propagated into DDS.
template <typename T, typename PubSubType>
class Reader : private eprosima::fastdds::dds::DataReaderListener {
 public:
  using SampleCallback = std::function<void(const T&)>;

  Reader(Participant& p, const std::string& topic, QosKind kind, const QosTiming& timing, SampleCallback on_sample)
      : on_sample_(std::move(on_sample)), diagnostics_(p.diagnostics()), topic_(topic) {
    auto& t = p.topic(topic, eprosima::fastdds::dds::TypeSupport(new RosType<PubSubType>()));
    auto qos = reader_qos(kind, timing);
    reader_ = p.subscriber().create_datareader(&t, qos, this);
    if (reader_ == nullptr && timing.unicast_port != 0) {  // the port was taken meanwhile: the participant's
      QosTiming shared = timing;
      shared.unicast_port = 0;
      qos = reader_qos(kind, shared);
      reader_ = p.subscriber().create_datareader(&t, qos, this);
    }
    if (reader_ == nullptr)
      throw std::runtime_error("cannot create a DDS reader on " + topic + p.refusal_hint(topic, "subscribing to"));
    subscriber_ = &p.subscriber();
    p.register_endpoint(topic, t.get_type_name(), true, endpoint_qos(qos), reader_->guid());
    tap_ = p.tap();
    if (tap_) tap_->declare(topic, t.get_type_name(), false, endpoint_qos(qos), qos.history().depth);
  }
  ~Reader() override {
    if (reader_) {
      reader_->set_listener(nullptr);
      subscriber_->delete_datareader(reader_);
    }
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  std::uint64_t callback_errors() const noexcept { return errors_.load(); }
  /// Writers matched right now (discovery complete on this side).
  int matched_writers() const noexcept {
    eprosima::fastdds::dds::SubscriptionMatchedStatus status;
    reader_->get_subscription_matched_status(status);
    return status.current_count;
  }
  /// How many different writers (by GUID) samples came from: more than one on
  /// a command topic means a second publisher, legitimate or not.
  std::size_t distinct_writers() const noexcept { return writer_count_.load(); }
  /// Samples missing between consecutive ones of a writer, by its RTPS
  /// sequence numbers: on a reliable topic, samples written and never
  /// delivered (counted from the first sample seen of each writer).
  std::uint64_t sequence_gaps() const noexcept { return gaps_.load(); }
  eprosima::fastdds::dds::DataReader& get() noexcept { return *reader_; }
  /// GUIDs of the writers matched right now ("prefix|entity"), in match order.
  std::vector<std::string> matched_writer_guids() const {
    std::lock_guard lock(match_mutex_);
    std::vector<std::string> out;
    for (const auto& h : matched_) {
      out.push_back(guid_text(eprosima::fastrtps::rtps::iHandle2GUID(h)));
    }
    return out;
  }
  std::size_t matched_writer_count() const {
    std::lock_guard lock(match_mutex_);
    return matched_.size();
  }

 private:
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
    std::lock_guard lock(match_mutex_);
    const auto at = std::find(matched_.begin(), matched_.end(), status.last_publication_handle);
    try {
      if (status.current_count_change > 0 && at == matched_.end()) matched_.push_back(status.last_publication_handle);
    } catch (...) {  // out of memory: the count is then low, never a throw into DDS
    }
    if (status.current_count_change < 0 && at != matched_.end()) matched_.erase(at);
  }
  void on_requested_incompatible_qos(eprosima::fastdds::dds::DataReader*,
                                     const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& status) override {
    try {
      diagnostics_.report(topic_, "incompatible QoS on " + topic_ +
                                      ": a writer offers less than our reader requests (" +
                                      qos_policy_name(status.last_policy_id) + ", Fast DDS)");
    } catch (...) {
    }
  }
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      note_writer(info.publication_handle, info.sample_identity.sequence_number().to64long());
      if (tap_) tap_sample_as<PubSubType>(tap_, topic_, false, sample_);
      try {
        on_sample_(sample_);
      } catch (...) {
        ++errors_;
      }
    }
  }
  void note_writer(const eprosima::fastdds::dds::InstanceHandle_t& h, std::uint64_t sequence) noexcept {
    const std::size_t n = writer_count_.load();
    for (std::size_t i = 0; i < n; ++i)
      if (writers_[i] == h) {
        if (sequence > last_sequence_[i] + 1) gaps_ += sequence - last_sequence_[i] - 1;
        if (sequence > last_sequence_[i]) last_sequence_[i] = sequence;
        return;
      }
    if (n == writers_.size()) return;  // saturates: "16" reads as "16 or more"
    writers_[n] = h;
    last_sequence_[n] = sequence;
    writer_count_ = n + 1;
  }
  SampleCallback on_sample_;
  Diagnostics& diagnostics_;
  std::string topic_;
  SampleTap* tap_ = nullptr;
  std::array<eprosima::fastdds::dds::InstanceHandle_t, 16> writers_{};
  std::array<std::uint64_t, 16> last_sequence_{};
  std::atomic<std::uint64_t> gaps_{0};
  std::atomic<std::size_t> writer_count_{0};
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  T sample_;
  std::atomic<std::uint64_t> errors_{0};
  mutable std::mutex match_mutex_;
  std::vector<eprosima::fastdds::dds::InstanceHandle_t> matched_;
};

}  // namespace confgate::dds
