// Readers for writers that offer XCDR2 only. Fast DDS 2.9 leaves the
// DATA_REPRESENTATION policy out of its discovery data, so such a writer
// (Cyclone DDS asked for XCDR2, a vendor that makes rosidl's types
// appendable) takes every Fast DDS reader for XCDR1-only and never sends to
// it. A Cyclone DDS participant beside Fast DDS announces readers that
// accept XCDR2 only: they match exactly those writers (an XCDR1 writer
// matches the Fast DDS reader instead, so nothing arrives twice), and their
// payloads go through the same RosType decoding and the same callback.
#pragma once

#include <dds/dds.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "confgate/dds/participant.hpp"
#include "confgate/dds/ros_type.hpp"
#include "confgate_cyclone_types.h"

namespace confgate::dds {

class Xcdr2Participant {
 public:
  /// Same domain and interfaces as the node's Fast DDS participant. Throws
  /// std::runtime_error if Cyclone DDS refuses.
  Xcdr2Participant(const std::string& name, const DdsSettings& settings);
  ~Xcdr2Participant();
  Xcdr2Participant(const Xcdr2Participant&) = delete;
  Xcdr2Participant& operator=(const Xcdr2Participant&) = delete;
  dds_entity_t get() const noexcept { return participant_; }
  /// Its GUID prefix (the first 12 bytes of its GUID).
  std::array<std::uint8_t, 12> guid_prefix() const noexcept;

 private:
  dds_entity_t domain_ = 0, participant_ = 0;
};

/// The Cyclone DDS descriptors of a ROS 2 DDS type name: final (as confgate
/// declares it) and appendable (as other vendors read rosidl's IDL). A
/// reader or writer of one does not match a peer of the other, so the node
/// opens both. Throws std::runtime_error for a type confgate does not have.
std::array<const dds_topic_descriptor_t*, 2> xcdr2_descriptors(const std::string& dds_type);

/// Finds or creates the Cyclone topic of `type` (XCDR2 only, like every
/// endpoint of the participant). Throws std::runtime_error if refused.
dds_entity_t create_xcdr2_topic(Xcdr2Participant& p, const std::string& topic, const dds_topic_descriptor_t* type);

/// QoS of the node's Cyclone endpoints: best effort or reliable, volatile,
/// keep last `depth`, XCDR2 only. The caller deletes it (dds_delete_qos).
dds_qos_t* xcdr2_endpoint_qos(bool reliable, int depth);

/// Creates the Cyclone reader for `topic` (XCDR2 only; best effort or
/// reliable, volatile, keep last `depth`); samples arrive as payload bytes.
dds_entity_t create_xcdr2_reader(Xcdr2Participant& p, const std::string& topic, const dds_topic_descriptor_t* type,
                                 bool reliable, int depth, dds_listener_t* listener);
using Guid16 = std::array<std::uint8_t, 16>;
/// GUIDs of the writers `reader` has matched.
std::vector<Guid16> matched_xcdr2_writers(dds_entity_t reader);

/// Which writers are another confgate node's (or this one's) XCDR2 writers
/// (xcdr2_writer.hpp): they copy a Fast DDS writer that this node's Fast DDS
/// reader hears already, so their samples are dropped. Remembers up to 64
/// writers; past that it asks Cyclone again.
class CompanionWriterFilter {
 public:
  bool is_companion(dds_entity_t reader, dds_instance_handle_t publication) noexcept;

 private:
  std::array<std::pair<dds_instance_handle_t, bool>, 64> known_{};
  std::size_t count_ = 0;
};

/// Takes every sample of `reader`, calling on_payload(bytes, size) for each
/// one not from a companion writer (never throws).
void take_xcdr2_payloads(dds_entity_t reader, std::vector<std::uint8_t>& scratch, CompanionWriterFilter& filter,
                         const std::function<void(const std::uint8_t*, std::size_t)>& on_payload) noexcept;

template <typename T, typename PubSubType>
class Xcdr2Reader {
 public:
  using SampleCallback = std::function<void(const T&)>;
  Xcdr2Reader(Xcdr2Participant& p, const std::string& topic, bool reliable, int depth, SampleCallback on_sample)
      : on_sample_(std::move(on_sample)) {
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &Xcdr2Reader::on_data);
    const auto types = xcdr2_descriptors(type_.getName());
    try {
      for (std::size_t i = 0; i < types.size(); ++i)
        readers_[i] = create_xcdr2_reader(p, topic, types[i], reliable, depth, l);
    } catch (...) {
      dds_delete_listener(l);
      for (const dds_entity_t r : readers_)
        if (r > 0) dds_delete(r);
      throw;
    }
    dds_delete_listener(l);
  }
  ~Xcdr2Reader() {
    for (const dds_entity_t r : readers_) dds_delete(r);  // waits for a running callback
  }
  Xcdr2Reader(const Xcdr2Reader&) = delete;
  Xcdr2Reader& operator=(const Xcdr2Reader&) = delete;
  std::uint64_t received() const noexcept { return received_.load(); }
  std::vector<Guid16> matched_writers() const {
    auto out = matched_xcdr2_writers(readers_[0]);
    for (const auto& g : matched_xcdr2_writers(readers_[1])) out.push_back(g);
    return out;
  }
  std::uint64_t undecodable() const noexcept { return undecodable_.load(); }

 private:
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<Xcdr2Reader*>(arg);
    std::lock_guard lock(self->mutex_);
    take_xcdr2_payloads(reader, self->scratch_, self->filter_, [self](const std::uint8_t* data, std::size_t size) {
      eprosima::fastrtps::rtps::SerializedPayload_t payload;
      payload.data = const_cast<std::uint8_t*>(data);
      payload.length = payload.max_size = static_cast<std::uint32_t>(size);
      const bool ok = self->type_.deserialize(&payload, &self->sample_);
      payload.data = nullptr;  // the scratch buffer's, not the payload's to free
      payload.max_size = 0;
      if (!ok) {
        ++self->undecodable_;
        return;
      }
      ++self->received_;
      try {
        self->on_sample_(self->sample_);
      } catch (...) {  // never into Cyclone's thread
      }
    });
  }
  SampleCallback on_sample_;
  RosType<PubSubType> type_;
  std::mutex mutex_;
  std::vector<std::uint8_t> scratch_;
  CompanionWriterFilter filter_;
  T sample_;
  std::atomic<std::uint64_t> received_{0}, undecodable_{0};
  std::array<dds_entity_t, 2> readers_{};  // final, appendable
};

/// The Xcdr2Reader of a topic, opened only once `fast_dds` has discovered
/// a writer on it that offers XCDR2 only. Why not up front: Fast DDS 2.9
/// matches its XCDR1 writers with an XCDR2-only reader anyway and sends it
/// a copy of every sample (Cyclone drops them), so an open reader doubles
/// what every Fast DDS writer on the topic sends this node.
class LazyXcdr2Reader {
 public:
  LazyXcdr2Reader(Participant& fast_dds, Xcdr2Participant& xcdr2, std::string topic)
      : fast_dds_(fast_dds), xcdr2_(xcdr2), topic_(std::move(topic)) {}
  virtual ~LazyXcdr2Reader() = default;
  LazyXcdr2Reader(const LazyXcdr2Reader&) = delete;
  LazyXcdr2Reader& operator=(const LazyXcdr2Reader&) = delete;

  /// Opens the reader when such a writer is known (a status tick's work, not
  /// a DDS thread's). Cyclone's refusal is reported to the participant's
  /// diagnostics, once. Returns whether the reader is open.
  bool open_when_needed() noexcept {
    if (open_ || refused_ || fast_dds_.xcdr2_only_writers(topic_).empty()) return open_;
    try {
      open(xcdr2_, topic_);
      open_ = true;
      opened_at_ = steady_seconds();
    } catch (const std::exception& e) {
      refused_ = true;
      try {
        fast_dds_.diagnostics().report(topic_, "cannot read XCDR2-only writers on " + topic_ + ": " + e.what());
      } catch (...) {
      }
    }
    return open_;
  }
  bool is_open() const noexcept { return open_; }
  /// When it opened, in steady_seconds() (0 before).
  double opened_at() const noexcept { return opened_at_; }
  virtual std::uint64_t received() const noexcept = 0;      // 0 before it opens
  virtual std::vector<Guid16> matched_writers() const = 0;  // none before it opens

 private:
  virtual void open(Xcdr2Participant& p, const std::string& topic) = 0;
  Participant& fast_dds_;
  Xcdr2Participant& xcdr2_;
  std::string topic_;
  bool open_ = false, refused_ = false;
  double opened_at_ = 0.0;
};

template <typename T, typename PubSubType>
class LazyXcdr2ReaderOf final : public LazyXcdr2Reader {
 public:
  LazyXcdr2ReaderOf(Participant& fast_dds, Xcdr2Participant& xcdr2, const std::string& topic, bool reliable, int depth,
                    typename Xcdr2Reader<T, PubSubType>::SampleCallback on_sample)
      : LazyXcdr2Reader(fast_dds, xcdr2, topic), reliable_(reliable), depth_(depth), on_sample_(std::move(on_sample)) {}
  std::uint64_t received() const noexcept override { return reader_ ? reader_->received() : 0; }
  std::vector<Guid16> matched_writers() const override {
    return reader_ ? reader_->matched_writers() : std::vector<Guid16>{};
  }

 private:
  void open(Xcdr2Participant& p, const std::string& topic) override {
    reader_ = std::make_unique<Xcdr2Reader<T, PubSubType>>(p, topic, reliable_, depth_, on_sample_);
  }
  bool reliable_;
  int depth_;
  typename Xcdr2Reader<T, PubSubType>::SampleCallback on_sample_;
  std::unique_ptr<Xcdr2Reader<T, PubSubType>> reader_;  // last: closed before the callback goes
};

}  // namespace confgate::dds
