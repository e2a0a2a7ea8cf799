// confgate node --config node.yaml [--respawn]
//
// The node always runs as a child of a small supervisor, so that a plugin
// that ends the process (exit or _Exit with status 0 in a worker thread, a
// segfault) is reported and exits non-zero instead of looking like the end
// of the run. --respawn also restarts it when it dies, with exponential
// backoff, as ROS 2 launch's respawn does. The child gets the rest of node.duration_s;
// the supervisor forwards SIGINT/SIGTERM and adds its restart count to the
// node's report. State of a crashed child (its counters) is lost with it:
// the report is the last child's, plus the supervisor's record.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/node/node.hpp"
#include "confgate/node/node_config.hpp"
#include "confgate/node/recorder.hpp"
#include "module_commands.hpp"

namespace confgate::cli {
namespace {
std::atomic<bool> g_stop{false};
volatile sig_atomic_t g_child = 0;
extern "C" void on_signal(int signal) {
  g_stop = true;
  if (g_child > 0) ::kill(g_child, signal);  // the supervisor passes it on
}

struct NodeFlags {
  std::string file;
  bool quiet = false, respawn = false;
  int max_restarts = 10;
  std::optional<double> duration_s;
  int restart = 0;          // set by the supervisor for a restarted child
  bool supervised = false;  // set by the supervisor for its child
  bool no_supervisor = false;
  bool config_reference = false;
};

struct Crash {
  int signal;
  double after_s;  // since the supervisor started
};

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The report gains {"supervisor": ...}; a child that left none gets one written.
void record_supervision(const node::NodeConfig& config, int restarts, int max_restarts,
                        const std::vector<Crash>& crashes, const std::string& outcome) {
  nlohmann::ordered_json supervisor{{"restarts", restarts},
                                    {"max_restarts", max_restarts},
                                    {"outcome", outcome},
                                    {"crashes", nlohmann::ordered_json::array()}};
  for (const Crash& c : crashes)  // signal 0: exited with status 0 before its run ended (a plugin's exit)
    supervisor["crashes"].push_back({{"signal", c.signal},
                                     {"cause", c.signal != 0 ? "signal" : "exited 0 before its run ended"},
                                     {"after_s", c.after_s}});
  std::fprintf(stderr, "confgate node: supervisor: %s\n", supervisor.dump().c_str());
  if (config.report.empty()) return;
  nlohmann::ordered_json report;
  {
    std::ifstream in(config.report);
    report = nlohmann::ordered_json::parse(in, nullptr, /*allow_exceptions=*/false);
  }
  // A child that crashed before writing leaves no (or half a) report: start one.
  if (report.is_discarded() || !report.is_object()) report = {{"node", config.name}};
  report["supervisor"] = supervisor;
  io::OutputFile out(config.report);
  out.stream() << report.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
  out.commit();
}

int supervise(const NodeFlags& flags, const node::NodeConfig& config) {
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) throw std::runtime_error("confgate node: cannot find this executable (/proc/self/exe)");
  exe[n] = '\0';
  if (flags.respawn && config.dds.transport == "udp+shm")
    std::fprintf(stderr,
                 "confgate node: WARN: --respawn with transport: udp+shm (shared memory): a node killed inside a "
                 "shared-memory read can leave its port unusable for the restarted node (Fast DDS 2.9), which then "
                 "hears nothing; use transport: udp for supervised nodes\n");
  const auto start = std::chrono::steady_clock::now();
  const double duration = flags.duration_s.value_or(config.duration_s);
  std::vector<Crash> crashes;
  int restarts = 0;
  double backoff = 0.5;
  for (;;) {
    std::vector<std::string> args = {exe, "node", "--config", flags.file, "--supervised"};
    if (flags.quiet) args.push_back("-q");
    // A restarted node records to a file of its own (run.restart1.mcap): the
    // recording of the run that died stays as it was.
    if (restarts > 0) args.insert(args.end(), {"--restart", std::to_string(restarts)});
    if (duration > 0) {
      const double left = duration - seconds_since(start);
      if (left <= 0.05) break;
      args.insert(args.end(), {"--duration", core::format_double(left)});
    }
    const auto started = std::chrono::steady_clock::now();
    // The child says "finished" on this pipe when its run ends: an exit
    // without it (a plugin calling exit or _Exit) is a fault, not an end.
    int finished_pipe[2] = {-1, -1};
    if (::pipe2(finished_pipe, O_CLOEXEC) != 0) throw std::runtime_error("--respawn: pipe failed");
    const pid_t supervisor = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("--respawn: fork failed");
    if (pid == 0) {
      // A supervisor killed with SIGKILL takes its node with it: no orphan keeps publishing.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != supervisor) std::_Exit(1);
      const int fd = ::dup(finished_pipe[1]);  // without O_CLOEXEC: it survives execv
      ::setenv("CONFGATE_SUPERVISOR_FD", std::to_string(fd).c_str(), 1);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(exe, argv.data());
      std::_Exit(127);
    }
    ::close(finished_pipe[1]);
    g_child = pid;
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    g_child = 0;
    char said[16] = {};
    const ssize_t said_bytes = ::read(finished_pipe[0], said, sizeof said - 1);
    ::close(finished_pipe[0]);
    const bool finished =
        said_bytes > 0 && std::string_view(said, static_cast<std::size_t>(said_bytes)).starts_with("finished");
    if (!flags.respawn) {
      // Supervised only to tell a plugin's exit from the end of the run.
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !finished && !g_stop) {
        crashes.push_back({0, seconds_since(start)});
        std::fprintf(stderr,
                     "confgate node: the node exited with status 0 before its run ended (a plugin calling exit or "
                     "_Exit?): a fault\n");
        record_supervision(config, 0, 0, crashes, "ended by a plugin");
        return 3;
      }
      if (WIFSIGNALED(status) && !g_stop) {
        crashes.push_back({WTERMSIG(status), seconds_since(start)});
        std::fprintf(stderr, "confgate node: the node died by signal %d (%s)\n", WTERMSIG(status),
                     strsignal(WTERMSIG(status)));
        record_supervision(config, 0, 0, crashes, "died");
        std::fflush(nullptr);
        // End as the node ended, so a shell or launcher sees the same status.
        std::signal(WTERMSIG(status), SIG_DFL);
        ::raise(WTERMSIG(status));
        return 128 + WTERMSIG(status);
      }
      return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !finished && !g_stop) {
      crashes.push_back({0, seconds_since(start)});
      std::fprintf(stderr,
                   "confgate node: the node exited with status 0 before its run ended (a plugin calling exit "
                   "or _Exit?); ");
    } else if (!WIFSIGNALED(status) || g_stop) {
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 1;
      record_supervision(config, restarts, flags.max_restarts, crashes,
                         code == 0 ? "finished" : "exited with an error");
      return code;
    } else {
      crashes.push_back({WTERMSIG(status), seconds_since(start)});
      std::fprintf(stderr, "confgate node: the node died by signal %d (%s); ", WTERMSIG(status),
                   strsignal(WTERMSIG(status)));
    }
    if (restarts >= flags.max_restarts) {
      std::fprintf(stderr, "not restarting: --max-restarts %d reached\n", flags.max_restarts);
      record_supervision(config, restarts, flags.max_restarts, crashes, "gave up");
      return 3;
    }
    // A node that ran a while before dying starts again quickly; one that dies at once waits longer each time.
    if (seconds_since(started) > 10.0) backoff = 0.5;
    std::fprintf(stderr, "restarting in %.1f s\n", backoff);
    for (double waited = 0; waited < backoff && !g_stop; waited += 0.05)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (g_stop) break;
    backoff = std::min(backoff * 2.0, 8.0);
    ++restarts;
  }
  record_supervision(config, restarts, flags.max_restarts, crashes, "finished");
  return 0;
}
}  // namespace

void add_node_command(CLI::App& app) {
  auto flags = std::make_shared<NodeFlags>();
  CLI::App* cmd = app.add_subcommand("node", module_command_description("node"));
  cmd->add_option("--config", flags->file, "node YAML (keys: confgate node --config-reference)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--config-reference", flags->config_reference,
                "print every key of the node YAML (type, values, default, meaning) as a Markdown table");
  cmd->add_flag("-q,--quiet", flags->quiet, "do not print the report");
  cmd->add_flag("--respawn", flags->respawn,
                "run the node as a child and restart it when it dies by a signal (backoff 0.5 s doubling to 8 s)");
  cmd->add_option("--max-restarts", flags->max_restarts, "with --respawn: give up after this many restarts")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--duration", flags->duration_s, "run for this long instead of node.duration_s [s]")
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_option("--restart", flags->restart, "set by --respawn for a restarted child: its restart count")
      ->check(CLI::Range(0, 1000000))
      ->group("");                                                                                     // internal
  cmd->add_flag("--supervised", flags->supervised, "set by the supervisor for its child")->group("");  // internal
  cmd->add_flag("--no-supervisor", flags->no_supervisor,
                "run the node in this process (its own PID for a process manager or a benchmark); a plugin that "
                "calls exit(0) then ends the node with status 0 and no report");
  cmd->callback([flags] {
    if (flags->config_reference) {
      std::ostringstream table;
      node::write_node_config_reference(table);
      std::fputs(table.str().c_str(), stdout);
      return;
    }
    if (flags->file.empty()) throw CLI::RequiredError("--config");
    node::NodeConfig config = node::read_node_config(flags->file);
    if (flags->restart > 0 && !config.record.empty())
      config.record = node::restart_recording(config.record, flags->restart);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    // The supervisor's child (--supervised) runs the node itself, as does --no-supervisor.
    if (flags->respawn && flags->no_supervisor)
      throw std::invalid_argument("--respawn needs the supervisor: drop --no-supervisor");
    if (!flags->supervised && !flags->no_supervisor) {
      const int code = supervise(*flags, config);
      if (code != 0) std::exit(code);
      return;
    }
    if (flags->duration_s) config.duration_s = *flags->duration_s;
    const std::string report = node::run_node(config, g_stop);
    // Indented for a reader; the report file (node.report) keeps one line per run.
    if (!flags->quiet) std::printf("%s\n", nlohmann::ordered_json::parse(report).dump(2).c_str());
    std::fflush(nullptr);
    node::tell_supervisor_finished();
  });
}

}  // namespace confgate::cli
