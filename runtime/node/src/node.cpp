#include "confgate/node/node.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <thread>

#include <sys/resource.h>
#include <unistd.h>

#include "camera_stage.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/dds/participant.hpp"
#include "confgate/dds/ros_graph.hpp"
#include "confgate/dds/xcdr2_writer.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/node/recorder.hpp"
#include "consumer_stage.hpp"
#include "gate_stage.hpp"
#include "stage_support.hpp"

namespace confgate::node {

namespace {
constexpr int kTeardownLimitSeconds = 20;
}  // namespace

void tell_supervisor_finished() noexcept {
  const char* fd = std::getenv("CONFGATE_SUPERVISOR_FD");
  if (fd == nullptr) return;
  const int n = std::atoi(fd);
  if (n > 2) (void)!::write(n, "finished\n", 9);
}
using namespace detail;

std::string run_node(const NodeConfig& config, const std::atomic<bool>& stop) {
  core::PluginLoader loader(core::PluginLoader::default_search_path());
  // Outlives the participant: DDS threads write to it until their endpoints are gone.
  std::unique_ptr<Recorder> recorder;
  if (!config.record.empty()) recorder = std::make_unique<Recorder>(config.record, config.record_compression);
  dds::Participant participant(config.name, config.dds);
  participant.set_tap(recorder.get());
  if (recorder)
    recorder->set_peer_writers(
        [&participant](const std::string& topic) { return participant.remote_writer_qos(topic); });
  std::unique_ptr<Gate> gate;
  std::unique_ptr<Consumer> consumer;
  std::unique_ptr<Camera> camera;
  // Readers for XCDR2-only writers (Fast DDS 2.9 cannot announce XCDR2) and
  // writers for XCDR2-only readers (it sends them XCDR1, which they drop).
  // Not with DDS Security: that Cyclone participant would bypass it.
  std::unique_ptr<dds::Xcdr2Participant> xcdr2;
  if (config.xcdr2_readers && !config.dds.security.enabled() && (config.gate || config.consumer || config.camera)) {
    xcdr2 = std::make_unique<dds::Xcdr2Participant>(config.name, config.dds);
    participant.set_xcdr2_served(true, xcdr2->guid_prefix());
    participant.set_xcdr2_outlets(dds::xcdr2_outlets(participant, *xcdr2));
  }
  if (config.gate)
    gate = std::make_unique<Gate>(*config.gate, loader, participant, config.camera.has_value(), xcdr2.get());
  if (config.consumer) consumer = std::make_unique<Consumer>(*config.consumer, participant, xcdr2.get());
  if (config.camera) camera = std::make_unique<Camera>(*config.camera, loader, participant);
  // After the stages: the node's entry lists every endpoint they created.
  std::unique_ptr<dds::RosGraph> graph;
  if (config.ros_graph) {
    try {
      graph = std::make_unique<dds::RosGraph>(participant, config.name, dds::gid_size_for_distro(config.ros_distro));
      graph->publish();
    } catch (const std::runtime_error& e) {
      // Not being listed by `ros2 node list` does not stop the node (e.g. a
      // keystore made before confgate granted ros_discovery_info).
      std::fprintf(stderr, "confgate node: WARN: not in the ROS 2 graph: %s\n", e.what());
    }
  }

  const auto start = Clock::now();
  std::thread camera_thread;
  std::atomic<bool> camera_running{camera != nullptr};
  if (camera)
    camera_thread = std::thread([&] {
      camera->run(stop, config.duration_s);
      camera_running = false;
    });
  const double tick = gate ? std::min(gate->status_period(), 0.05) : 0.05;
  auto next_status = Clock::now();
  // A camera that waited for subscribers streams for its full duration after
  // that (but a camera thread stuck in a write, e.g. inside a same-process
  // gate's hung plugin, is not waited for beyond that).
  const double camera_grace = camera ? config.camera->wait_for_subscribers_s + 1.0 : 0.0;
  while (!stop && (config.duration_s <= 0 || since(start) < config.duration_s ||
                   (camera_running && since(start) < config.duration_s + camera_grace))) {
    std::this_thread::sleep_for(std::chrono::duration<double>(tick));
    if (consumer) consumer->tick();
    if (gate) gate->watch();
    if (gate && Clock::now() >= next_status) {
      gate->tick();
      next_status += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(gate->status_period()));
    }
  }
  bool stuck = false;
  if (camera_thread.joinable()) {
    for (int i = 0; i < 100 && camera_running; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    stuck = camera_running;
    if (stuck)
      camera_thread.detach();  // it cannot be joined; the process ends below
    else
      camera_thread.join();
  }
  if (gate && !stuck) gate->drain(1.0);

  nlohmann::ordered_json o;
  o["node"] = config.name;
  o["seconds"] = since(start);
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0) o["max_rss_mb"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  if (camera) o["camera"] = camera->report();
  if (gate) {
    o["gate"] = gate->report();
    o["gate_shard"] = gate->shard_report();
  }
  if (consumer) o["consumer"] = consumer->report();
  if (recorder) recorder->drain(2.0);  // the counts below include what was still queued
  if (recorder)
    o["record"] = {
        {"file", recorder->file().string()},
        {"messages", recorder->recorded()},
        {"failed", recorder->failed()},
        {"dropped", recorder->dropped()}};  // the queue was full: the disk did not keep up (commands never wait)
  if (const dds::ImpairmentCounters* c = participant.impairment_counters())
    o["impairment"] = {{"sent", c->sent.load()},
                       {"send_dropped", c->send_dropped.load()},
                       {"received", c->received.load()},
                       {"receive_dropped", c->receive_dropped.load()},
                       {"reordered", c->reordered.load()}};
  // Non-ASCII bytes that are not UTF-8 (a namespace, a plugin's message) are replaced, never thrown on.
  const std::string report = o.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  if (consumer) consumer->write_command_log();
  if (!config.report.empty()) {
    io::OutputFile w(config.report);
    w.stream() << report << "\n";
    w.commit();
  }
  if (stuck || (gate && gate->stuck_on_dds_thread())) {
    if (recorder) recorder->close();  // a complete file, even now
    // A plugin never returned on a DDS thread (isolation inline): tearing
    // down DDS would wait for it forever. The report is written; end here.
    std::fprintf(stderr, "confgate node: a plugin is still running on a DDS thread; exiting without DDS teardown\n");
    std::printf("%s\n", report.c_str());
    std::fflush(nullptr);
    tell_supervisor_finished();
    std::_Exit(0);
  }
  // The run is reported: a DDS teardown that hangs must not keep the
  // process (and a supervisor waiting for it) alive for ever.
  std::thread([] {
    std::this_thread::sleep_for(std::chrono::seconds(kTeardownLimitSeconds));
    std::fprintf(stderr, "confgate node: DDS teardown did not finish in %d s; exiting without it\n",
                 kTeardownLimitSeconds);
    std::fflush(nullptr);
    tell_supervisor_finished();
    std::_Exit(0);
  }).detach();
  // Endpoints first, so no sample reaches the recorder while it finishes the file.
  camera.reset();
  consumer.reset();
  gate.reset();
  if (recorder) recorder->close();
  return report;
}

}  // namespace confgate::node
