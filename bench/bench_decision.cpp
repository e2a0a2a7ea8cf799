// Decision layer throughput: the full gate + bounded blend through the
// loaded plugins (virtual calls into four dlopen()ed libraries) against a
// fused hand-written loop computing the same thing. Both run on the same
// frames; the fused loop's commands are checked against the engine's first.
//
//   build/bench/confgate_bench_decision
// reports items_per_second = frames/s per core (single thread).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "confgate/core/gate_builder.hpp"
#include "confgate/core/gate_config.hpp"
#include "confgate/core/gate_core.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/presets/paper_gate.hpp"
#include "confgate/sdk/angles.hpp"

namespace {
using namespace confgate;

constexpr std::size_t kFrames = 1 << 20;
constexpr double kTauArea = 0.025583, kTauSigma = 0.256323, kAlpha = 0.1, kRho = 0.3;
constexpr std::uint32_t kMaxHold = 15;
// Runtime value, as a hand-written loop reading its configuration would have.
std::size_t window_from_config() {
  volatile std::size_t k = 5;
  return k;
}

const std::vector<sdk::Observation>& frames() {
  static const std::vector<sdk::Observation> data = [] {
    std::mt19937_64 rng(42);
    std::normal_distribution<double> noise(0.0, 0.15);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<sdk::Observation> v(kFrames);
    double heading = 150.0;
    for (std::size_t i = 0; i < kFrames; ++i) {
      heading = sdk::wrap_deg(heading + 0.03);
      v[i].frame = static_cast<std::int64_t>(i);
      v[i].area = 0.02 + 0.06 * u(rng);  // ~9% below tau_area
      v[i].theta_hat = sdk::wrap_deg(heading + noise(rng) * (u(rng) < 0.05 ? 10.0 : 1.0));
    }
    return v;
  }();
  return data;
}

core::DecisionEngine make_engine() {
  static core::PluginLoader loader({CONFGATE_BENCH_PLUGIN_DIR});
  return core::build_engine(loader, presets::paper_gate());
}

// The same arithmetic as the four plugins and the engine, inlined.
struct FusedGate {
  std::vector<double> history = std::vector<double>(window_from_config());
  std::size_t window = history.size();
  std::size_t seen = 0, next = 0;
  double previous = 0.0;
  std::uint32_t hold = 0;
  bool has_command = false;

  double step(const sdk::Observation& o) noexcept {
    const double p = o.theta_hat;
    history[next] = p;
    next = next + 1 == window ? 0 : next + 1;
    if (seen < window) ++seen;
    bool stable = false;
    if (seen == window) {
      double sum = 0.0, sq = 0.0;
      for (std::size_t i = 0; i < window; ++i) {
        const double d = sdk::wrap_deg(history[i] - p);
        sum += d;
        sq += d * d;
      }
      const double k = static_cast<double>(window);
      const double mean = sum / k;
      const double var = sq / k - mean * mean;
      stable = (var > 0.0 ? std::sqrt(var) : 0.0) <= kTauSigma;
    }
    double u;
    if (o.area >= kTauArea && stable) {
      hold = 0;
      u = sdk::wrap_deg(p);
    } else {
      ++hold;
      if (!has_command) {
        u = sdk::wrap_deg(p);
      } else {
        const double b = hold <= kMaxHold ? kAlpha : kRho;
        u = sdk::wrap_deg(previous + b * sdk::wrap_deg(p - previous));
      }
    }
    previous = u;
    has_command = true;
    return u;
  }
};

// The fused loop again, producing what the engine returns per frame: the
// whole Decision record (action, typed reason, hold count, failed-proxy
// mask), not only the command. Its difference to FusedGate is the price
// of the record; the engine's difference to it is the price of the plugin
// boundaries.
struct FusedGateRecords {
  FusedGate gate;

  core::Decision step(const sdk::Observation& o) noexcept {
    const double p = o.theta_hat;
    auto& g = gate;
    g.history[g.next] = p;
    g.next = g.next + 1 == g.window ? 0 : g.next + 1;
    if (g.seen < g.window) ++g.seen;
    const bool ready = g.seen == g.window;
    bool stable = false;
    if (ready) {
      double sum = 0.0, sq = 0.0;
      for (std::size_t i = 0; i < g.window; ++i) {
        const double d = sdk::wrap_deg(g.history[i] - p);
        sum += d;
        sq += d * d;
      }
      const double k = static_cast<double>(g.window);
      const double mean = sum / k;
      const double var = sq / k - mean * mean;
      stable = (var > 0.0 ? std::sqrt(var) : 0.0) <= kTauSigma;
    }
    core::Decision d;
    d.failed_mask = static_cast<std::uint32_t>(!(o.area >= kTauArea)) | static_cast<std::uint32_t>(!stable) << 1;
    d.has_command = true;
    if (d.failed_mask == 0) {
      g.hold = 0;
      d.action = sdk::Action::kExecute;
      d.reason = sdk::Reason::kExecuted;
      d.command = p;
    } else {
      ++g.hold;
      d.action = sdk::Action::kHold;
      // Only the stability proxy can be not ready, and it fails then.
      d.reason = (o.area >= kTauArea) && !ready ? sdk::Reason::kNotReady : sdk::Reason::kProxyFailed;
      if (!g.has_command) {
        d.command = p;
      } else {
        const double b = g.hold <= kMaxHold ? kAlpha : kRho;
        d.command = sdk::wrap_deg(g.previous + b * sdk::wrap_deg(p - g.previous));
      }
    }
    d.hold_count = g.hold;
    g.previous = d.command;
    g.has_command = true;
    return d;
  }
};

// The frames as samples, for GateCore (the path replay, the node and the
// evaluation take): a valid box around each frame's area and prediction.
const std::vector<core::Sample>& samples() {
  static const std::vector<core::Sample> data = [] {
    std::vector<core::Sample> v;
    v.reserve(frames().size());
    for (const auto& o : frames()) {
      core::Sample s = core::sample_of_observation(o);
      s.cx = s.cy = 0.5;
      s.aspect_ratio = 1.0;
      v.push_back(s);
    }
    return v;
  }();
  return data;
}

core::GateCore make_gate_core() {
  core::GateCoreOptions options;
  options.naming = core::FieldNaming::kReplayCsv;
  return core::GateCore(make_engine(), nullptr, options);
}

// GateCore::on_samples over a stretch of samples; every one is accepted.
void gate_core_chunk(core::GateCore& core, std::span<const core::Sample> chunk, std::span<const core::GateClock> clocks,
                     std::span<core::GateOutput> out) {
  if (core.on_samples(chunk, clocks.first(chunk.size()), out.first(chunk.size())) != chunk.size()) {
    std::fprintf(stderr, "GateCore rejected a bench frame: %s\n", core.last_error().c_str());
    std::exit(1);
  }
}

bool same_record(const core::Decision& a, const core::Decision& b) {
  return a.action == b.action && a.fault == b.fault && a.reason == b.reason && a.has_command == b.has_command &&
         a.hold_count == b.hold_count && a.command == b.command && a.failed_mask == b.failed_mask;
}

void check_equivalence() {
  auto engine = make_engine();
  auto batch_engine = make_engine();
  std::vector<core::Decision> batch(frames().size());
  batch_engine.step_batch(frames(), batch);
  auto core = make_gate_core();
  std::vector<core::GateOutput> gated(frames().size());
  const std::vector<core::GateClock> clocks(frames().size());
  gate_core_chunk(core, samples(), clocks, gated);
  FusedGate fused;
  FusedGateRecords fused_records;
  for (std::size_t i = 0; i < frames().size(); ++i) {
    const auto& o = frames()[i];
    const core::Decision record = engine.step(o);
    if (!same_record(record, batch[i]) || !same_record(record, fused_records.step(o)) ||
        !same_record(record, gated[i].decision)) {
      std::fprintf(stderr, "engine, batch, GateCore and fused records disagree at frame %lld\n",
                   static_cast<long long>(o.frame));
      std::exit(1);
    }
    const double a = record.command, b = fused.step(o), c = batch[i].command;
    if (a != b || a != c) {
      std::fprintf(stderr, "engine, fused loop and batch disagree at frame %lld: %.17g %.17g %.17g\n",
                   static_cast<long long>(o.frame), a, b, c);
      std::exit(1);
    }
  }
}

// Batch entry point, consumed as evaluation consumes it: a stretch of
// frames decided into a scratch buffer that stays in cache, then read
// (evaluation decides one segment, then accumulates its metrics).
constexpr std::size_t kConsumerChunk = 4096;  // 96 KiB of Decision records

void BM_DecisionEngineThroughPlugins(benchmark::State& state) {
  auto engine = make_engine();
  const std::span<const sdk::Observation> data = frames();
  std::vector<core::Decision> decisions(kConsumerChunk);
  for (auto _ : state) {
    engine.reset();
    double acc = 0.0;
    for (std::size_t start = 0; start < data.size(); start += kConsumerChunk) {
      const auto chunk = data.subspan(start, std::min(kConsumerChunk, data.size() - start));
      engine.step_batch(chunk, std::span(decisions).first(chunk.size()));
      for (std::size_t i = 0; i < chunk.size(); ++i) acc += decisions[i].command;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
}
BENCHMARK(BM_DecisionEngineThroughPlugins)->Unit(benchmark::kMillisecond);

// The same through GateCore::on_samples: validation, ordering and the typed
// reason on top of step_batch, as replay and the evaluation decide.
void BM_GateCoreOnSamples(benchmark::State& state) {
  auto core = make_gate_core();
  const std::span<const core::Sample> data = samples();
  std::vector<core::GateOutput> outputs(kConsumerChunk);
  const std::vector<core::GateClock> clocks(kConsumerChunk);
  for (auto _ : state) {
    core.reset();
    double acc = 0.0;
    for (std::size_t start = 0; start < data.size(); start += kConsumerChunk) {
      const auto chunk = data.subspan(start, std::min(kConsumerChunk, data.size() - start));
      gate_core_chunk(core, chunk, clocks, outputs);
      for (std::size_t i = 0; i < chunk.size(); ++i) acc += outputs[i].decision.command;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
}
BENCHMARK(BM_GateCoreOnSamples)->Unit(benchmark::kMillisecond);

// The whole input in one call into a 24 MiB array of records: the memory
// traffic of writing and reading them back comes on top.
void BM_DecisionEngineWholeArray(benchmark::State& state) {
  auto engine = make_engine();
  const auto& data = frames();
  std::vector<core::Decision> decisions(data.size());
  for (auto _ : state) {
    engine.reset();
    engine.step_batch(data, decisions);
    double acc = 0.0;
    for (const auto& d : decisions) acc += d.command;
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
}
BENCHMARK(BM_DecisionEngineWholeArray)->Unit(benchmark::kMillisecond);

// One frame at a time: what a live node does per received detection.
void BM_DecisionEngineFrameByFrame(benchmark::State& state) {
  auto engine = make_engine();
  const auto& data = frames();
  for (auto _ : state) {
    engine.reset();
    double acc = 0.0;
    for (const auto& o : data) acc += engine.step(o).command;
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
}
BENCHMARK(BM_DecisionEngineFrameByFrame)->Unit(benchmark::kMillisecond);

void BM_FusedHandWrittenLoop(benchmark::State& state) {
  const auto& data = frames();
  for (auto _ : state) {
    FusedGate fused;
    double acc = 0.0;
    for (const auto& o : data) acc += fused.step(o);
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
}
BENCHMARK(BM_FusedHandWrittenLoop)->Unit(benchmark::kMillisecond);

// The same-output baseline, consumed like BM_DecisionEngineThroughPlugins.
void BM_FusedLoopDecisionRecords(benchmark::State& state) {
  const auto& data = frames();
  std::vector<core::Decision> decisions(kConsumerChunk);
  for (auto _ : state) {
    FusedGateRecords fused;
    double acc = 0.0;
    for (std::size_t start = 0; start < data.size(); start += kConsumerChunk) {
      const std::size_t count = std::min(kConsumerChunk, data.size() - start);
      for (std::size_t i = 0; i < count; ++i) decisions[i] = fused.step(data[start + i]);
      for (std::size_t i = 0; i < count; ++i) acc += decisions[i].command;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
}
BENCHMARK(BM_FusedLoopDecisionRecords)->Unit(benchmark::kMillisecond);

// Console output plus, at the end, each benchmark's time relative to the
// fused loop measured in the same process: the ratio of the medians over
// the repetitions (run interleaved in random order, so that a slow spell of
// this machine lands on all of them alike), and the range of the ratios of
// the k-th repetitions.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  RatioReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_Defaults : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& run : runs)
      if (run.run_type == Run::RT_Iteration && run.iterations > 0)
        seconds_per_iteration_[run.run_name.function_name].push_back(run.GetAdjustedRealTime());
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    print_ratios("BM_FusedHandWrittenLoop", "the command only; targets: step_batch <= 1.1, per frame <= 1.3");
    print_ratios("BM_FusedLoopDecisionRecords", "the same Decision records as the engine");
  }

  /// The regression check against the loop producing the same records:
  /// step_batch at most 1.0x, per frame at most 1.5x (medians). Needs 5
  /// repetitions or more; fewer (a smoke run) only prints that it skipped.
  bool regression_check() const {
    const auto base = seconds_per_iteration_.find("BM_FusedLoopDecisionRecords");
    if (base == seconds_per_iteration_.end()) return true;
    if (base->second.size() < 5) {
      std::printf("\nregression check: skipped (%zu repetitions; it needs 5 or more)\n", base->second.size());
      return true;
    }
    bool ok = true;
    for (const auto& [name, limit] : {std::pair<std::string, double>{"BM_DecisionEngineThroughPlugins", 1.0},
                                      std::pair<std::string, double>{"BM_DecisionEngineFrameByFrame", 1.5}}) {
      const auto it = seconds_per_iteration_.find(name);
      if (it == seconds_per_iteration_.end()) continue;
      const double ratio = median(it->second) / median(base->second);
      std::printf("regression check: %s %.2fx of the same-records loop (limit %.1fx): %s\n", name.c_str(), ratio, limit,
                  ratio <= limit ? "ok" : "REGRESSION");
      ok = ok && ratio <= limit;
    }
    return ok;
  }

 private:
  void print_ratios(const std::string& baseline, const char* what) const {
    const auto base = seconds_per_iteration_.find(baseline);
    if (base == seconds_per_iteration_.end()) return;
    std::printf("\nratio to %s (%s; time per frame, median of %zu interleaved repetitions [range]):\n",
                baseline.c_str(), what, base->second.size());
    for (const auto& [name, times] : seconds_per_iteration_) {
      std::vector<double> ratios;
      for (std::size_t k = 0; k < std::min(times.size(), base->second.size()); ++k)
        ratios.push_back(times[k] / base->second[k]);
      std::sort(ratios.begin(), ratios.end());
      std::printf("  %-34s %.2fx  [%.2f-%.2f]\n", name.c_str(), median(times) / median(base->second), ratios.front(),
                  ratios.back());
    }
  }
  static double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }
  std::map<std::string, std::vector<double>> seconds_per_iteration_;
};

}  // namespace

int main(int argc, char** argv) {
  check_equivalence();
  // Interleaved repetitions unless the command line says otherwise.
  std::vector<char*> args(argv, argv + argc);
  bool repetitions_given = false;
  for (int i = 1; i < argc; ++i) repetitions_given |= std::string(argv[i]).starts_with("--benchmark_repetitions");
  std::string repetitions = "--benchmark_repetitions=9", interleave = "--benchmark_enable_random_interleaving=true",
              min_time = "--benchmark_min_time=0.2";
  if (!repetitions_given) args.insert(args.begin() + 1, {repetitions.data(), interleave.data(), min_time.data()});
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return reporter.regression_check() ? 0 : 1;
}
