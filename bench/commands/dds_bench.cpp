// confgate-bench latency | fleet | security: DDS performance measured between real
// processes on this machine (loopback only).
//
// latency: a pinger publishes detections and times the heading command that
//   comes back for each, first from a raw echo (same topics, QoS and payload,
//   no decision) and then from a real gate node; the difference is what the
//   gate adds.
// security: the same A/B, a plain gate node against one with DDS Security.
// fleet: one gate process serving N namespaces at R Hz each; reports lost
//   commands on the reliable topic, p99 latency and the gate's CPU use.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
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
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "confgate/core/text.hpp"
#include "confgate/dds/endpoints.hpp"
#include "confgate/dds/keystore.hpp"
#include "confgate/dds/participant.hpp"
#include "confgate/node/wire_constants.hpp"
#include "confgate_msgs/msg/DetectionPubSubTypes.h"
#include "confgate_msgs/msg/HeadingCommandPubSubTypes.h"
#include "dds_bench.hpp"

extern char** environ;

namespace confgate::bench {
namespace {
namespace fs = std::filesystem;
using confgate_msgs::msg::Detection;
using confgate_msgs::msg::DetectionPubSubType;
using confgate_msgs::msg::HeadingCommand;
using confgate_msgs::msg::HeadingCommandPubSubType;
using Clock = std::chrono::steady_clock;

const dds::QosTiming kSensor{0.5, 1.0}, kReliable{0.5, 1.0};

dds::DdsSettings loopback(int domain, const std::string& transport) {
  dds::DdsSettings s;
  s.domain = domain;
  s.transport = transport;
  s.interfaces = {"127.0.0.1"};
  return s;
}

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, copy[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error(std::string("cannot start a benchmark process: ") + std::strerror(rc));
  return pid;
}

std::string self() { return fs::read_symlink("/proc/self/exe").string(); }
// The product CLI, installed beside this tool: it runs the gate nodes measured here.
std::string confgate_cli() { return (fs::path(self()).parent_path() / "confgate").string(); }

double pct(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

void fill_detection(Detection& d, const std::string& ns, std::uint64_t seq) {
  // Capture time: a gate rejects detections older than max_sample_age_s (a stamp of 0 is decades old).
  const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  d.header().stamp().sec(static_cast<std::int32_t>(std::floor(now)));
  d.header().stamp().nanosec(static_cast<std::uint32_t>((now - std::floor(now)) * 1e9));
  d.stream_id(ns);
  d.header().frame_id(ns + "/camera");
  d.sequence_number(seq);
  d.cx(0.5 + 0.05 * std::sin(static_cast<double>(seq) / 20.0));
  d.cy(0.5);
  d.area(0.05);
  d.aspect_ratio(0.8);
  d.score(0.9);
  d.image_width(640);
  d.image_height(640);
  d.prediction(90.0 + std::sin(static_cast<double>(seq) / 30.0));
  d.has_prediction(true);
  d.ground_truth(d.prediction());
}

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
  dds::Reader<Detection, DetectionPubSubType> in(p, dds::ros_topic(ns, "detections"), dds::QosKind::kSensor, kSensor,
                                                 [&](const Detection& d) {
                                                   std::lock_guard lock(m);
                                                   c.header().stamp(d.header().stamp());
                                                   c.sequence_number(d.sequence_number());
                                                   c.heading(d.prediction());
                                                   c.prediction(d.prediction());
                                                   out.write(c);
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
    out_.write(d_);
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

struct AbResult {
  std::vector<double> a, b;  // round trips [ms]
  std::size_t a_lost = 0, b_lost = 0;
};

// Two pingers, each against its own peer; alternating which side goes first
// (the first ping after the idle gap pays the scheduler's wake-up, and that
// must not favour either side).
AbResult ab_round_trips(const dds::DdsSettings& side_a, const dds::DdsSettings& side_b, int samples, double rate) {
  AbResult r;
  Pinger a(side_a, "bench"), b(side_b, "bench");
  for (int i = 0; i < 400 && !(a.matched() && b.matched()); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // reliable readers matched too
  for (int i = 1; i <= 50; ++i) {                               // warm-up, not measured
    a.once(static_cast<std::uint64_t>(i));
    b.once(static_cast<std::uint64_t>(i));
  }
  const auto gap = std::chrono::duration<double>(1.0 / rate);
  for (int i = 51; i < 51 + samples; ++i) {
    double x, y;
    if (i % 2) {
      x = a.once(static_cast<std::uint64_t>(i));
      y = b.once(static_cast<std::uint64_t>(i));
    } else {
      y = b.once(static_cast<std::uint64_t>(i));
      x = a.once(static_cast<std::uint64_t>(i));
    }
    std::isnan(x) ? ++r.a_lost : (r.a.push_back(x), 0u);
    std::isnan(y) ? ++r.b_lost : (r.b.push_back(y), 0u);
    std::this_thread::sleep_for(gap);
  }
  return r;
}

struct LatencyOptions {
  int samples = 3000;
  double rate = 200.0;
  std::string transport = "default";
  std::string isolation = "auto";
  std::string out = "bench-output";
};

void run_latency(const LatencyOptions& o) {
  fs::create_directories(o.out);
  const int raw_domain = static_cast<int>(getpid() % 100) + 120, gate_domain = raw_domain + 1;
  std::printf("confgate-bench latency: %d alternating round trips (raw echo, gate, raw, ...), transport %s, loopback\n",
              o.samples, o.transport.c_str());
  std::fflush(stdout);
  const pid_t echo = spawn({self(), "echo", "--domain", std::to_string(raw_domain), "--transport", o.transport},
                           fs::path(o.out) / "echo.log");
  const fs::path config = fs::path(o.out) / "bench_gate.yaml";
  std::ofstream(config) << "node:\n  name: bench-gate\n  domain: " << gate_domain << "\n  transport: " << o.transport
                        << "\n  interfaces: [127.0.0.1]\n  duration_s: 0\n  gate:\n    namespaces: [bench]\n"
                        << "    status_period_s: 0.5\n    stale_timeout_s: 10\n    isolation: " << o.isolation << "\n";
  const pid_t gate =
      spawn({confgate_cli(), "node", "--config", config.string(), "--quiet"}, fs::path(o.out) / "gate.log");
  const AbResult r =
      ab_round_trips(loopback(raw_domain, o.transport), loopback(gate_domain, o.transport), o.samples, o.rate);
  const auto& raw = r.a;
  const auto& gated = r.b;
  const std::size_t raw_lost = r.a_lost, gate_lost = r.b_lost;
  kill(echo, SIGTERM);
  kill(gate, SIGTERM);
  waitpid(echo, nullptr, 0);
  waitpid(gate, nullptr, 0);
  const double r50 = pct(raw, 0.5), r99 = pct(raw, 0.99), g50 = pct(gated, 0.5), g99 = pct(gated, 0.99);
  char b[1024];
  std::snprintf(b, sizeof b,
                "| round trip detection -> command | p50 [ms] | p99 [ms] | replies |\n|---|---|---|---|\n"
                "| raw Fast DDS echo (same payload and QoS) | %.4f | %.4f | %zu / %d |\n"
                "| confgate gate node (isolation %s) | %.4f | %.4f | %zu / %d |\n"
                "| gate adds | %+.1f%% (%+.1f us) | %+.1f%% | |\n",
                r50, r99, raw.size(), o.samples, o.isolation.c_str(), g50, g99, gated.size(), o.samples,
                100.0 * (g50 / r50 - 1.0), 1e3 * (g50 - r50), 100.0 * (g99 / r99 - 1.0));
  std::printf("%s(target: the gate adds <= 15%% to the raw round trip; no reply within 200 ms: raw %zu, gate %zu)\n", b,
              raw_lost, gate_lost);
  std::ofstream(fs::path(o.out) / "latency.md") << b;
}

// ------------------------------------------------------------- security
struct SecurityBenchOptions {
  int samples = 2000;
  double rate = 200.0;
  std::string out = "bench-output";
};

void run_security_bench(const SecurityBenchOptions& o) {
  fs::create_directories(o.out);
  const fs::path keystore = fs::absolute(fs::path(o.out) / "keystore");
  dds::create_keystore(
      keystore, {{"gate", {dds::Role::kGate}}, {"bench-pinger", {dds::Role::kCamera, dds::Role::kConsumer}}}, {});
  const int plain_domain = static_cast<int>(getpid() % 100) + 20, secure_domain = plain_domain + 1;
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
    gates.push_back(spawn({confgate_cli(), "node", "--config", config.string(), "--quiet"},
                          fs::path(o.out) / (secure ? "secure_gate.log" : "plain_gate.log")));
  }
  dds::DdsSettings plain = loopback(plain_domain, "udp"), secure = loopback(secure_domain, "udp");
  secure.security = {keystore, "bench-pinger"};
  const AbResult r = ab_round_trips(plain, secure, o.samples, o.rate);
  for (pid_t g : gates) kill(g, SIGTERM);
  for (pid_t g : gates) waitpid(g, nullptr, 0);
  const double p50 = pct(r.a, 0.5), p99 = pct(r.a, 0.99), s50 = pct(r.b, 0.5), s99 = pct(r.b, 0.99);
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

// ------------------------------------------------------------- fleet
struct FleetOptions {
  int pairs = 200;
  double rate = 30.0;
  double seconds = 10.0;
  std::string transport = "default";
  std::string out = "bench-output";
};

void run_fleet(const FleetOptions& o) {
  fs::create_directories(o.out);
  const int domain = static_cast<int>(getpid() % 100) + 20;
  std::vector<std::string> names;
  for (int i = 0; i < o.pairs; ++i) names.push_back("pair" + std::to_string(i));
  const fs::path config = fs::path(o.out) / "fleet_gate.yaml";
  {
    std::ofstream f(config);
    f << "node:\n  name: fleet-gate\n  domain: " << domain << "\n  transport: " << o.transport
      << "\n  interfaces: [127.0.0.1]\n  duration_s: 0\n  report: fleet_gate.json\n  gate:\n    namespaces: [";
    for (int i = 0; i < o.pairs; ++i) f << (i ? ", " : "") << names[i];
    f << "]\n";
  }
  std::printf("confgate-bench fleet: %d UAV-UGV pairs at %.0f Hz for %.0f s through one gate process\n", o.pairs,
              o.rate, o.seconds);
  std::fflush(stdout);
  const pid_t gate =
      spawn({confgate_cli(), "node", "--config", config.string(), "--quiet"}, fs::path(o.out) / "fleet_gate.log");
  dds::Participant p("fleet", loopback(domain, o.transport));
  struct Pair {
    std::unique_ptr<dds::Writer<Detection, DetectionPubSubType>> out;
    std::unique_ptr<dds::Reader<HeadingCommand, HeadingCommandPubSubType>> in;
    std::mutex m;
    std::map<std::uint64_t, Clock::time_point> pending;
    std::vector<double> rtt;
    std::uint64_t received = 0;
  };
  std::vector<std::unique_ptr<Pair>> pairs;
  for (const auto& ns : names) {
    auto pr = std::make_unique<Pair>();
    Pair* raw = pr.get();
    pr->out = std::make_unique<dds::Writer<Detection, DetectionPubSubType>>(p, dds::ros_topic(ns, "detections"),
                                                                            dds::QosKind::kSensor, kSensor);
    pr->in = std::make_unique<dds::Reader<HeadingCommand, HeadingCommandPubSubType>>(
        p, dds::ros_topic(ns, "heading_command"), dds::QosKind::kReliable, kReliable, [raw](const HeadingCommand& c) {
          const auto now = Clock::now();
          if (node::wire::answers_no_new_detection(c.reason())) return;
          std::lock_guard lock(raw->m);
          ++raw->received;
          const auto it = raw->pending.find(c.sequence_number());
          if (it == raw->pending.end()) return;
          raw->rtt.push_back(std::chrono::duration<double, std::milli>(now - it->second).count());
          raw->pending.erase(it);
        });
    pairs.push_back(std::move(pr));
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));  // discovery of 4 x pairs endpoints
  rusage before{};
  getrusage(RUSAGE_CHILDREN, &before);
  const auto start = Clock::now();
  const auto period = std::chrono::duration<double>(1.0 / o.rate);
  auto next = Clock::now();
  std::uint64_t seq = 0;
  Detection d;
  std::uint64_t sent = 0;
  while (std::chrono::duration<double>(Clock::now() - start).count() < o.seconds) {
    ++seq;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      fill_detection(d, names[i], seq);
      {
        std::lock_guard lock(pairs[i]->m);
        pairs[i]->pending[seq] = Clock::now();
      }
      pairs[i]->out->write(d);
      ++sent;
    }
    next += std::chrono::duration_cast<Clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  kill(gate, SIGTERM);
  int status = 0;
  waitpid(gate, &status, 0);
  rusage after{};
  getrusage(RUSAGE_CHILDREN, &after);
  const auto secs = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  const double cpu = secs(after.ru_utime) - secs(before.ru_utime) + secs(after.ru_stime) - secs(before.ru_stime);
  // Commands lost on the reliable topic = detections the gate handled minus commands that arrived.
  std::ifstream report(fs::path(o.out) / "fleet_gate.json");
  const nlohmann::json gate_report = nlohmann::json::parse(report, nullptr, /*allow_exceptions=*/false);
  std::uint64_t gate_received = 0, fleet_received = 0;
  if (!gate_report.is_discarded() && gate_report.contains("gate"))
    for (const auto& stream : gate_report["gate"]) gate_received += stream.value("received", std::uint64_t{0});
  std::vector<double> all;
  for (auto& pr : pairs) {
    std::lock_guard lock(pr->m);
    fleet_received += pr->received;
    all.insert(all.end(), pr->rtt.begin(), pr->rtt.end());
  }
  char b[1024];
  std::snprintf(
      b, sizeof b,
      "| fleet | value |\n|---|---|\n| pairs x rate | %d x %.0f Hz for %.0f s |\n| detections sent / handled by the "
      "gate | %llu / %llu |\n"
      "| commands received | %llu |\n| commands lost on the reliable topic | %lld |\n"
      "| round trip p50 / p99 | %.3f / %.3f ms |\n| gate process CPU | %.1f%% of one core (%.2f s over %.1f s) |\n",
      o.pairs, o.rate, o.seconds, static_cast<unsigned long long>(sent), static_cast<unsigned long long>(gate_received),
      static_cast<unsigned long long>(fleet_received),
      static_cast<long long>(gate_received) - static_cast<long long>(fleet_received), pct(all, 0.5), pct(all, 0.99),
      100.0 * cpu / (o.seconds + 4.0), cpu, o.seconds + 4.0);
  std::printf("%s", b);
  std::ofstream(fs::path(o.out) / "fleet.md") << b;
}

}  // namespace

void add_dds_bench_commands(CLI::App& app) {
  CLI::App* cmd = &app;
  cmd->require_subcommand(1);
  auto lo = std::make_shared<LatencyOptions>();
  CLI::App* lat = cmd->add_subcommand("latency", "Round trip through a gate node vs a raw Fast DDS echo");
  lat->add_option("--samples", lo->samples, "detections per run")->capture_default_str();
  lat->add_option("--rate", lo->rate, "detections per second")->capture_default_str();
  lat->add_option("--transport", lo->transport, "default or udp")->check(CLI::IsMember({"default", "udp"}));
  lat->add_option("--isolation", lo->isolation,
                  "the gate's plugin isolation: auto (inline for its one namespace), thread or inline")
      ->check(CLI::IsMember({"auto", "thread", "inline"}))
      ->capture_default_str();
  lat->add_option("--out", lo->out, "output directory")->capture_default_str();
  lat->callback([lo] { run_latency(*lo); });
  auto fo = std::make_shared<FleetOptions>();
  CLI::App* fleet = cmd->add_subcommand("fleet", "One gate process serving many UAV-UGV pairs");
  fleet->add_option("--pairs", fo->pairs, "namespaces")->capture_default_str();
  fleet->add_option("--rate", fo->rate, "Hz per pair")->capture_default_str();
  fleet->add_option("--seconds", fo->seconds, "measured duration")->capture_default_str();
  fleet->add_option("--transport", fo->transport, "default or udp")->check(CLI::IsMember({"default", "udp"}));
  fleet->add_option("--out", fo->out, "output directory")->capture_default_str();
  fleet->callback([fo] { run_fleet(*fo); });
  auto so = std::make_shared<SecurityBenchOptions>();
  CLI::App* sec = cmd->add_subcommand("security", "Round trip through a secure gate node vs a plain one");
  sec->add_option("--samples", so->samples, "detections per side")->capture_default_str();
  sec->add_option("--rate", so->rate, "detections per second")->capture_default_str();
  sec->add_option("--out", so->out, "output directory")->capture_default_str();
  sec->callback([so] { run_security_bench(*so); });
  auto domain = std::make_shared<int>(0);
  auto transport = std::make_shared<std::string>("default");
  CLI::App* echo = cmd->add_subcommand("echo", "(internal) raw echo peer for `confgate-bench latency`");
  echo->group("");
  echo->add_option("--domain", *domain);
  echo->add_option("--transport", *transport);
  echo->callback([domain, transport] { run_echo(*domain, *transport, "bench"); });
}

}  // namespace confgate::bench
