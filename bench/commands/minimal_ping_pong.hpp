// A minimal Fast DDS 2.9 ping-pong, the floor the latency bench measures the
// gate against: the DDS API as Fast DDS's own examples use it (a listener
// per reader, synchronous writes, default QoS but for the per-hop
// reliability), the generated types, no confgate code on either side.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace confgate::bench {

/// The echo peer: each detection on rt/bench/detections (best effort, keep
/// last 5) comes back as a heading command on rt/bench/heading_command
/// (reliable, keep last 10), from the listener. Runs until SIGTERM/SIGINT.
void run_minimal_echo(int domain, const std::string& transport);

/// The pinging side: one detection out, wait for its command.
class MinimalPinger {
 public:
  MinimalPinger(int domain, const std::string& transport);
  ~MinimalPinger();
  MinimalPinger(const MinimalPinger&) = delete;
  MinimalPinger& operator=(const MinimalPinger&) = delete;
  bool matched() const;
  /// Round trip in ms, or NaN after 200 ms without the reply.
  double once(std::uint64_t seq);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace confgate::bench
