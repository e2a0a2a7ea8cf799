// Where every sample a node writes or receives can be copied to (a rosbag2
// recording), as serialized CDR with its topic, type and offered QoS.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "confgate/dds/diagnostics.hpp"

namespace confgate::dds {

class SampleTap {
 public:
  virtual ~SampleTap() = default;
  /// An endpoint was created (before any of its samples). Configuration time: may throw.
  virtual void declare(const std::string& topic, const std::string& dds_type, bool is_writer, const EndpointQos& qos,
                       int history_depth) = 0;
  /// One sample (the full serialized payload, encapsulation header first),
  /// on a DDS or worker thread. Must not throw.
  virtual void sample(const std::string& topic, bool is_writer, const std::uint8_t* payload,
                      std::size_t size) noexcept = 0;
  /// What a reader of the copy needs beside the samples (a Detection2DArray
  /// topic's image size and class), kept with the topic (a recording: its
  /// channel metadata). Takes effect before the topic's first sample only.
  /// Must not throw.
  virtual void describe(const std::string& topic, const std::string& key, const std::string& value) noexcept {
    (void)topic, (void)key, (void)value;
  }
};

}  // namespace confgate::dds
