// What the DDS benchmarks share: loopback participants, benchmark processes
// started from this binary or the product CLI, and their measurements.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "confgate/dds/endpoints.hpp"
#include "confgate/dds/participant.hpp"
#include "confgate_msgs/msg/Detection.h"

namespace confgate::bench {

/// The timing every benchmark endpoint offers: a 0.5 s deadline, a 1 s lease.
inline const dds::QosTiming kSensor{0.5, 1.0}, kReliable{0.5, 1.0};

/// --transport: udp or udp+shm, spelled canonically (dds::canonical_transport);
/// `also`, when given, is one more value taken as it is (latency's "both").
CLI::Validator transport_option(const std::string& also = "");

/// DDS settings for one benchmark participant on 127.0.0.1 only.
dds::DdsSettings loopback(int domain, const std::string& transport);
/// Starts `args` with stdout and stderr into `log`; throws when it cannot.
pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& log);
/// This benchmark binary, to start its internal peers.
std::string self_binary();
/// The product CLI installed beside this tool: it runs the gate nodes measured.
std::string confgate_cli();
/// The q-quantile (0..1) of v (NaN when empty).
double quantile(std::vector<double> v, double q);
/// A detection as a camera of namespace `ns` sends it, stamped now.
void fill_detection(confgate_msgs::msg::Detection& d, const std::string& ns, std::uint64_t seq);

/// CPU seconds (user + system) a process has used so far; NaN when gone.
double process_cpu_seconds(pid_t pid);
/// Peak resident memory of a live process (VmHWM) in MB; NaN when gone.
double process_peak_rss_mb(pid_t pid);

}  // namespace confgate::bench
