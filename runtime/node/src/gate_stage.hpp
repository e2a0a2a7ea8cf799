// The gate of a node: the DDS adapter around core::GateCore (one per
// namespace). Detections in; commands and status out.
//
// Threads and locks, per stream:
// - The DDS thread only queues a detection on its stream's lane; a worker of
//   the gate's pool (node.gate.workers, one per core by default) runs
//   GateCore (the plugins) under the core lock. A stream is on one worker at
//   a time (its order holds) and streams take turns. A worker stuck in a
//   plugin is replaced by a spare, so a hang stalls only its own stream.
//   With isolation "inline" the DDS thread runs GateCore instead (a hang
//   then also stalls the node's other namespaces). "auto" (the default) is
//   inline for one namespace and no camera in the process, thread otherwise.
// - Every command of a stream is published under its publish lock, where the
//   escalation rule is applied and the last command, hold count and reason
//   are recorded as one unit. The worker takes it (inside the core lock) for
//   each output and marks itself idle before releasing it; the watchdog and
//   the status thread take it to publish PLUGIN_TIMEOUT and STALE holds. So a
//   watchdog hold is never published after the fresh command of the frame it
//   covered for.
// - The watchdog (status thread, every 50 ms loop tick) notices a plugin call
//   longer than plugin_budget_ms: health ERROR, and freeze HOLDs (reason
//   PLUGIN_TIMEOUT, escalating to SAFE like any HOLD) once per status period
//   until the plugin returns.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "confgate/core/escalation.hpp"
#include "confgate/core/gate_core.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/core/metrics.hpp"
#include "confgate/dds/endpoints.hpp"
#include "confgate/dds/xcdr2_reader.hpp"
#include "confgate/node/node_config.hpp"
#include "confgate/node/worker_pool.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"
#include "confgate_msgs/msg/GateStatusPubSubTypes.h"
#include "confgate_msgs/msg/HeadingCommandPubSubTypes.h"
#include "stage_support.hpp"
#include "vision_msgs/msg/Detection2DArrayPubSubTypes.h"

namespace confgate::node {

// Commands are kept 100 deep on both ends (3 s at 30 Hz): on a lossy link a
// sample waits in history until repaired instead of being overwritten.
inline constexpr int kCommandHistory = 100;

class Gate {
 public:
  /// One input frame as the worker gates it (copied from the DDS sample on
  /// the DDS thread: no strings, no allocation).
  struct InputFrame {
    core::Sample sample;
    bool no_detection = false;  // vision_msgs input: nothing of the tracked class in the frame
  };

  /// camera_in_process: a camera stage shares this participant (auto isolation then uses threads).
  /// xcdr2: readers for XCDR2-only writers beside Fast DDS's, each opened
  /// when the first such writer on its topic is discovered (null: none).
  Gate(const GateStage& s, core::PluginLoader& loader, dds::Participant& p, bool camera_in_process,
       dds::Xcdr2Participant* xcdr2 = nullptr);
  ~Gate();
  Gate(const Gate&) = delete;
  Gate& operator=(const Gate&) = delete;

  /// Status thread, every status period: staleness, GateStatus (and watch()).
  void tick();
  /// Status thread, every loop tick (50 ms): a plugin past its budget gets
  /// a freeze HOLD out at once, then one per status period.
  void watch();
  double status_period() const { return stage_.status_period_s; }
  /// At shutdown: give readers up to timeout_s to acknowledge the last commands.
  void drain(double timeout_s);
  nlohmann::ordered_json report();
  /// This process's share of a sharded fleet, and the threads that gate it.
  nlohmann::ordered_json shard_report() const;
  /// Isolation inline: a plugin still running on a DDS thread after its
  /// budget. Fast DDS cannot delete that reader (or the participant) while
  /// the callback runs, so the node must end its process instead.
  bool stuck_on_dds_thread();

 private:
  struct Stream;
  void enqueue(Stream& s, const InputFrame& f) noexcept;
  void gate_one(Stream& s, const InputFrame& f) noexcept;
  // Caller holds s.publish_mutex.
  void publish(Stream& s, core::GateOutput& out, double steady_now,
               std::span<const sdk::ProxyVerdict> verdicts = {}) noexcept;
  void watchdog_hold(Stream& s) noexcept;
  void check_input_writers(Stream& s);
  void check_xcdr2_writers(Stream& s);
  bool finishes_within_budget(Stream& s) const;
  std::chrono::nanoseconds plugin_budget() const;  // node.gate.plugin_budget_ms

  GateStage stage_;
  dds::Participant& participant_;
  std::vector<std::unique_ptr<Stream>> streams_;
  // Isolation thread: the plugins run here. After streams_: destroyed first.
  std::unique_ptr<WorkerPool<InputFrame>> pool_;
};

}  // namespace confgate::node
