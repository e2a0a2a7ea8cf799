#include "bounded_load.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include <opencv2/core.hpp>

namespace confgate::dnn_load {
namespace {

bool is_out_of_memory(const cv::Exception& e) noexcept {
  // The importer re-raises a node's allocation failure as its own parse error.
  return e.code == cv::Error::StsNoMem || e.msg.find("Failed to allocate") != std::string::npos ||
         e.msg.find("Insufficient memory") != std::string::npos;
}

// Any other status (a sanitizer's abort exits 1) is an end without a report.
constexpr int kExitOk = 0;
constexpr int kExitFailed = 70;
constexpr int kExitOutOfMemory = 71;

// The child's address space now (VmSize), so the cap bounds what the load adds.
std::size_t address_space_bytes() noexcept {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  unsigned long long pages = 0;
  const int read = std::fscanf(f, "%llu", &pages);
  std::fclose(f);
  if (read != 1) return 0;
  return static_cast<std::size_t>(pages) * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

void write_all(int fd, const std::string& text) noexcept {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

[[noreturn]] void run_child(int fd, const LoadLimits& limits, const std::function<std::string()>& probe) noexcept {
  int code = kExitOk;
  std::string why;
  const std::size_t now = address_space_bytes();
  if (now > 0) {
    const rlimit cap{now + limits.max_memory_bytes, now + limits.max_memory_bytes};
    (void)setrlimit(RLIMIT_AS, &cap);
  }
  try {
    why = probe();
    code = why.empty() ? kExitOk : kExitFailed;
  } catch (const std::bad_alloc&) {
    code = kExitOutOfMemory;
  } catch (const cv::Exception& e) {
    code = is_out_of_memory(e) ? kExitOutOfMemory : kExitFailed;
    why = e.err;
  } catch (const std::exception& e) {
    code = kExitFailed;
    why = e.what();
  } catch (...) {
    code = kExitFailed;
    why = "an unknown exception";
  }
  write_all(fd, why);
  ::close(fd);
  // No destructors or atexit handlers: they belong to the parent's state.
  _exit(code);
}

std::string mib(std::size_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

}  // namespace

LoadLimits limits_from(double max_load_memory_mb, double load_timeout_s) noexcept {
  LoadLimits limits;
  if (std::isfinite(max_load_memory_mb) && max_load_memory_mb > 0)
    limits.max_memory_bytes = static_cast<std::size_t>(max_load_memory_mb) << 20;
  if (std::isfinite(load_timeout_s) && load_timeout_s > 0) limits.timeout_s = load_timeout_s;
  return limits;
}

std::string run_bounded(const LoadLimits& limits, const std::function<std::string()>& probe) {
#if defined(__SANITIZE_ADDRESS__)
  // A child forked while another thread (OpenCV's TBB workers) holds the
  // sanitizer's allocator lock deadlocks in its first allocation: sanitized
  // builds load in process, unbounded.
  (void)limits;
  try {
    return probe();
  } catch (const std::exception& e) {
    return e.what();
  }
#endif
  int fds[2];
  if (::pipe(fds) != 0) return std::string("cannot start the bounded load (pipe: ") + std::strerror(errno) + ")";
  std::fflush(nullptr);  // nothing buffered is written twice
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return std::string("cannot start the bounded load (fork: ") + std::strerror(errno) + ")";
  }
  if (child == 0) {
    ::close(fds[0]);
    run_child(fds[1], limits, probe);
  }
  ::close(fds[1]);
  std::string message;
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limits.timeout_s);
  char buffer[4096];
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) break;
    if (ready == 0) continue;
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the child closed its end: it is done
    if (message.size() < 16384) message.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%g", limits.timeout_s);
    return std::string("loading it took longer than ") + seconds + " s (load_timeout_s)";
  }
  if (WIFEXITED(status)) {
    switch (WEXITSTATUS(status)) {
      case kExitOk:
        return {};
      case kExitOutOfMemory:
        return "it needs more than " + mib(limits.max_memory_bytes) +
               " to load (max_load_memory_mb): a constant or folded tensor that large is refused";
      case kExitFailed:
        return message.empty() ? "loading it failed" : message;
      default:
        return "the loader ended with status " + std::to_string(WEXITSTATUS(status)) +
               " without a report (out of memory past max_load_memory_mb = " + mib(limits.max_memory_bytes) +
               ", or a crash in the importer)";
    }
  }
  if (WIFSIGNALED(status))
    return "loading it ended the loader by signal " + std::to_string(WTERMSIG(status)) +
           " (out of memory past max_load_memory_mb = " + mib(limits.max_memory_bytes) +
           ", or a crash in the importer)";
  return "loading it failed";
}

std::string probe_onnx_model(const std::string& path, const LoadLimits& limits,
                             const std::function<void(cv::dnn::Net&)>& exercise) {
  return run_bounded(limits, [&]() -> std::string {
    cv::dnn::Net net;
    try {
      net = cv::dnn::readNetFromONNX(path);
    } catch (const cv::Exception& e) {
      if (is_out_of_memory(e)) throw;
      return e.err;
    }
    if (net.empty()) return "the model is empty";
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    try {
      exercise(net);
    } catch (const cv::Exception& e) {
      if (is_out_of_memory(e)) throw;
    }
    return {};
  });
}

}  // namespace confgate::dnn_load
