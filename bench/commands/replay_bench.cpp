// Generates a replay CSV of N rows, then, interleaved and repeated: a plain
// streaming reader that parses every field with from_chars (the parse limit:
// what reading the file costs at the least), `confgate replay` with metrics
// only, and with --out. Prints medians, the ratios to the parse limit (the
// median of each repeat's ratio, with their range; also without the
// process's start, measured as a replay of one row), and each
// replay's max RSS (the child's, from wait4).
#include "replay_bench.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace confgate::bench {
namespace {
namespace fs = std::filesystem;

struct ReplayBenchOptions {
  long long rows = 1000000;
  int repeats = 3;
  std::string dir;
  bool keep = false;
};

template <typename T>
void append(std::string& out, T v) {
  char b[32];
  const auto [ptr, ec] = std::to_chars(b, b + sizeof b, v);
  if (ec == std::errc()) out.append(b, ptr);
}

// A single tracked UGV: a slow random walk in heading and position, a
// prediction near the truth. The gate's work per row is what matters, not realism.
void generate(const fs::path& file, long long rows) {
  std::ofstream out(file, std::ios::binary);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> step(0.0, 1.0);
  double heading = 30.0, cx = 0.5, cy = 0.5, area = 0.03;
  std::string buffer = "frame,stamp,cx,cy,area,aspect_ratio,theta_hat,theta_gt\n";
  for (long long i = 0; i < rows; ++i) {
    heading = std::remainder(heading + 0.5 * step(rng), 360.0);
    cx = std::clamp(cx + 0.002 * step(rng), 0.1, 0.9);
    cy = std::clamp(cy + 0.002 * step(rng), 0.1, 0.9);
    area = std::clamp(area * (1.0 + 0.01 * step(rng)), 0.005, 0.2);
    append(buffer, i);
    buffer += ',';
    append(buffer, static_cast<double>(i) / 30.0);
    for (double v : {cx, cy, area, 1.2 + 0.1 * std::sin(heading * 0.0174533), heading + 0.3 * step(rng), heading}) {
      buffer += ',';
      append(buffer, v);
    }
    buffer += '\n';
    if (buffer.size() > (1u << 20)) {
      out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      buffer.clear();
    }
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The parse limit: block reads, every field of every line through
// from_chars, the values folded into a checksum so nothing is skipped.
double parse_limit(const fs::path& file, double& checksum) {
  const auto start = std::chrono::steady_clock::now();
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot read " + file.string());
  std::vector<char> block(std::size_t{1} << 20);
  std::string carry;
  double sum = 0;
  bool header = true;
  const auto line = [&](const char* p, const char* end) {
    if (header) {
      header = false;
      return;
    }
    while (p < end) {
      const char* comma = static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(end - p)));
      const char* stop = comma ? comma : end;
      double v = 0;
      std::from_chars(p, stop, v);
      sum += v;
      p = comma ? comma + 1 : end;
    }
  };
  for (;;) {
    const std::size_t n = std::fread(block.data(), 1, block.size(), f);
    if (n == 0) break;
    const char* p = block.data();
    const char* end = p + n;
    while (p < end) {
      const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      if (!nl) {
        carry.append(p, end);
        break;
      }
      if (!carry.empty()) {
        carry.append(p, nl);
        line(carry.data(), carry.data() + carry.size());
        carry.clear();
      } else {
        line(p, nl);
      }
      p = nl + 1;
    }
  }
  if (!carry.empty()) line(carry.data(), carry.data() + carry.size());
  std::fclose(f);
  checksum += sum;
  return seconds_since(start);
}

struct ChildRun {
  double seconds = 0;
  double max_rss_mb = 0;
};

ChildRun run_child(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid) throw std::runtime_error("wait4 failed");
  ChildRun r{seconds_since(start), static_cast<double>(usage.ru_maxrss) / 1024.0};
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(args[0] + " replay failed (status " + std::to_string(status) + ")");
  return r;
}

struct Ratios {
  double median, low, high;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void run(const ReplayBenchOptions& o) {
  const fs::path confgate = fs::read_symlink("/proc/self/exe").parent_path() / "confgate";
  if (!fs::exists(confgate)) throw std::runtime_error("no confgate next to this binary: " + confgate.string());
  const fs::path dir = o.dir.empty() ? fs::temp_directory_path() / ("confgate-bench-replay-" + std::to_string(getpid()))
                                     : fs::path(o.dir);
  fs::create_directories(dir);
  const fs::path input = dir / "input.csv", decisions = dir / "decisions.csv", one_row = dir / "one_row.csv";
  const auto generated = std::chrono::steady_clock::now();
  generate(input, o.rows);
  generate(one_row, 1);
  std::printf("confgate-bench replay: %lld rows, %.1f MB (generated in %.1f s), %d interleaved repeats\n", o.rows,
              static_cast<double>(fs::file_size(input)) / 1e6, seconds_since(generated), o.repeats);
  std::vector<double> parse, metrics, out, start;
  double metrics_rss = 0, out_rss = 0, checksum = 0;
  const std::vector<std::string> replay{confgate.string(), "replay", input.string(), "--gate", "full",
                                        "--policy",        "blend",  "--quiet"};
  std::vector<std::string> replay_out = replay;
  replay_out.insert(replay_out.end(), {"--out", decisions.string()});
  // The process's start (loading its dozen shared libraries) and end, which
  // the in-process parse limit does not pay: the same replay of one row.
  std::vector<std::string> replay_one_row = replay;
  replay_one_row[2] = one_row.string();
  for (int i = 0; i < o.repeats; ++i) {
    start.push_back(run_child(replay_one_row).seconds);
    parse.push_back(parse_limit(input, checksum));
    const ChildRun m = run_child(replay);
    metrics.push_back(m.seconds);
    metrics_rss = std::max(metrics_rss, m.max_rss_mb);
    // A fresh target, as on the first repeat: renaming over the previous
    // repeat's output makes ext4 (auto_da_alloc) write the new file out in
    // rename() itself, 0.29-0.35 s at 3M rows here, which is the
    // filesystem's price of a crash-safe replace, not replay's.
    fs::remove(decisions);
    const ChildRun w = run_child(replay_out);
    out.push_back(w.seconds);
    out_rss = std::max(out_rss, w.max_rss_mb);
    std::fprintf(stderr, "  repeat %d: process start %.3f s, parse %.3f s, replay %.3f s, replay --out %.3f s\n", i + 1,
                 start.back(), parse.back(), metrics.back(), out.back());
  }
  const double p = median(parse), m = median(metrics), w = median(out), s = median(start);
  // The headline ratios are medians of each repeat's own ratio: a repeat's
  // runs follow one another within seconds, so a slow spell of this machine
  // (the parse limit alone varies 0.43-0.74 s at 3M rows here) lands on
  // numerator and denominator alike.
  const auto ratios = [&](const std::vector<double>& t, bool without_start) {
    std::vector<double> r;
    for (std::size_t k = 0; k < t.size(); ++k) r.push_back((t[k] - (without_start ? start[k] : 0.0)) / parse[k]);
    std::sort(r.begin(), r.end());
    return Ratios{median(r), r.front(), r.back()};
  };
  const Ratios rm = ratios(metrics, false), rm0 = ratios(metrics, true), ro = ratios(out, false),
               ro0 = ratios(out, true);
  std::printf("  %-44s %8.3f s  %6.2f Mrows/s\n", "parse limit (streaming from_chars, in process)", p,
              static_cast<double>(o.rows) / p / 1e6);
  std::printf("  %-44s %8.3f s  (a replay of one row)\n", "process start and end", s);
  std::printf(
      "  %-44s %8.3f s  %5.2fx the parse limit [%.2f-%.2f], %5.2fx without the process start [%.2f-%.2f] "
      "(target <= 1.5x)  max RSS %.1f MB\n",
      "confgate replay, metrics only", m, rm.median, rm.low, rm.high, rm0.median, rm0.low, rm0.high, metrics_rss);
  std::printf(
      "  %-44s %8.3f s  %5.2fx the parse limit [%.2f-%.2f], %5.2fx without the process start [%.2f-%.2f] "
      "(target <= 3x)    max RSS %.1f MB\n",
      "confgate replay --out decisions.csv", w, ro.median, ro.low, ro.high, ro0.median, ro0.low, ro0.high, out_rss);
  std::printf(
      "rows=%lld parse_s=%.3f start_s=%.3f replay_s=%.3f replay_out_s=%.3f ratio_metrics=%.2f ratio_out=%.2f "
      "ratio_metrics_no_start=%.2f ratio_out_no_start=%.2f ratio_metrics_min=%.2f ratio_metrics_max=%.2f "
      "ratio_out_min=%.2f ratio_out_max=%.2f rss_mb=%.1f rss_out_mb=%.1f checksum=%g\n",
      o.rows, p, s, m, w, rm.median, ro.median, rm0.median, ro0.median, rm.low, rm.high, ro.low, ro.high, metrics_rss,
      out_rss, checksum);
  if (!o.keep) fs::remove_all(dir);
}

}  // namespace

void add_replay_bench_command(CLI::App& app) {
  auto o = std::make_shared<ReplayBenchOptions>();
  CLI::App* cmd = app.add_subcommand("replay", "Streaming replay vs the parse limit of the same file, and max RSS");
  cmd->add_option("--rows", o->rows, "rows of the generated file")
      ->capture_default_str()
      ->check(CLI::Range(1LL, 1LL << 40));
  cmd->add_option("--repeats", o->repeats, "interleaved repeats (medians)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--dir", o->dir, "working folder (default: a temporary one, removed)");
  cmd->add_flag("--keep", o->keep, "keep the generated file and the decisions");
  cmd->callback([o] { run(*o); });
}

}  // namespace confgate::bench
