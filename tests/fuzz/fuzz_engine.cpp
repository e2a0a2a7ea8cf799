// The gate (GateCore + the built-in full gate, bounded blend and freeze)
// fed arbitrary sample streams: any doubles, NaN and Inf included, any
// sequence numbers. Oracles (std::abort on violation):
// - safety: a sample that an independent predicate calls invalid is never
//   EXECUTEd; an EXECUTE has finite proxy values that meet the thresholds;
//   no ready verdict with a non-finite value passes;
// - commands: finite and in [-180, 180) exactly when there is one, NaN
//   otherwise; hold counts 0 on EXECUTE and previous + 1 otherwise;
// - the engine's batch path, and the evaluation's judge-once path, agree
//   with step() frame by frame.
// Three gates: the paper's full gate with blend and with freeze, and one of
// the plugins beyond the paper (score, innovation; debounce 3; rate limit).
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "confgate/core/gate_builder.hpp"
#include "confgate/core/gate_core.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/presets/paper_gate.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace {
using namespace confgate;

core::PluginLoader& loader() {
  static core::PluginLoader l({CONFGATE_FUZZ_PLUGIN_DIR});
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
bool plainly_valid(const core::Sample& s) {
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
  std::vector<core::Sample> samples;
  const std::uint8_t* p = data;
  const std::uint8_t* end = data + size;
  while (p < end && samples.size() < 4096) {
    core::Sample s;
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
    core::GateCore core;
    core::DecisionEngine single, batch, judged;
    std::vector<core::PluginPtr<sdk::ReliabilityProxy>> judges;
    bool paper;
  };
  static std::vector<Gate> gates = [] {
    std::vector<core::GateConfig> configs;
    for (const char* policy : {presets::kBlendHoldClass, presets::kFreezeHoldClass}) {
      core::GateConfig config = presets::paper_gate();
      core::select_hold_policy(config, policy);
      configs.push_back(config);
    }
    core::GateConfig beyond;
    beyond.proxies = {{"score", "confgate/ScoreProxy", {{"unknown_score", {"1", "fuzz"}}}, "fuzz"},
                      {"innovation", "confgate/InnovationProxy", {}, "fuzz"},
                      {"area", presets::kAreaProxyClass, {}, "fuzz"}};
    beyond.hold_policy = {"hold_policy", "confgate/RateLimitHold", {{"hold", {"blend", "fuzz"}}}, "fuzz"};
    beyond.debounce_frames = 3;
    configs.push_back(beyond);
    std::vector<Gate> g;
    for (const auto& config : configs) {
      core::GateCoreOptions options;  // the gate as replay runs it
      options.prediction_required = true;
      std::vector<core::PluginPtr<sdk::ReliabilityProxy>> judges;
      for (const auto& p : config.proxies)
        judges.push_back(loader().create<sdk::ReliabilityProxy>(p.class_name, p.parameters));
      g.push_back({core::GateCore(core::build_engine(loader(), config), nullptr, options),
                   core::build_engine(loader(), config), core::build_engine(loader(), config),
                   core::build_engine(loader(), config), std::move(judges), config.debounce_frames == 1});
    }
    return g;
  }();
  for (auto& g : gates) {
    core::GateCore& core = g.core;
    core.reset();
    std::uint32_t previous_hold = 0;
    for (const auto& s : samples) {
      const core::GateOutput out = core.on_sample(s, {});
      const core::Decision& d = out.decision;
      if (d.action == core::Action::kExecute) {
        check(plainly_valid(s));
        check(out.judged);
        const auto v = core.engine().verdicts();
        for (const auto& x : v) check(x.ready && x.pass && std::isfinite(x.value));
        if (g.paper) {  // area, stability
          check(v[0].value >= 0.025583);
          check(v[1].value <= 0.256323);
        }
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
    g.judged.reset();
    std::vector<core::Decision> batch(frames.size()), judged(frames.size());
    g.batch.step_batch(frames, batch);
    std::vector<std::vector<sdk::ProxyVerdict>> columns(g.judges.size(), std::vector<sdk::ProxyVerdict>(frames.size()));
    std::vector<const sdk::ProxyVerdict*> pointers;
    for (std::size_t j = 0; j < g.judges.size(); ++j) {
      g.judges[j]->reset();
      core::DecisionEngine::judge_batch(*g.judges[j], frames, columns[j]);
      pointers.push_back(columns[j].data());
    }
    g.judged.decide_batch(frames, pointers, judged);
    const auto same = [](const core::Decision& a, const core::Decision& b) {
      return a.reason == b.reason && a.action == b.action && a.hold_count == b.hold_count &&
             (a.command == b.command || (std::isnan(a.command) && std::isnan(b.command)));
    };
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const core::Decision d = g.single.step(frames[i]);
      check(same(d, batch[i]));
      check(same(d, judged[i]));
      if (d.action == core::Action::kExecute) check(std::isfinite(frames[i].theta_hat));
    }
  }
  return 0;
}
