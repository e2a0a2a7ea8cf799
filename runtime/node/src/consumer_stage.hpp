// UGV side of a node: heading commands in, a simulated vehicle whose yaw
// follows them, a deadline that enters the safe behaviour.
#pragma once

#include <mutex>
#include <string>
#include <vector>

#include "confgate/dds/endpoints.hpp"
#include "confgate/node/node_config.hpp"
#include "confgate_msgs/msg/HeadingCommandPubSubTypes.h"
#include "stage_support.hpp"

namespace confgate::node {

class Consumer {
 public:
  Consumer(const ConsumerStage& s, dds::Participant& p);
  void on_command(const confgate_msgs::msg::HeadingCommand& c);
  /// Deadline check and one step of the simulated vehicle.
  void tick();
  std::string report();
  /// Writes node.consumer.command_log, when set.
  void write_command_log();

 private:
  struct LoggedCommand {
    double wall_time, heading, latency_ms, yaw;
    std::uint64_t sequence;
    std::uint32_t hold_count;
    std::uint8_t action;
    char tag;  // f fresh, s stale, r rejected, t plugin_timeout
  };
  std::vector<LoggedCommand> log_;
  ConsumerStage stage_;
  std::mutex mutex_;
  dds::Reader<confgate_msgs::msg::HeadingCommand, confgate_msgs::msg::HeadingCommandPubSubType> reader_;
  std::vector<double> latencies_;
  std::uint64_t received_ = 0, fresh_ = 0, lost_ = 0, first_sequence_ = 0, last_sequence_ = 0, safe_entries_ = 0,
                recoveries_ = 0, non_finite_ = 0;
  bool have_sequence_ = false, safe_ = false;
  double heading_ = detail::kNaN, yaw_ = detail::kNaN;
  double tracking_error_sum_ = 0.0;
  std::vector<double> safe_events_, recovery_events_;
  std::uint64_t tracking_samples_ = 0;
  detail::Clock::time_point last_command_ = detail::Clock::now(), last_tick_ = detail::Clock::now();
};

}  // namespace confgate::node
