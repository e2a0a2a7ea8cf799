// UGV side of a node: heading commands in, a simulated vehicle whose yaw
// follows them, and its safe behaviour.
//
// Liveness: only commands built on fresh perception (EXECUTE, or a HOLD
// whose proxies judged a new detection) reset the command deadline or end
// the safe behaviour. STALE, PLUGIN_TIMEOUT, REJECTED_INPUT and
// NO_COMMAND_YET holds keep a running vehicle on its last heading but never
// revive a safe one; a SAFE command enters the safe behaviour at once;
// malformed commands (unknown action or reason, non-finite or out-of-range
// heading) are counted and never applied.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <mutex>
#include <string>
#include <vector>

#include "confgate/core/reason.hpp"
#include "confgate/dds/endpoints.hpp"
#include "confgate/dds/xcdr2_reader.hpp"
#include "confgate/node/node_config.hpp"
#include "confgate_msgs/msg/HeadingCommandPubSubTypes.h"
#include "stage_support.hpp"

namespace confgate::node {

class Consumer {
 public:
  Consumer(const ConsumerStage& s, dds::Participant& p, dds::Xcdr2Participant* xcdr2 = nullptr);
  ~Consumer();
  void on_command(const confgate_msgs::msg::HeadingCommand& c);
  /// Deadline check and one step of the simulated vehicle.
  void tick();
  nlohmann::ordered_json report();
  /// Writes node.consumer.command_log, when set.
  void write_command_log();

 private:
  enum class SafeCause : std::uint8_t { kDeadline, kGateSafe };
  struct LoggedCommand {
    double wall_time, heading, latency_ms, yaw;
    std::uint64_t sequence;
    std::uint32_t hold_count;
    std::uint8_t action, reason;
    bool new_sample, valid, safe;
  };
  void enter_safe(SafeCause cause);
  void check_command_writers();

  std::vector<LoggedCommand> log_;
  ConsumerStage stage_;
  dds::Participant& participant_;
  std::mutex mutex_;
  dds::Reader<confgate_msgs::msg::HeadingCommand, confgate_msgs::msg::HeadingCommandPubSubType> reader_;
  std::unique_ptr<dds::LazyXcdr2Reader> xcdr2_reader_;  // null: no XCDR2 readers (DDS Security, or turned off)
  std::vector<double> latencies_;
  /// As the gate's node.gate.max_sequence_jump default: a command numbered
  /// further ahead of the last one is forged or corrupt (counted invalid).
  static constexpr std::uint64_t kMaxSequenceJump = 1'000'000;
  std::uint64_t received_ = 0, fresh_ = 0, lost_ = 0, first_sequence_ = 0, last_sequence_ = 0, safe_entries_ = 0,
                recoveries_ = 0, invalid_ = 0, safe_commands_ = 0;
  std::array<std::uint64_t, 2> safe_entries_by_cause_{};
  std::array<std::uint64_t, static_cast<std::size_t>(core::Reason::kCount)> by_reason_{};
  bool have_sequence_ = false, safe_ = false, fresh_seen_ = false;
  double heading_ = detail::kNaN, yaw_ = detail::kNaN;
  double tracking_error_sum_ = 0.0, safe_seconds_ = 0.0;
  std::vector<double> safe_events_, recovery_events_;
  std::vector<std::string> extra_writer_guids_;  // every command writer seen beyond the first
  std::size_t max_command_writers_ = 0;
  std::uint64_t tracking_samples_ = 0;
  detail::Clock::time_point last_fresh_ = detail::Clock::now(), last_tick_ = detail::Clock::now();
};

}  // namespace confgate::node
