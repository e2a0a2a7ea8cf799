// confgate-bench latency | security: DDS performance measured between real
// processes on this machine (loopback only).
//
// latency: a pinger publishes detections and times the heading command that
//   comes back for each, in turn from a minimal Fast DDS ping-pong (the
//   floor: minimal_ping_pong.hpp), a raw echo through confgate's DDS layer
//   (same topics, QoS and payload, no decision) and a real gate node, per
//   transport; the ratios to the floor are the result.
// security: the same, a plain gate node against one with DDS Security.
// (fleet: fleet_bench.cpp.)
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench_processes.hpp"
#include "confgate/core/text.hpp"
#include "confgate/dds/endpoints.hpp"
#include "confgate/dds/keystore.hpp"
#include "confgate/dds/participant.hpp"
#include "confgate/node/wire_constants.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"
#include "confgate_msgs/msg/HeadingCommandPubSubTypes.h"
#include "dds_bench.hpp"
#include "minimal_ping_pong.hpp"

namespace confgate::bench {
namespace {
namespace fs = std::filesystem;
using confgate_msgs::msg::Detection;
using confgate_msgs::msg::DetectionPubSubType;
using confgate_msgs::msg::HeadingCommand;
using confgate_msgs::msg::HeadingCommandPubSubType;
using Clock = std::chrono::steady_clock;

// ------------------------------------------------------------- raw echo
std::atomic<bool> g_stop{false};
extern "C" void on_bench_echo_signal(int) { g_stop = true; }

void run_echo(int domain, const std::string& transport, const std::string& ns) {
  std::signal(SIGTERM, on_bench_echo_signal);
  std::signal(SIGINT, on_bench_echo_signal);
  dds::Participant p("bench-echo", loopback(domain, transport));
  dds::Writer<HeadingCommand, HeadingCommandPubSubType> out(p, dds::ros_topic(ns, "heading_command"),
                                                            dds::QosKind::kReliable, kReliable);
  // The same payload a gate sends: two proxy names and values, the policy name.
  HeadingCommand c;
  c.stream_id(ns);
  c.header().frame_id(ns + "/base_link");
  c.proxy_names({"area", "stability"});
  c.proxy_values({0.05, 0.1});
  c.policy("confgate/BoundedBlendHold");
  std::mutex m;
  dds::Reader<Detection, DetectionPubSubType> in(
      p, dds::ros_topic(ns, "detections"), dds::QosKind::kSensor, kSensor, [&](const Detection& d) {
        std::lock_guard lock(m);
        c.header().stamp(d.header().stamp());
        c.sequence_number(d.sequence_number());
        c.heading(d.prediction());
        c.prediction(d.prediction());
        (void)out.write(c);  // a refused echo is a lost round trip, timed as such
      });
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

// ------------------------------------------------------------- pinger
// One side of an A/B: a participant on its own domain that sends one
// detection and waits for its command (strict ping-pong, nothing queued).
class Pinger {
 public:
  Pinger(const dds::DdsSettings& settings, const std::string& ns)
      : p_("bench-pinger-" + std::to_string(settings.domain), settings),
        out_(p_, dds::ros_topic(ns, "detections"), dds::QosKind::kSensor, kSensor),
        in_(p_, dds::ros_topic(ns, "heading_command"), dds::QosKind::kReliable, kReliable,
            [this](const HeadingCommand& c) {
              std::lock_guard lock(m_);
              if (node::wire::answers_no_new_detection(c.reason()) || c.sequence_number() != waiting_) return;
              got_ = true;
              cv_.notify_one();
            }),
        ns_(ns) {}

  bool matched() {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    out_.get().get_publication_matched_status(s);
    return s.current_count > 0;
  }

  /// Round trip in ms, or NaN after a 200 ms timeout (best effort may drop).
  double once(std::uint64_t seq) {
    fill_detection(d_, ns_, seq);
    std::unique_lock lock(m_);
    waiting_ = seq;
    got_ = false;
    const auto t0 = Clock::now();
    if (!out_.write(d_)) return std::nan("");  // refused: no round trip to time
    if (!cv_.wait_for(lock, std::chrono::milliseconds(200), [this] { return got_; })) return std::nan("");
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }

 private:
  dds::Participant p_;
  dds::Writer<Detection, DetectionPubSubType> out_;
  std::mutex m_;
  std::condition_variable cv_;
  std::uint64_t waiting_ = 0;
  bool got_ = false;
  dds::Reader<HeadingCommand, HeadingCommandPubSubType> in_;
  std::string ns_;
  Detection d_;
};

// One peer the bench pings: how to tell it is matched and to time one round trip.
struct Side {
  std::string label;
  std::function<bool()> matched;
  std::function<double(std::uint64_t)> once;  // ms, NaN when no reply within 200 ms
  std::vector<double> rtt;
  std::size_t lost = 0;
};

// Each side against its own peer, in turn; the side that goes first rotates
// (the first ping after the idle gap pays the scheduler's wake-up, and that
// must not favour any side).
void round_robin(std::vector<Side>& sides, int samples, double rate) {
  for (int i = 0; i < 400; ++i) {
    bool all = true;
    for (auto& s : sides) all = all && s.matched();
    if (all) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // reliable readers matched too
  for (int i = 1; i <= 50; ++i)                                 // warm-up, not measured
    for (auto& s : sides) s.once(static_cast<std::uint64_t>(i));
  const auto gap = std::chrono::duration<double>(1.0 / rate);
  const std::size_t n = sides.size();
  for (int i = 51; i < 51 + samples; ++i) {
    for (std::size_t k = 0; k < n; ++k) {
      Side& s = sides[(static_cast<std::size_t>(i) + k) % n];
      const double x = s.once(static_cast<std::uint64_t>(i));
      std::isnan(x) ? ++s.lost : (s.rtt.push_back(x), 0u);
    }
    std::this_thread::sleep_for(gap);
  }
}

template <typename P>
Side side_of(std::string label, P& pinger) {
  Side s;
  s.label = std::move(label);
  s.matched = [&pinger] { return pinger.matched(); };
  s.once = [&pinger](std::uint64_t seq) { return pinger.once(seq); };
  return s;
}

struct LatencyOptions {
  int samples = 3000;
  double rate = 200.0;
  std::string transport = "both";
  std::string isolation = "auto";
  std::string out = "bench-output";
  int domain = -1;     // first of the 3 domains per transport; -1: picked by the process id
  std::string record;  // the gate node's recording (node.record); empty: none
};

void run_latency(const LatencyOptions& o) {
  fs::create_directories(o.out);
  const std::vector<std::string> transports =
      o.transport == "both" ? std::vector<std::string>{"udp", "udp+shm"} : std::vector<std::string>{o.transport};
  std::printf(
      "confgate-bench latency: %d round trips per peer, in turn: a minimal Fast DDS ping-pong, a raw echo "
      "through confgate's DDS layer and a gate node; transport %s, loopback\n",
      o.samples, o.transport.c_str());
  std::fflush(stdout);
  const int base = o.domain >= 0 ? o.domain : static_cast<int>(getpid() % 90) + 120;
  // Fast DDS 2.9 takes domain ids 0-232; each transport needs 3 from base on.
  if (base + 3 * static_cast<int>(transports.size()) - 1 > 232)
    throw std::invalid_argument("--domain " + std::to_string(base) + ": " + std::to_string(transports.size()) +
                                " transports need 3 domain ids each, beyond 232; give at most " +
                                std::to_string(233 - 3 * static_cast<int>(transports.size())));
  std::vector<pid_t> peers;
  std::vector<std::unique_ptr<MinimalPinger>> minimal;
  std::vector<std::unique_ptr<Pinger>> pingers;
  std::vector<Side> sides;
  for (std::size_t t = 0; t < transports.size(); ++t) {
    const std::string& tr = transports[t];
    const int d_min = base + static_cast<int>(3 * t), d_raw = d_min + 1, d_gate = d_min + 2;
    peers.push_back(spawn({self_binary(), "minimal-echo", "--domain", std::to_string(d_min), "--transport", tr},
                          fs::path(o.out) / ("minimal_echo_" + tr + ".log")));
    peers.push_back(spawn({self_binary(), "echo", "--domain", std::to_string(d_raw), "--transport", tr},
                          fs::path(o.out) / ("echo_" + tr + ".log")));
    const fs::path config = fs::path(o.out) / ("bench_gate_" + tr + ".yaml");
    std::ofstream(config) << "node:\n  name: bench-gate\n  domain: " << d_gate << "\n  transport: " << tr
                          << "\n  interfaces: [127.0.0.1]\n  duration_s: 0\n  gate:\n    namespaces: [bench]\n"
                          << "    status_period_s: 0.5\n    stale_timeout_s: 10\n    isolation: " << o.isolation
                          << "\n";
    if (!o.record.empty())
      std::ofstream(config, std::ios::app)
          << "  record: " << (fs::path(o.record) / ("bench_gate_" + tr + ".mcap")).string() << "\n";
    peers.push_back(spawn({confgate_cli(), "node", "--config", config.string(), "--quiet", "--no-supervisor"},
                          fs::path(o.out) / ("gate_" + tr + ".log")));
    minimal.push_back(std::make_unique<MinimalPinger>(d_min, tr));
    pingers.push_back(std::make_unique<Pinger>(loopback(d_raw, tr), "bench"));
    pingers.push_back(std::make_unique<Pinger>(loopback(d_gate, tr), "bench"));
    sides.push_back(side_of("minimal Fast DDS ping-pong, " + tr, *minimal.back()));
    sides.push_back(side_of("raw echo (confgate DDS layer), " + tr, *pingers[pingers.size() - 2]));
    sides.push_back(side_of("confgate gate node (isolation " + o.isolation + "), " + tr, *pingers.back()));
  }
  round_robin(sides, o.samples, o.rate);
  for (pid_t pid : peers) kill(pid, SIGTERM);
  for (pid_t pid : peers) waitpid(pid, nullptr, 0);
  std::string table =
      "| round trip detection -> command | p50 [ms] | p99 [ms] | replies | p50 / minimal ping-pong |\n"
      "|---|---|---|---|---|\n";
  char line[512];
  std::vector<double> gate_ratio, minimal_p50;
  for (std::size_t t = 0; t < transports.size(); ++t) {
    const double floor = quantile(sides[3 * t].rtt, 0.5);
    minimal_p50.push_back(floor);
    for (std::size_t k = 3 * t; k < 3 * t + 3; ++k) {
      const Side& s = sides[k];
      const double p50 = quantile(s.rtt, 0.5);
      std::snprintf(line, sizeof line, "| %s | %.4f | %.4f | %zu / %d | %.3f |\n", s.label.c_str(), p50,
                    quantile(s.rtt, 0.99), s.rtt.size(), o.samples, p50 / floor);
      table += line;
    }
    gate_ratio.push_back(quantile(sides[3 * t + 2].rtt, 0.5) / floor);
  }
  std::printf("%s", table.c_str());
  for (std::size_t t = 0; t < transports.size(); ++t)
    std::printf("gate / minimal ping-pong, %s: %.3f (target <= 1.2)\n", transports[t].c_str(), gate_ratio[t]);
  if (transports.size() == 2)
    std::printf("faster transport here (minimal ping-pong p50): %s\n",
                minimal_p50[0] <= minimal_p50[1] ? "udp" : "udp+shm (UDP + shared memory)");
  std::ofstream(fs::path(o.out) / "latency.md") << table;
}

// ------------------------------------------------------------- security
struct SecurityBenchOptions {
  int samples = 2000;
  double rate = 200.0;
  std::string out = "bench-output";
  int domain = -1;  // the plain gate's; the secure one's is the next; -1: picked by the process id
};

void run_security_bench(const SecurityBenchOptions& o) {
  fs::create_directories(o.out);
  const fs::path keystore = fs::absolute(fs::path(o.out) / "keystore");
  dds::create_keystore(
      keystore, {{"gate", {dds::Role::kGate}}, {"bench-pinger", {dds::Role::kCamera, dds::Role::kConsumer}}}, {});
  const int plain_domain = o.domain >= 0 ? o.domain : static_cast<int>(getpid() % 100) + 20;
  const int secure_domain = plain_domain + 1;
  std::printf(
      "confgate-bench security: %d alternating round trips through a plain and a secure gate node, loopback UDP\n",
      o.samples);
  std::fflush(stdout);
  // UDP on both sides: the comparison is about security, not shared memory.
  std::vector<pid_t> gates;
  for (const bool secure : {false, true}) {
    const fs::path config = fs::path(o.out) / (secure ? "secure_gate.yaml" : "plain_gate.yaml");
    std::ofstream(config) << "node:\n  name: gate\n  domain: " << (secure ? secure_domain : plain_domain)
                          << "\n  transport: udp\n  interfaces: [127.0.0.1]\n  duration_s: 0\n"
                          << (secure ? "  security: {keystore: " + keystore.string() + ", identity: gate}\n" : "")
                          << "  gate:\n    namespaces: [bench]\n    status_period_s: 0.5\n    stale_timeout_s: 10\n";
    gates.push_back(spawn({confgate_cli(), "node", "--config", config.string(), "--quiet", "--no-supervisor"},
                          fs::path(o.out) / (secure ? "secure_gate.log" : "plain_gate.log")));
  }
  dds::DdsSettings plain = loopback(plain_domain, "udp"), secure = loopback(secure_domain, "udp");
  secure.security = {keystore, "bench-pinger"};
  std::vector<Side> sides;
  {
    Pinger a(plain, "bench"), b(secure, "bench");
    sides.push_back(side_of("plain", a));
    sides.push_back(side_of("secure", b));
    round_robin(sides, o.samples, o.rate);
  }
  for (pid_t g : gates) kill(g, SIGTERM);
  for (pid_t g : gates) waitpid(g, nullptr, 0);
  struct {
    std::vector<double> a, b;
  } r{sides[0].rtt, sides[1].rtt};
  const double p50 = quantile(r.a, 0.5), p99 = quantile(r.a, 0.99), s50 = quantile(r.b, 0.5), s99 = quantile(r.b, 0.99);
  char b[1024];
  std::snprintf(b, sizeof b,
                "| round trip detection -> gate -> command | p50 [ms] | p99 [ms] | replies |\n|---|---|---|---|\n"
                "| plain (no DDS Security) | %.4f | %.4f | %zu / %d |\n"
                "| secure (PKI-DH, access control, AES-GCM) | %.4f | %.4f | %zu / %d |\n"
                "| security adds | %+.1f%% (%+.1f us) | %+.1f%% | |\n",
                p50, p99, r.a.size(), o.samples, s50, s99, r.b.size(), o.samples, 100.0 * (s50 / p50 - 1.0),
                1e3 * (s50 - p50), 100.0 * (s99 / p99 - 1.0));
  std::printf("%s", b);
  std::ofstream(fs::path(o.out) / "security.md") << b;
}

}  // namespace

void add_dds_bench_commands(CLI::App& app) {
  CLI::App* cmd = &app;
  cmd->require_subcommand(1);
  auto lo = std::make_shared<LatencyOptions>();
  CLI::App* lat =
      cmd->add_subcommand("latency", "Round trip through a gate node vs a raw echo and a minimal Fast DDS ping-pong");
  lat->add_option("--samples", lo->samples, "detections per run")->capture_default_str();
  lat->add_option("--rate", lo->rate, "detections per second")->capture_default_str();
  lat->add_option("--transport", lo->transport, "udp, udp+shm (UDP + shared memory) or both")
      ->transform(transport_option("both"))
      ->capture_default_str();
  lat->add_option("--isolation", lo->isolation,
                  "the gate's plugin isolation: auto (inline for its one namespace), thread or inline")
      ->check(CLI::IsMember({"auto", "thread", "inline"}))
      ->capture_default_str();
  lat->add_option("--out", lo->out, "output directory")->capture_default_str();
  lat->add_option("--domain", lo->domain, "first DDS domain id (3 per transport; default: from the process id)")
      ->check(CLI::Range(0, 232 - 2));
  lat->add_option("--record", lo->record,
                  "a directory: the gate node records to it (node.record), e.g. a full disk to show the recorder "
                  "costs the command path nothing");
  lat->callback([lo] { run_latency(*lo); });
  auto so = std::make_shared<SecurityBenchOptions>();
  CLI::App* sec = cmd->add_subcommand("security", "Round trip through a secure gate node vs a plain one");
  sec->add_option("--samples", so->samples, "detections per side")->capture_default_str();
  sec->add_option("--rate", so->rate, "detections per second")->capture_default_str();
  sec->add_option("--out", so->out, "output directory")->capture_default_str();
  sec->add_option("--domain", so->domain,
                  "the plain gate's DDS domain id, the secure one's the next (default: from the process id)")
      ->check(CLI::Range(0, 231));
  sec->callback([so] { run_security_bench(*so); });
  auto domain = std::make_shared<int>(0);
  auto transport = std::make_shared<std::string>("udp+shm");
  CLI::App* echo = cmd->add_subcommand("echo", "(internal) raw echo peer for `confgate-bench latency`");
  echo->group("");
  echo->add_option("--domain", *domain);
  echo->add_option("--transport", *transport);
  echo->callback([domain, transport] { run_echo(*domain, *transport, "bench"); });
  CLI::App* minimal =
      cmd->add_subcommand("minimal-echo", "(internal) minimal Fast DDS echo for `confgate-bench latency`");
  minimal->group("");
  minimal->add_option("--domain", *domain);
  minimal->add_option("--transport", *transport);
  minimal->callback([domain, transport] { run_minimal_echo(*domain, *transport); });
}

}  // namespace confgate::bench
