// Typed writers and readers with confgate's QoS, set explicitly (Fast DDS's
// defaults differ from ROS 2's).
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "confgate/dds/participant.hpp"

namespace confgate::dds {

/// sensor: ROS 2 sensor-data profile (best effort, volatile, keep last 5);
/// reliable: ROS 2 default profile (reliable, volatile, keep last 10).
/// Both carry DEADLINE and automatic LIVELINESS with the given periods.
enum class QosKind { kSensor, kReliable };

struct QosTiming {
  double deadline_s = 0.5;
  double liveliness_lease_s = 1.0;
  /// Keep-last depth; 0 = the kind's ROS 2 default (sensor 5, reliable 10).
  /// Depth is not matched between endpoints, so a deeper one stays ROS 2 compatible.
  int history_depth = 0;
};

eprosima::fastdds::dds::DataWriterQos writer_qos(QosKind kind, const QosTiming& timing);
eprosima::fastdds::dds::DataReaderQos reader_qos(QosKind kind, const QosTiming& timing);

template <typename T, typename PubSubType>
class Writer {
 public:
  Writer(Participant& p, const std::string& topic, QosKind kind, const QosTiming& timing) {
    auto& t = p.topic(topic, eprosima::fastdds::dds::TypeSupport(new PubSubType()));
    writer_ = p.publisher().create_datawriter(&t, writer_qos(kind, timing));
    if (writer_ == nullptr) throw std::runtime_error("cannot create a DDS writer on " + topic);
  }
  bool write(T& sample) noexcept { return writer_->write(&sample); }
  eprosima::fastdds::dds::DataWriter& get() noexcept { return *writer_; }

 private:
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

/// Calls on_sample for every valid sample, on a DDS thread; an exception
/// thrown by the callback is caught and counted, never propagated into DDS.
template <typename T, typename PubSubType>
class Reader : private eprosima::fastdds::dds::DataReaderListener {
 public:
  using SampleCallback = std::function<void(const T&)>;
  using DeadlineCallback = std::function<void()>;

  Reader(Participant& p, const std::string& topic, QosKind kind, const QosTiming& timing, SampleCallback on_sample,
         DeadlineCallback on_deadline = {})
      : on_sample_(std::move(on_sample)), on_deadline_(std::move(on_deadline)) {
    auto& t = p.topic(topic, eprosima::fastdds::dds::TypeSupport(new PubSubType()));
    reader_ = p.subscriber().create_datareader(&t, reader_qos(kind, timing), this);
    if (reader_ == nullptr) throw std::runtime_error("cannot create a DDS reader on " + topic);
    subscriber_ = &p.subscriber();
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
  std::uint64_t deadline_misses() const noexcept { return deadlines_.load(); }

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      try {
        on_sample_(sample_);
      } catch (...) {
        ++errors_;
      }
    }
  }
  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus&) override {
    ++deadlines_;
    if (!on_deadline_) return;
    try {
      on_deadline_();
    } catch (...) {
      ++errors_;
    }
  }
  SampleCallback on_sample_;
  DeadlineCallback on_deadline_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  T sample_;
  std::atomic<std::uint64_t> errors_{0}, deadlines_{0};
};

}  // namespace confgate::dds
