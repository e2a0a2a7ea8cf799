// The decision engine (the built-in plugins, full gate + bounded blend, and
// freeze) fed arbitrary sample streams: any doubles, NaN and Inf included.
// Properties: every issued command is finite and in [-180, 180); hold counts
// are 0 on EXECUTE and previous + 1 on HOLD; batch and frame-by-frame agree.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "confgate/runtime/gate_builder.hpp"
#include "confgate/runtime/loader.hpp"

namespace {
confgate::runtime::PluginLoader& loader() {
  static confgate::runtime::PluginLoader l({CONFGATE_FUZZ_PLUGIN_DIR});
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
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace confgate;
  std::vector<sdk::Observation> frames;
  const std::uint8_t* p = data;
  const std::uint8_t* end = data + size;
  while (p < end && frames.size() < 4096) {
    sdk::Observation o;
    o.area = take(p, end);
    o.theta_hat = take(p, end);
    o.cx = take(p, end);
    frames.push_back(o);
  }
  // Engines live for the whole process: the plugin libraries must stay mapped,
  // because libFuzzer keeps touching the coverage counters of every module it saw.
  static std::vector<std::pair<runtime::DecisionEngine, runtime::DecisionEngine>> engines = [] {
    std::vector<std::pair<runtime::DecisionEngine, runtime::DecisionEngine>> e;
    for (const char* policy : {runtime::kBlendHoldClass, runtime::kFreezeHoldClass}) {
      runtime::GateConfig config = runtime::default_gate_config();
      runtime::select_hold_policy(config, policy);
      e.emplace_back(runtime::build_engine(loader(), config), runtime::build_engine(loader(), config));
    }
    return e;
  }();
  for (auto& [single, batch] : engines) {
    single.reset();
    batch.reset();
    std::vector<runtime::Decision> out(frames.size());
    batch.step_batch(frames, out);
    std::uint32_t previous_hold = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const runtime::Decision d = single.step(frames[i]);
      if (!std::isfinite(d.command) || d.command < -180.0 || d.command >= 180.0) std::abort();
      if (d.action == runtime::Action::kExecute && d.hold_count != 0) std::abort();
      if (d.action == runtime::Action::kHold && d.hold_count != previous_hold + 1) std::abort();
      previous_hold = d.hold_count;
      if (d.command != out[i].command || d.action != out[i].action || d.hold_count != out[i].hold_count) std::abort();
    }
  }
  return 0;
}
