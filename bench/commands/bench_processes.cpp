#include "bench_processes.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "load_detection.h"

extern char** environ;

namespace confgate::bench {

CLI::Validator transport_option(const std::string& also) {
  return CLI::Validator(
      [also](std::string& value) {
        if (!also.empty() && value == also) return std::string();
        const std::string canonical = dds::canonical_transport(value);
        if (canonical.empty())
          return "must be udp or udp+shm" + (also.empty() ? std::string() : " or " + also) + ", got '" + value + "'";
        value = canonical;
        return std::string();
      },
      also.empty() ? "udp|udp+shm" : "udp|udp+shm|" + also);
}
namespace fs = std::filesystem;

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

std::string self_binary() { return fs::read_symlink("/proc/self/exe").string(); }
std::string confgate_cli() { return (fs::path(self_binary()).parent_path() / "confgate").string(); }

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const auto at = v.begin() + static_cast<std::ptrdiff_t>(
                                  std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size()))));
  std::nth_element(v.begin(), at, v.end());
  return *at;
}

void fill_detection(confgate_msgs::msg::Detection& d, const std::string& ns, std::uint64_t seq) {
  // Capture time: a gate rejects detections older than max_sample_age_s (a stamp of 0 is decades old).
  const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  d.header().stamp().sec(static_cast<std::int32_t>(std::floor(now)));
  d.header().stamp().nanosec(static_cast<std::uint32_t>((now - std::floor(now)) * 1e9));
  if (d.stream_id() != ns) {  // a load generator refills one detection per pair: no string copies per frame
    d.stream_id(ns);
    d.header().frame_id(ns + "/camera");
  }
  d.sequence_number(seq);
  d.cx(load_cx(seq));
  d.cy(kLoadCy);
  d.area(kLoadArea);
  d.aspect_ratio(kLoadAspectRatio);
  d.score(kLoadScore);
  d.image_width(kLoadImageSide);
  d.image_height(kLoadImageSide);
  d.prediction(load_prediction(seq));
  d.has_prediction(true);
  d.ground_truth(d.prediction());
}

double process_cpu_seconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(f, text)) return std::nan("");
  // Fields after the command name (which may hold spaces), from field 3 on.
  const auto close = text.rfind(')');
  if (close == std::string::npos) return std::nan("");
  std::istringstream rest(text.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) utime = std::stod(field);
    if (i == 15) stime = std::stod(field);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double process_peak_rss_mb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  return std::nan("");
}

}  // namespace confgate::bench
