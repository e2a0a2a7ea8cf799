// confgate demo: a UGV node, a UAV camera node and a gate node as separate
// processes on this machine, over DDS, for a fixed time; then a report.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "confgate/dds/keystore.hpp"
#include "confgate/dds/participant.hpp"
#include "confgate/io/csv.hpp"
#include "module_commands.hpp"

extern char** environ;

namespace confgate::cli {
namespace {
namespace fs = std::filesystem;

struct DemoOptions {
  std::string out = "demo-output";
  double duration = 10.0;
  int domain = -1;  // -1: pick one from the process id, so parallel demos do not meet
  std::string transport = "udp";
  std::string gate_config;
  bool secure = false;  // DDS Security on, with a keystore made in OUT/keystore
};

void write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

pid_t spawn(const std::string& self, const fs::path& config, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> args{self, "node", "--config", config.string(), "--quiet"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, self.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + self + " node: " + std::strerror(rc));
  return pid;
}

// A number from a node report (JSON), NaN when absent or null.
double field(const nlohmann::json& report, const nlohmann::json::json_pointer& where) {
  return report.contains(where) && report.at(where).is_number() ? report.at(where).get<double>() : std::nan("");
}

nlohmann::json read_report(const fs::path& file) {
  std::ifstream in(file);
  nlohmann::json report = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return report.is_discarded() ? nlohmann::json() : report;
}

void run(const DemoOptions& o) {
  fs::create_directories(o.out);
  const fs::path out = fs::absolute(o.out);
  const int domain = o.domain >= 0 ? o.domain : static_cast<int>(getpid() % 200) + 10;
  const double tail = 2.0;  // gate and UGV outlive the camera (which may wait 1 s for them) to receive its last frames
  const int frames = static_cast<int>(o.duration * 30.0) + 60;
  // Loopback only: the demo's traffic never leaves this machine.
  std::string common =
      "  domain: " + std::to_string(domain) + "\n  transport: " + o.transport + "\n  interfaces: [127.0.0.1]\n";
  if (o.secure) {
    // Identities named like the nodes, so each node's identity defaults to its name.
    const fs::path keystore = out / "keystore";
    if (!fs::is_directory(keystore / "enclaves" / "gate"))
      dds::create_keystore(
          keystore,
          {{"uav1-camera", {dds::Role::kCamera}}, {"gate", {dds::Role::kGate}}, {"ugv1", {dds::Role::kConsumer}}}, {});
    common += "  security: {keystore: " + keystore.string() + "}\n";
  }
  write(out / "ugv.yaml", "node:\n  name: ugv1\n" + common +
                              "  duration_s: " + core::format_double(o.duration + 2 * tail) +
                              "\n  report: ugv_report.json\n  consumer:\n    namespace: uav1\n    deadline_s: 0.3\n");
  write(out / "gate.yaml",
        "node:\n  name: gate\n" + common + "  duration_s: " + core::format_double(o.duration + tail) +
            "\n  report: gate_report.json\n  gate:\n    namespaces: [uav1]\n" +
            (o.gate_config.empty() ? "" : "    config: " + fs::absolute(o.gate_config).string() + "\n") +
            "    stale_timeout_s: 0.5\n    status_period_s: 0.2\n");
  write(out / "uav.yaml", "node:\n  name: uav1-camera\n" + common + "  duration_s: " + core::format_double(o.duration) +
                              "\n  report: uav_report.json\n  camera:\n    namespace: uav1\n    rate_hz: 30\n"
                              "    source: {plugin: confgate/SimulatedCamera, scenario: tour, frames: " +
                              std::to_string(frames) +
                              ", seed: 2026}\n    predictor: {name: ann, model: default}\n"
                              "    wait_for_subscribers_s: 1.0\n");
  for (const char* r : {"ugv_report.json", "gate_report.json", "uav_report.json"}) fs::remove(out / r);
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::printf("confgate demo: UGV, gate and UAV camera as three processes on DDS domain %d for %.0f s ...\n", domain,
              o.duration);
  std::fflush(stdout);
  const pid_t ugv = spawn(self, out / "ugv.yaml", out / "ugv.log");
  const pid_t gate = spawn(self, out / "gate.yaml", out / "gate.log");
  usleep(800000);  // let discovery settle before the first frame
  const pid_t uav = spawn(self, out / "uav.yaml", out / "uav.log");
  int failures = 0;
  for (pid_t pid : {uav, gate, ugv}) {
    int status = 0;
    waitpid(pid, &status, 0);
    failures += !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  const nlohmann::json uav_r = read_report(out / "uav_report.json"), gate_r = read_report(out / "gate_report.json"),
                       ugv_r = read_report(out / "ugv_report.json");
  if (failures || uav_r.is_null() || gate_r.is_null() || ugv_r.is_null())
    throw std::runtime_error("a node failed; see " + out.string() + "/{uav,gate,ugv}.log");
  using ptr = nlohmann::json::json_pointer;
  const ptr gate0("/gate/0");
  const double published = field(uav_r, ptr("/camera/published")), received = field(gate_r, gate0 / "received"),
               commands = field(ugv_r, ptr("/consumer/received")), lost = field(ugv_r, ptr("/consumer/lost"));
  std::ostringstream report;
  char line[256];
  report << "# confgate demo report\n\n";
  if (o.secure) report << "DDS Security on: PKI-DH authentication, access control, AES-GCM encryption (keystore/).\n\n";
  std::snprintf(line, sizeof line, "| frames published (UAV) | %.0f |\n| detections received (gate) | %.0f |\n",
                published, received);
  report << "| what | value |\n|---|---|\n" << line;
  std::snprintf(line, sizeof line, "| commands received (UGV) | %.0f (lost on the reliable topic: %.0f) |\n", commands,
                lost);
  report << line;
  std::snprintf(line, sizeof line, "| executed fraction | %.4f |\n| issued MAE vs ground truth | %.4f deg |\n",
                field(gate_r, gate0 / "exec_frac"), field(gate_r, gate0 / "mae_issued"));
  report << line;
  std::snprintf(line, sizeof line, "| prediction MAE | %.4f deg |\n| end-to-end latency p50 / p99 | %.3f / %.3f ms |\n",
                field(gate_r, gate0 / "mae_pred"), field(ugv_r, ptr("/consumer/latency_ms/p50")),
                field(ugv_r, ptr("/consumer/latency_ms/p99")));
  report << line;
  std::snprintf(line, sizeof line, "| UGV safe-behaviour entries | %.0f |\n",
                field(ugv_r, ptr("/consumer/safe_entries")));
  report << line
         << "\nThe UGV enters its safe behaviour (keep the last heading) when no command arrives for 0.3 s: "
            "expect one entry when the camera stops (the gate turns the stream STALE after 0.5 s and then "
            "HOLDs every 0.2 s, which ends it) and one when the gate stops.\n"
         << "\nRaw reports: uav_report.json, gate_report.json, ugv_report.json; logs: *.log\n";
  write(out / "demo_report.md", report.str());
  write(out / "demo_report.json", nlohmann::json{{"uav", uav_r}, {"gate", gate_r}, {"ugv", ugv_r}}.dump(2) + "\n");
  std::printf("%s", report.str().c_str());
  std::printf("-> %s/demo_report.md\n", out.c_str());
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand("demo", module_command_description("demo"));
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--duration", o->duration, "seconds of camera frames")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--domain", o->domain, "DDS domain id (default: derived from the process id)");
  cmd->add_option("--transport", o->transport, "udp (the default) or udp+shm (Fast DDS's own: UDP + shared memory)")
      ->check([](const std::string& v) {
        return dds::canonical_transport(v).empty() ? "must be udp or udp+shm, got '" + v + "'" : std::string();
      });
  cmd->add_option("--gate-config", o->gate_config, "gate YAML for the gate node")->check(CLI::ExistingFile);
  cmd->add_flag("--secure", o->secure,
                "DDS Security: authenticated, access-controlled, encrypted (keystore in OUT/keystore)");
  cmd->callback([o] { run(*o); });
}

}  // namespace confgate::cli
