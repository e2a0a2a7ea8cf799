// confgate-bench fleet: N UAV-UGV pairs at R Hz each through G gate
// processes (a sharded gate), driven by load generator processes of their
// own, so the measured gates share the machine with the load as a real
// fleet would not, but never share a process with it.
//
//   parent ── spawns G `confgate node` gates (shard {index: g, count: G})
//          └─ spawns L `confgate-bench fleet-load` generators (every L-th pair)
//   each generator: matches its pairs, says ready, waits for "go", sends a
//   detection per pair and period (pairs spread over the period, as
//   independent cameras would be), times each command back, writes its
//   counts and round trips.
//   parent: gate CPU from /proc between go and the generators' end, peak
//   RSS, detections handled from the gates' reports.
#include "fleet_bench.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_processes.hpp"
#include "confgate/dds/endpoints.hpp"
#include "confgate/node/wire_constants.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"
#include "confgate_msgs/msg/HeadingCommandPubSubTypes.h"

namespace confgate::bench {
namespace {
namespace fs = std::filesystem;
using confgate_msgs::msg::Detection;
using confgate_msgs::msg::DetectionPubSubType;
using confgate_msgs::msg::HeadingCommand;
using confgate_msgs::msg::HeadingCommandPubSubType;
using Clock = std::chrono::steady_clock;

std::string pair_name(int i) { return "pair" + std::to_string(i); }
double wall_now() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }
void sleep_until_wall(double t) {
  const double dt = t - wall_now();
  if (dt > 0) std::this_thread::sleep_for(std::chrono::duration<double>(dt));
}

// ------------------------------------------------------------- load generator
struct LoadOptions {
  int domain = 0;
  std::string transport = "udp";
  bool offer_deadlines = true;
  int pairs = 0, index = 0, count = 1;  // this generator: pairs index, index + count, ...
  double rate = 30.0, seconds = 10.0;
  std::string dir;  // ready_<index>, go, load_<index>.json, rtt_<index>.bin
};

struct LoadPair {
  std::string ns;
  Detection detection;
  std::unique_ptr<dds::Writer<Detection, DetectionPubSubType>> out;
  std::unique_ptr<dds::Reader<HeadingCommand, HeadingCommandPubSubType>> in;
  // Send times by sequence number modulo the ring: commands come back within
  // a few periods, far less than the ring's 8.5 s at 30 Hz.
  std::array<std::atomic<std::int64_t>, 256> sent_at_ns{};
  std::atomic<std::uint64_t> answered{0}, late{0};
  std::mutex rtt_mutex;
  std::vector<float> rtt_ms;
};

double own_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto secs = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return secs(u.ru_utime) + secs(u.ru_stime);
}

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

void run_load(const LoadOptions& o) {
  dds::DdsSettings settings = loopback(o.domain, o.transport);
  settings.offer_deadlines = o.offer_deadlines;
  dds::Participant p("fleet-load-" + std::to_string(o.index), settings);
  std::vector<std::unique_ptr<LoadPair>> pairs;
  const auto expected = static_cast<std::size_t>(o.rate * o.seconds) + 16;
  // Command readers on a port per 32 pairs, as a gate's inputs (Participant::reserve_receive_port).
  dds::QosTiming command_timing = kReliable;
  for (int i = o.index; i < o.pairs; i += o.count) {
    if (pairs.size() % 32 == 0) {
      const dds::Participant::ReceivePort port = p.reserve_receive_port();
      command_timing.unicast_port = port.port;
      command_timing.unicast_addresses = port.addresses;
    }
    auto pr = std::make_unique<LoadPair>();
    LoadPair* raw = pr.get();
    raw->ns = pair_name(i);
    raw->rtt_ms.reserve(expected);
    raw->out = std::make_unique<dds::Writer<Detection, DetectionPubSubType>>(p, dds::ros_topic(raw->ns, "detections"),
                                                                             dds::QosKind::kSensor, kSensor);
    raw->in = std::make_unique<dds::Reader<HeadingCommand, HeadingCommandPubSubType>>(
        p, dds::ros_topic(raw->ns, "heading_command"), dds::QosKind::kReliable, command_timing,
        [raw](const HeadingCommand& c) {
          const std::int64_t now = steady_ns();
          if (node::wire::answers_no_new_detection(c.reason())) return;  // stale and timeout HOLDs: no detection
          const std::int64_t sent = raw->sent_at_ns[c.sequence_number() % 256].exchange(0);
          if (sent == 0) {
            // A stream that stopped is escalated to SAFE under its last sequence number: no answer.
            if (c.reason() != node::wire::k::REASON_ESCALATED) ++raw->late;  // answered after 256 periods, or twice
            return;
          }
          ++raw->answered;
          std::lock_guard lock(raw->rtt_mutex);
          if (raw->rtt_ms.size() < raw->rtt_ms.capacity())
            raw->rtt_ms.push_back(static_cast<float>(static_cast<double>(now - sent) * 1e-6));
        });
    pairs.push_back(std::move(pr));
  }
  // Matched both ways: our writers see a gate reader, our readers a gate writer.
  const auto matched = [&] {
    for (auto& pr : pairs) {
      eprosima::fastdds::dds::PublicationMatchedStatus s;
      pr->out->get().get_publication_matched_status(s);
      if (s.current_count == 0 || pr->in->matched_writers() == 0) return false;
    }
    return true;
  };
  const auto match_deadline = Clock::now() + std::chrono::seconds(180);
  while (!matched() && Clock::now() < match_deadline) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const bool all_matched = matched();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the gates' readers see our writers too
  std::ofstream(fs::path(o.dir) / ("ready_" + std::to_string(o.index))) << (all_matched ? "matched\n" : "timeout\n");
  double start = 0;
  while (start == 0) {
    std::ifstream go(fs::path(o.dir) / "go");
    if (!(go >> start)) start = 0;
    if (start == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  sleep_until_wall(start);
  const double cpu_at_start = own_cpu_seconds();
  // Pair k of n sends at phase k / n of each period.
  const auto t0 = Clock::now();
  const double period = 1.0 / o.rate;
  const auto frames = static_cast<std::uint64_t>(std::llround(o.rate * o.seconds));
  std::uint64_t sent = 0;
  const std::size_t n = pairs.size();
  for (std::uint64_t frame = 1; frame <= frames; ++frame) {
    for (std::size_t k = 0; k < n; ++k) {
      const double due = (static_cast<double>(frame - 1) + static_cast<double>(k) / static_cast<double>(n)) * period;
      const auto due_at = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(due));
      if (due_at > Clock::now() + std::chrono::microseconds(200)) std::this_thread::sleep_until(due_at);
      LoadPair& pr = *pairs[k];
      fill_detection(pr.detection, pr.ns, frame);
      pr.sent_at_ns[frame % 256] = steady_ns();
      if (!pr.out->write(pr.detection)) continue;  // refused by DDS: not sent, so never counted lost
      ++sent;
    }
  }
  const double load_cpu = own_cpu_seconds() - cpu_at_start;
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the last commands come back
  std::uint64_t answered = 0, late = 0;
  std::ofstream rtt(fs::path(o.dir) / ("rtt_" + std::to_string(o.index) + ".bin"), std::ios::binary);
  for (auto& pr : pairs) {
    answered += pr->answered;
    late += pr->late;
    std::lock_guard lock(pr->rtt_mutex);
    rtt.write(reinterpret_cast<const char*>(pr->rtt_ms.data()),
              static_cast<std::streamsize>(pr->rtt_ms.size() * sizeof(float)));
  }
  nlohmann::json j;
  j["pairs"] = n;
  j["matched"] = all_matched;
  j["sent"] = sent;
  j["answered"] = answered;
  j["late"] = late;
  j["seconds"] = std::chrono::duration<double>(Clock::now() - t0).count();
  j["cpu_seconds"] = load_cpu;  // while sending
  std::ofstream(fs::path(o.dir) / ("load_" + std::to_string(o.index) + ".json")) << j.dump() << "\n";
}

// ------------------------------------------------------------- raw echo
// The floor under the gate's CPU per detection: the same DDS layer, types,
// topics, QoS and receive-port groups as a gate of the same shard, answering
// each detection with a command and nothing else (no validation, plugins,
// status or watchdog).
struct EchoOptions {
  int domain = 0;
  std::string transport = "udp";
  bool offer_deadlines = true;
  double nack_suppression_s = 0.0;
  int pairs = 0, index = 0, count = 1;  // this echo: pairs index, index + count, ...
  std::string report;                   // JSON with "handled", written when stopped
};

std::atomic<bool> g_echo_stop{false};
extern "C" void on_fleet_echo_signal(int) { g_echo_stop = true; }

struct EchoPair {
  std::mutex m;
  HeadingCommand command;
  std::unique_ptr<dds::Writer<HeadingCommand, HeadingCommandPubSubType>> out;
  std::unique_ptr<dds::Reader<Detection, DetectionPubSubType>> in;
};

void run_fleet_echo(const EchoOptions& o) {
  std::signal(SIGTERM, on_fleet_echo_signal);
  std::signal(SIGINT, on_fleet_echo_signal);
  dds::DdsSettings settings = loopback(o.domain, o.transport);
  settings.offer_deadlines = o.offer_deadlines;
  settings.nack_suppression_s = o.nack_suppression_s;
  dds::Participant p("fleet-echo-" + std::to_string(o.index), settings);
  std::atomic<std::uint64_t> handled{0};
  std::vector<std::unique_ptr<EchoPair>> pairs;
  dds::QosTiming input_timing = kSensor;
  for (int i = o.index; i < o.pairs; i += o.count) {
    if (pairs.size() % 32 == 0) {  // as a gate's inputs (node.gate.namespaces_per_receive_port)
      const dds::Participant::ReceivePort port = p.reserve_receive_port();
      input_timing.unicast_port = port.port;
      input_timing.unicast_addresses = port.addresses;
    }
    auto pr = std::make_unique<EchoPair>();
    EchoPair* raw = pr.get();
    const std::string ns = pair_name(i);
    raw->command.stream_id(ns);
    raw->command.header().frame_id(ns + "/base_link");
    raw->command.proxy_names({"area", "stability"});  // a gate's payload: two proxies and the policy
    raw->command.proxy_values({0.05, 0.1});
    raw->command.policy("confgate/BoundedBlendHold");
    raw->out = std::make_unique<dds::Writer<HeadingCommand, HeadingCommandPubSubType>>(
        p, dds::ros_topic(ns, "heading_command"), dds::QosKind::kReliable, kReliable);
    raw->in = std::make_unique<dds::Reader<Detection, DetectionPubSubType>>(
        p, dds::ros_topic(ns, "detections"), dds::QosKind::kSensor, input_timing, [raw, &handled](const Detection& d) {
          std::lock_guard lock(raw->m);
          raw->command.header().stamp(d.header().stamp());
          raw->command.sequence_number(d.sequence_number());
          raw->command.heading(d.prediction());
          raw->command.prediction(d.prediction());
          (void)raw->out->write(raw->command);  // a refused command is a lost one, counted by the load
          ++handled;
        });
    pairs.push_back(std::move(pr));
  }
  while (!g_echo_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  nlohmann::json j;
  j["handled"] = handled.load();
  std::ofstream(o.report) << j.dump() << "\n";
}

// ------------------------------------------------------------- the run
struct FleetOptions {
  int pairs = 200;
  int gates = 1;
  int loaders = 0;  // 0: one per 250 pairs
  int workers = 0;  // gate pool threads, 0 = the gate's default
  double rate = 30.0;
  double seconds = 10.0;
  std::string transport = "udp";
  bool offer_deadlines = true;    // node.offer_deadlines of the gates, and the generators' writers alike
  double nack_suppression_s = 0;  // node.nack_suppression_s of the gates (and the echoes)
  std::string load = "cyclone";   // the generators' DDS: cyclone (cyclone_load.c) or fastdds (run_load)
  std::string out = "bench-output";
  int domain = -1;   // -1: picked by the process id
  bool echo = true;  // then the same load through raw echoes: the CPU-per-detection floor
};

void write_gate_config(const fs::path& file, const FleetOptions& o, int domain, int shard) {
  std::ofstream f(file);
  f << "node:\n  name: fleet-gate-" << shard << "\n  domain: " << domain << "\n  transport: " << o.transport
    << "\n  offer_deadlines: " << (o.offer_deadlines ? "true" : "false")
    << "\n  nack_suppression_s: " << o.nack_suppression_s
    << "\n  interfaces: [127.0.0.1]\n  duration_s: 0\n  report: fleet_gate_" << shard
    << ".json\n  gate:\n    namespaces: [";
  for (int i = 0; i < o.pairs; ++i) f << (i ? ", " : "") << pair_name(i);
  f << "]\n";
  if (o.gates > 1) f << "    shard: {index: " << shard << ", count: " << o.gates << "}\n";
  if (o.workers > 0) f << "    workers: " << o.workers << "\n";
}

bool wait_for_files(const fs::path& dir, const std::string& prefix, int count, double timeout_s,
                    const std::vector<pid_t>& alive) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    int found = 0;
    for (int i = 0; i < count; ++i) found += fs::exists(dir / (prefix + std::to_string(i)));
    if (found == count) return true;
    for (pid_t pid : alive)
      if (waitpid(pid, nullptr, WNOHANG) == pid) return false;  // a process ended early: see its log
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// What one phase measured: the responders are the gates, or raw echoes.
struct PhaseResult {
  std::uint64_t sent = 0, answered = 0, late = 0, handled = 0, rejected = 0;
  std::size_t namespaces = 0;
  double discovery_s = 0, cpu = 0, idle_cpu = 0, idle_window = 2.0, rss_total = 0, load_cpu = 0;
  std::vector<double> rtts;
  // CPU per detection beyond idle [us]; NaN without detections.
  double us_per_detection(double window) const {
    return handled ? 1e6 * (cpu - idle_cpu / idle_window * window) / double(handled) : NAN;
  }
};

PhaseResult run_phase(const FleetOptions& o, const fs::path& dir, int domain, int loaders, bool echo) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name == "go" || name.rfind("ready_", 0) == 0 || name.rfind("load_", 0) == 0 || name.rfind("rtt_", 0) == 0 ||
        name.rfind("fleet_echo_", 0) == 0)
      fs::remove(e.path());
  }
  std::vector<pid_t> gates, loads;
  for (int g = 0; g < o.gates; ++g) {
    if (echo) {
      gates.push_back(spawn({self_binary(), "fleet-echo", "--domain", std::to_string(domain), "--transport",
                             o.transport, "--offer-deadlines", o.offer_deadlines ? "true" : "false",
                             "--nack-suppression-s", std::to_string(o.nack_suppression_s), "--pairs",
                             std::to_string(o.pairs), "--index", std::to_string(g), "--count", std::to_string(o.gates),
                             "--report", (dir / ("fleet_echo_" + std::to_string(g) + ".json")).string()},
                            dir / ("fleet_echo_" + std::to_string(g) + ".log")));
      continue;
    }
    const fs::path config = dir / ("fleet_gate_" + std::to_string(g) + ".yaml");
    write_gate_config(config, o, domain, g);
    gates.push_back(spawn({confgate_cli(), "node", "--config", config.string(), "--quiet", "--no-supervisor"},
                          dir / ("fleet_gate_" + std::to_string(g) + ".log")));
  }
  const std::string cyclone_load = (fs::path(self_binary()).parent_path() / "confgate-bench-cyclone-load").string();
  for (int l = 0; l < loaders; ++l)
    if (o.load == "cyclone")
      loads.push_back(spawn(
          {cyclone_load, std::to_string(domain), std::to_string(o.pairs), std::to_string(l), std::to_string(loaders),
           std::to_string(o.rate), std::to_string(o.seconds), dir.string(), o.offer_deadlines ? "true" : "false"},
          dir / ("fleet_load_" + std::to_string(l) + ".log")));
    else
      loads.push_back(spawn({self_binary(),
                             "fleet-load",
                             "--domain",
                             std::to_string(domain),
                             "--transport",
                             o.transport,
                             "--offer-deadlines",
                             o.offer_deadlines ? "true" : "false",
                             "--pairs",
                             std::to_string(o.pairs),
                             "--index",
                             std::to_string(l),
                             "--count",
                             std::to_string(loaders),
                             "--rate",
                             std::to_string(o.rate),
                             "--seconds",
                             std::to_string(o.seconds),
                             "--dir",
                             dir.string()},
                            dir / ("fleet_load_" + std::to_string(l) + ".log")));
  std::vector<pid_t> everyone = gates;
  everyone.insert(everyone.end(), loads.begin(), loads.end());
  const auto discovery_start = Clock::now();
  const bool ready = wait_for_files(dir, "ready_", loaders, 240.0, everyone);
  PhaseResult r;
  r.discovery_s = std::chrono::duration<double>(Clock::now() - discovery_start).count();
  const auto stop_all = [&] {
    for (pid_t pid : everyone) kill(pid, SIGTERM);
    for (pid_t pid : everyone) waitpid(pid, nullptr, 0);
  };
  if (!ready) {
    stop_all();
    throw std::runtime_error(std::string("the fleet") + (echo ? " of raw echoes" : "") +
                             " did not come up within 240 s: see " + dir.string() + "/fleet_*.log");
  }
  // Idle gate CPU first (status, heartbeats): what the fleet costs at rest.
  std::vector<double> cpu_idle0, cpu0, cpu1, rss;
  for (pid_t g : gates) cpu_idle0.push_back(process_cpu_seconds(g));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  for (pid_t g : gates) cpu0.push_back(process_cpu_seconds(g));
  std::vector<double> cpu_idle1 = cpu0;
  const double start = wall_now() + 0.5;
  {
    std::ofstream go(dir / "go.tmp");
    go.precision(17);
    go << start << "\n";
  }
  fs::rename(dir / "go.tmp", dir / "go");
  // CPU over the sending window only (the load's tail adds nothing to decide).
  sleep_until_wall(start);
  for (std::size_t g = 0; g < gates.size(); ++g) cpu0[g] = process_cpu_seconds(gates[g]);
  sleep_until_wall(start + o.seconds);
  for (pid_t g : gates) cpu1.push_back(process_cpu_seconds(g));
  for (pid_t l : loads) waitpid(l, nullptr, 0);
  for (pid_t g : gates) rss.push_back(process_peak_rss_mb(g));
  for (pid_t g : gates) kill(g, SIGTERM);
  for (pid_t g : gates) waitpid(g, nullptr, 0);

  for (int l = 0; l < loaders; ++l) {
    std::ifstream f(dir / ("load_" + std::to_string(l) + ".json"));
    const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
    if (j.is_discarded()) throw std::runtime_error("load generator " + std::to_string(l) + " wrote no result");
    r.sent += j.value("sent", std::uint64_t{0});
    r.answered += j.value("answered", std::uint64_t{0});
    r.late += j.value("late", std::uint64_t{0});
    r.load_cpu += j.value("cpu_seconds", 0.0);
    std::ifstream rtt(dir / ("rtt_" + std::to_string(l) + ".bin"), std::ios::binary);
    float v;
    while (rtt.read(reinterpret_cast<char*>(&v), sizeof v)) r.rtts.push_back(v);
  }
  for (int g = 0; g < o.gates; ++g) {
    std::ifstream f(dir / ((echo ? "fleet_echo_" : "fleet_gate_") + std::to_string(g) + ".json"));
    const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
    if (j.is_discarded()) continue;
    if (echo) {
      r.handled += j.value("handled", std::uint64_t{0});
      continue;
    }
    if (!j.contains("gate")) continue;
    for (const auto& stream : j["gate"]) {
      r.handled += stream.value("received", std::uint64_t{0});
      r.rejected += stream.value("rejected", std::uint64_t{0});
    }
    r.namespaces += j.value("gate_shard", nlohmann::json::object()).value("namespaces", std::size_t{0});
  }
  for (std::size_t g = 0; g < gates.size(); ++g) {
    r.cpu += cpu1[g] - cpu0[g];
    r.idle_cpu += cpu_idle1[g] - cpu_idle0[g];
    r.rss_total += rss[g];
  }
  return r;
}

void run_fleet(const FleetOptions& o) {
  if (o.pairs < 1 || o.gates < 1 || o.gates > o.pairs) throw std::invalid_argument("need 1 <= --gates <= --pairs");
  const fs::path dir = fs::absolute(o.out);
  fs::create_directories(dir);
  const int loaders = o.loaders > 0 ? o.loaders : std::max(1, (o.pairs + 249) / 250);
  const int domain = o.domain >= 0 ? o.domain : static_cast<int>(getpid() % 100) + 20;
  std::printf(
      "confgate-bench fleet: %d UAV-UGV pairs at %.0f Hz for %.0f s through %d gate process%s, load from %d "
      "%s process%s, transport %s, %s, NACK suppression %g s\n",
      o.pairs, o.rate, o.seconds, o.gates, o.gates > 1 ? "es" : "", loaders,
      o.load == "cyclone" ? "Cyclone DDS" : "Fast DDS", loaders > 1 ? "es" : "", o.transport.c_str(),
      o.offer_deadlines ? "writers offer deadlines" : "no deadlines offered", o.nack_suppression_s);
  std::fflush(stdout);
  const PhaseResult r = run_phase(o, dir, domain, loaders, false);
  const double window = o.seconds;
  const std::uint64_t sent = r.sent, answered = r.answered, late = r.late, handled = r.handled;
  const double cpu = r.cpu, idle_cpu = r.idle_cpu, idle_window = r.idle_window, rss_total = r.rss_total;
  const long long lost = static_cast<long long>(sent) - static_cast<long long>(answered);
  const double cpu_percent = 100.0 * cpu / window;
  const double p50 = quantile(r.rtts, 0.5), p99 = quantile(r.rtts, 0.99);
  const double us_per_detection = r.us_per_detection(window);
  char b[2048];
  std::snprintf(b, sizeof b,
                "| fleet | value |\n|---|---|\n"
                "| pairs x rate | %d x %.0f Hz for %.0f s (discovery took %.1f s) |\n"
                "| gate processes (shards) / namespaces gated | %d / %zu |\n"
                "| detections sent / handled by the gates | %llu / %llu |\n"
                "| commands answered / lost (sent - answered) | %llu / %lld |\n"
                "| rejected by the gates (queue full) / answered late | %llu / %llu |\n"
                "| round trip p50 / p99 | %.3f / %.3f ms |\n"
                "| gate CPU | %.1f%% of one core (%.1f%% idle, %.1f us per detection beyond idle) |\n"
                "| gate peak RSS | %.1f MB (%.3f MB per pair) |\n"
                "| load generators' CPU | %.1f%% of one core |\n",
                o.pairs, o.rate, o.seconds, r.discovery_s, o.gates, r.namespaces, static_cast<unsigned long long>(sent),
                static_cast<unsigned long long>(handled), static_cast<unsigned long long>(answered), lost,
                static_cast<unsigned long long>(r.rejected), static_cast<unsigned long long>(late), p50, p99,
                cpu_percent, 100.0 * idle_cpu / idle_window, us_per_detection, rss_total, rss_total / o.pairs,
                100.0 * r.load_cpu / window);
  std::string table = b;
  if (o.echo) {
    // The same load again, answered by raw echoes in as many processes: the DDS stack's own cost.
    std::printf("%s(then the same load through %d raw echo process%s)\n", table.c_str(), o.gates,
                o.gates > 1 ? "es" : "");
    std::fflush(stdout);
    const PhaseResult e = run_phase(o, dir, domain, loaders, true);
    const double echo_us = e.us_per_detection(window);
    std::snprintf(b, sizeof b,
                  "| raw echo (same DDS layer and types, no gating): lost / CPU per detection beyond idle | %lld / "
                  "%.1f us |\n"
                  "| gate / raw echo, CPU per detection | %.2f |\n",
                  static_cast<long long>(e.sent) - static_cast<long long>(e.answered), echo_us,
                  us_per_detection / echo_us);
    std::printf("%s", b);
    table += b;
    std::printf("cpu_per_detection: gate_us=%.1f echo_us=%.1f ratio=%.2f\n", us_per_detection, echo_us,
                us_per_detection / echo_us);
  } else {
    std::printf("%s", b);
  }
  std::ofstream(dir / "fleet.md") << table;
  std::printf(
      "pairs=%d gates=%d sent=%llu handled=%llu lost=%lld p50_ms=%.3f p99_ms=%.3f gate_cpu_percent=%.1f "
      "rss_mb=%.1f\n",
      o.pairs, o.gates, static_cast<unsigned long long>(sent), static_cast<unsigned long long>(handled), lost, p50, p99,
      cpu_percent, rss_total);
}

}  // namespace

void add_fleet_bench_commands(CLI::App& app) {
  auto fo = std::make_shared<FleetOptions>();
  CLI::App* fleet = app.add_subcommand("fleet", "Many UAV-UGV pairs through one gate process or a sharded gate");
  fleet->add_option("--pairs", fo->pairs, "UAV-UGV pairs (namespaces)")->capture_default_str();
  fleet->add_option("--gates", fo->gates, "gate processes; each gates every G-th namespace")->capture_default_str();
  fleet->add_option("--loaders", fo->loaders, "load generator processes (0: one per 250 pairs)")->capture_default_str();
  fleet->add_option("--workers", fo->workers, "worker threads per gate (0: the gate's default, one per core)")
      ->capture_default_str();
  fleet->add_option("--rate", fo->rate, "Hz per pair")->capture_default_str();
  fleet->add_option("--seconds", fo->seconds, "measured duration")->capture_default_str();
  fleet->add_option("--transport", fo->transport, "udp or udp+shm (UDP + shared memory)")
      ->transform(transport_option())
      ->capture_default_str();
  fleet
      ->add_option("--offer-deadlines", fo->offer_deadlines,
                   "writers offer a deadline (node.offer_deadlines; false: cheaper, see the README)")
      ->capture_default_str();
  fleet
      ->add_option("--nack-suppression-s", fo->nack_suppression_s,
                   "the gates' reliable writers repair no sooner than this after a send (node.nack_suppression_s)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  fleet
      ->add_option("--load", fo->load,
                   "the load generators' DDS: cyclone (stock rclcpp QoS, cheaper per detection here) or fastdds")
      ->check(CLI::IsMember({"cyclone", "fastdds"}))
      ->capture_default_str();
  fleet->add_option("--out", fo->out, "output directory")->capture_default_str();
  fleet->add_option("--domain", fo->domain, "DDS domain id (default: from the process id)")->check(CLI::Range(0, 232));
  fleet
      ->add_option("--echo", fo->echo,
                   "then run the same load through raw echoes (same DDS layer and types, no gating) and print the "
                   "gate's CPU per detection as a ratio to theirs")
      ->capture_default_str();
  fleet->callback([fo] { run_fleet(*fo); });

  auto lo = std::make_shared<LoadOptions>();
  CLI::App* load = app.add_subcommand("fleet-load", "(internal) a load generator process of `confgate-bench fleet`");
  load->group("");
  load->add_option("--domain", lo->domain)->required();
  load->add_option("--transport", lo->transport);
  load->add_option("--offer-deadlines", lo->offer_deadlines);
  load->add_option("--pairs", lo->pairs)->required();
  load->add_option("--index", lo->index);
  load->add_option("--count", lo->count);
  load->add_option("--rate", lo->rate);
  load->add_option("--seconds", lo->seconds);
  load->add_option("--dir", lo->dir)->required();
  load->callback([lo] { run_load(*lo); });

  auto eo = std::make_shared<EchoOptions>();
  CLI::App* echo = app.add_subcommand("fleet-echo", "(internal) a raw echo process of `confgate-bench fleet`");
  echo->group("");
  echo->add_option("--domain", eo->domain)->required();
  echo->add_option("--transport", eo->transport);
  echo->add_option("--offer-deadlines", eo->offer_deadlines);
  echo->add_option("--nack-suppression-s", eo->nack_suppression_s);
  echo->add_option("--pairs", eo->pairs)->required();
  echo->add_option("--index", eo->index);
  echo->add_option("--count", eo->count);
  echo->add_option("--report", eo->report)->required();
  echo->callback([eo] { run_fleet_echo(*eo); });
}

}  // namespace confgate::bench
