// The gate (GateCore + the built-in full gate, bounded blend and freeze)
// fed arbitrary sample streams: any doubles, NaN and Inf included, any
// sequence numbers. Oracles (std::abort on violation):
// - safety: a sample that an independent predicate calls invalid is never
//   EXECUTEd; an EXECUTE has finite proxy values that meet the thresholds;
//   no ready verdict with a non-finite value passes;
// - commands: finite and in [-180, 180) exactly when there is one, NaN
//   otherwise; hold counts 0 on EXECUTE and previous + 1 otherwise;
// - the engine's batch path agrees with step() frame by frame.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "confgate/runtime/gate_builder.hpp"
#include "confgate/runtime/gate_core.hpp"
#include "confgate/runtime/loader.hpp"

namespace {
using namespace confgate;

runtime::PluginLoader& loader() {
  static runtime::PluginLoader l({CONFGATE_FUZZ_PLUGIN_DIR});
  return l;
}

double take(const std::uint8_t*& p, const std::uint8_t* end) {
  double v = 0.0;
  if (end - p >= 8) {
    std::memcpy(&v, p, 8);
    p += 8;
  } else {
    p = end;
  }
  return v;
}

// Written from the documented rules, not from sample_validation.cpp.
bool plainly_valid(const runtime::Sample& s) {
  const auto finite = [](double x) { return x - x == 0.0; };
  return finite(s.cx) && finite(s.cy) && finite(s.area) && finite(s.aspect_ratio) && finite(s.prediction) &&
         s.area > 0.0 && s.area <= 1.0 && s.aspect_ratio > 0.0 && std::fabs(s.cx - 0.5) <= 1.0 &&
         std::fabs(s.cy - 0.5) <= 1.0 && std::fabs(s.prediction) <= 360.0;
}

void check(bool ok) {
  if (!ok) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<runtime::Sample> samples;
  const std::uint8_t* p = data;
  const std::uint8_t* end = data + size;
  while (p < end && samples.size() < 4096) {
    runtime::Sample s;
    s.area = take(p, end);
    s.prediction = take(p, end);
    s.cx = take(p, end);
    s.cy = 0.5;
    s.aspect_ratio = 1.0;
    // Sequence numbers mostly increase, sometimes repeat or go back.
    const std::uint8_t step = p < end ? *p++ : 1;
    s.sequence = samples.empty() ? 1 : samples.back().sequence + (step % 7 == 0 ? 0 : step % 5);
    samples.push_back(s);
  }
  // Engines live for the whole process: the plugin libraries must stay mapped,
  // because libFuzzer keeps touching the coverage counters of every module it saw.
  struct Gate {
    runtime::GateCore core;
    runtime::DecisionEngine single, batch;
  };
  static std::vector<Gate> gates = [] {
    std::vector<Gate> g;
    for (const char* policy : {runtime::kBlendHoldClass, runtime::kFreezeHoldClass}) {
      runtime::GateConfig config = runtime::default_gate_config();
      runtime::select_hold_policy(config, policy);
      runtime::GateCoreOptions options;  // the gate as replay runs it
      options.prediction_required = true;
      g.push_back({runtime::GateCore(runtime::build_engine(loader(), config), nullptr, options),
                   runtime::build_engine(loader(), config), runtime::build_engine(loader(), config)});
    }
    return g;
  }();
  for (auto& g : gates) {
    runtime::GateCore& core = g.core;
    core.reset();
    std::uint32_t previous_hold = 0;
    for (const auto& s : samples) {
      const runtime::GateOutput out = core.on_sample(s, {});
      const runtime::Decision& d = out.decision;
      if (d.action == runtime::Action::kExecute) {
        check(plainly_valid(s));
        check(out.judged);
        const auto v = core.engine().verdicts();  // area, stability
        check(std::isfinite(v[0].value) && v[0].value >= 0.025583);
        check(std::isfinite(v[1].value) && v[1].value <= 0.256323);
        check(d.hold_count == 0);
      } else {
        check(d.hold_count == previous_hold + 1);
      }
      if (out.judged)
        for (const auto& v : core.engine().verdicts()) check(!(v.ready && v.pass) || std::isfinite(v.value));
      check(d.has_command ? (std::isfinite(d.command) && d.command >= -180.0 && d.command < 180.0)
                          : std::isnan(d.command));
      previous_hold = d.hold_count;
    }
    // The engine's two paths, on the raw predictions (non-finite ones included).
    std::vector<sdk::Observation> frames;
    for (const auto& s : samples) {
      sdk::Observation o;
      o.area = s.area;
      o.theta_hat = s.prediction;
      o.cx = s.cx;
      frames.push_back(o);
    }
    g.single.reset();
    g.batch.reset();
    std::vector<runtime::Decision> batch(frames.size());
    g.batch.step_batch(frames, batch);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const runtime::Decision d = g.single.step(frames[i]);
      check(d.reason == batch[i].reason && d.action == batch[i].action && d.hold_count == batch[i].hold_count);
      check(d.command == batch[i].command || (std::isnan(d.command) && std::isnan(batch[i].command)));
      if (d.action == runtime::Action::kExecute) check(std::isfinite(frames[i].theta_hat));
    }
  }
  return 0;
}
