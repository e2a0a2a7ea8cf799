// Writers for readers that accept XCDR2 only. Fast DDS 2.9 writes XCDR1 and
// matches such a reader anyway (it leaves DATA_REPRESENTATION out of
// matching): the reader drops every sample. A Cyclone DDS writer beside the
// Fast DDS one, on the node's companion participant (xcdr2_reader.hpp),
// sends those readers the same samples in XCDR2. It is opened only once
// such a reader is discovered, so no second copy goes out otherwise; and
// Cyclone does not match it with Fast DDS readers (they announce XCDR1
// only), so no Fast DDS peer gets a sample twice.
#pragma once

#include <dds/dds.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "confgate/dds/participant.hpp"
#include "confgate/dds/xcdr2_reader.hpp"

namespace confgate::dds {

/// Cyclone writers of one topic, final and appendable types (a reader of
/// either gets the samples in its own type), XCDR2 only.
class Xcdr2Writer {
 public:
  /// Throws std::runtime_error if Cyclone DDS refuses.
  Xcdr2Writer(Xcdr2Participant& p, const std::string& topic, const std::string& dds_type, bool reliable, int depth);
  ~Xcdr2Writer();
  Xcdr2Writer(const Xcdr2Writer&) = delete;
  Xcdr2Writer& operator=(const Xcdr2Writer&) = delete;
  /// Decodes `payload` (XCDR1 little endian, with its encapsulation header)
  /// by the type and writes it on each writer that has a reader. Returns on
  /// how many it was written (0 when the payload does not decode). Never throws.
  std::size_t write_xcdr1(const std::uint8_t* payload, std::size_t size) noexcept;
  std::size_t matched_readers() const noexcept;

 private:
  void release() noexcept;
  struct Typed {
    const dds_topic_descriptor_t* type = nullptr;
    dds_entity_t writer = 0;
    void* sample = nullptr;  // the final type's only; reused: strings and sequences keep their buffers
  };
  std::array<Typed, 2> typed_{};
  std::mutex mutex_;
  std::vector<char> scratch_;
};

/// An Xcdr2Outlet whose writers open when Fast DDS discovers a reader on the
/// topic that accepts XCDR2 only.
class LazyXcdr2Outlet final : public Xcdr2Outlet {
 public:
  LazyXcdr2Outlet(Participant& fast_dds, Xcdr2Participant& xcdr2, std::string topic, std::string dds_type,
                  bool reliable, int depth)
      : fast_dds_(fast_dds),
        xcdr2_(xcdr2),
        topic_(std::move(topic)),
        dds_type_(std::move(dds_type)),
        reliable_(reliable),
        depth_(depth) {}
  bool open_when_needed() noexcept override;
  bool is_open() const noexcept override { return open_.load(std::memory_order_acquire); }
  void write_xcdr1(const std::uint8_t* payload, std::size_t size) noexcept override;
  std::uint64_t written() const noexcept override { return written_.load(); }
  std::size_t matched_readers() const noexcept override { return is_open() ? writer_->matched_readers() : 0; }

 private:
  Participant& fast_dds_;
  Xcdr2Participant& xcdr2_;
  std::string topic_, dds_type_;
  bool reliable_;
  int depth_;
  bool refused_ = false;
  std::unique_ptr<Xcdr2Writer> writer_;
  std::atomic<bool> open_{false};          // writer_ is set before, and never reset while writes may run
  std::atomic<std::uint64_t> written_{0};  // copies sent
};

/// The factory for Participant::set_xcdr2_outlets.
Participant::Xcdr2OutletFactory xcdr2_outlets(Participant& fast_dds, Xcdr2Participant& xcdr2);

}  // namespace confgate::dds
