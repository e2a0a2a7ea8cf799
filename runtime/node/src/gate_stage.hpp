// The gate of a node: detections in, proxies + gate + HOLD policy, commands
// and status out; one engine and one worker thread per namespace.
//
// Isolation: the DDS thread only queues a detection; the stream's worker runs
// the plugins. A plugin that throws or returns NaN is caught by the engine
// (the frame HOLDs, the fault is counted and reported); one that does not
// return within plugin_budget_ms is noticed by the status thread within 50
// ms more, which reports health ERROR and keeps the UGV fed with freeze HOLDs (the last
// command, failed_proxy "plugin_timeout") until the plugin returns. Other
// namespaces and the node carry on. With isolation "inline" the plugins run
// on the DDS thread instead (about 40 us less per detection on this machine;
// the watchdog still feeds the UGV, but a hang also stalls the node's other
// namespaces until the plugin returns). "auto" (the default) is inline for a
// gate with one namespace and no camera in the same process, thread otherwise.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "confgate/dds/endpoints.hpp"
#include "confgate/node/node_config.hpp"
#include "confgate/runtime/decision_engine.hpp"
#include "confgate/runtime/loader.hpp"
#include "confgate/runtime/metrics.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"
#include "confgate_msgs/msg/GateStatusPubSubTypes.h"
#include "confgate_msgs/msg/HeadingCommandPubSubTypes.h"
#include "stage_support.hpp"

namespace confgate::node {

// Commands are kept 100 deep on both ends (3 s at 30 Hz): on a lossy link a
// sample waits in history until repaired instead of being overwritten.
inline constexpr int kCommandHistory = 100;

class Gate {
 public:
  /// camera_in_process: a camera stage shares this participant (auto isolation then uses threads).
  Gate(const GateStage& s, runtime::PluginLoader& loader, dds::Participant& p, bool camera_in_process);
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
  std::string report();
  /// Isolation inline: a plugin still running on a DDS thread after its
  /// budget. Fast DDS cannot delete that reader (or the participant) while
  /// the callback runs, so the node must end its process instead.
  bool stuck_on_dds_thread();

 private:
  struct Stream;
  void enqueue(Stream& s, const confgate_msgs::msg::Detection& d) noexcept;
  void work(Stream& s);
  void gate_one(Stream& s, const confgate_msgs::msg::Detection& d) noexcept;
  void process(Stream& s, const confgate_msgs::msg::Detection& d);
  void publish(Stream& s, const runtime::Decision& decision, const builtin_interfaces::msg::Time& stamp,
               std::uint64_t sequence, double prediction, const char* tag = nullptr);
  void watchdog_hold(Stream& s);
  bool finishes_within_budget(Stream& s) const;

  GateStage stage_;
  std::vector<std::unique_ptr<Stream>> streams_;
};

}  // namespace confgate::node
