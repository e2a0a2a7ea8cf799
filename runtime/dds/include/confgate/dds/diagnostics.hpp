// Why a peer does not talk to us: requested/offered QoS that cannot match
// and types that differ on one topic, found from discovery data and named
// with the topic, the policy and the peer. Without it a mismatch is silent
// (the reader just never receives).
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace confgate::dds {

/// The request/offer-relevant QoS of one endpoint.
struct EndpointQos {
  bool reliable = false;
  int durability = 0;  // 0 volatile, 1 transient local, 2 transient, 3 persistent
  double deadline_s = std::numeric_limits<double>::infinity();
  int liveliness = 0;  // 0 automatic, 1 manual by participant, 2 manual by topic
  double lease_s = std::numeric_limits<double>::infinity();
  bool exclusive_ownership = false;
  std::vector<std::int16_t> representations;  // empty = XCDR1 only
};

/// The policies by which `reader` requests more than `writer` offers (DDS
/// request-versus-offer rules), e.g. {"DURABILITY"}; empty when they match.
std::vector<std::string> incompatible_policies(const EndpointQos& writer, const EndpointQos& reader);

/// One line per distinct problem; counted per topic. Thread safe.
class Diagnostics {
 public:
  /// Records and (the first time this exact text is seen) logs a WARN line to stderr.
  void report(const std::string& topic, const std::string& text) noexcept;
  std::uint64_t count(const std::string& topic) const;
  /// The newest problem on any of `topics`; empty when none.
  std::string last(const std::vector<std::string>& topics) const;
  std::uint64_t total() const;
  /// Every distinct problem, oldest first.
  std::vector<std::string> all() const;
  /// The node runs its own XCDR2-only readers (xcdr2_reader.hpp): Fast DDS's
  /// DATA_REPRESENTATION verdicts about them are expected, not problems.
  std::atomic<bool> local_xcdr2_readers{false};

 private:
  struct TopicState {
    std::uint64_t count = 0;
    std::uint64_t last_order = 0;
    std::string last;
  };
  mutable std::mutex mutex_;
  std::map<std::string, TopicState> topics_;
  std::vector<std::string> seen_;
  std::uint64_t order_ = 0, total_ = 0;
};

}  // namespace confgate::dds
