// What an ONNX model hands back, on arbitrary shapes, types and values: the
// output for a batch of n rows (heading_output.hpp) is read only when it has
// the shape of n headings, and the gate then never EXECUTEs a value the
// model did not produce. Oracles (std::abort on violation):
// - a read output gives each row exactly the model's float; an unread one
//   gives every row NaN (never bytes past the output: ASan);
// - every EXECUTE carries, as its prediction, a value the model produced
//   for that row, and rows without one are never EXECUTEd.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <opencv2/core.hpp>

#include "confgate/core/gate_builder.hpp"
#include "confgate/core/gate_core.hpp"
#include "confgate/core/loader.hpp"
#include "confgate/presets/paper_gate.hpp"
#include "confgate/sdk/angles.hpp"
#include "heading_output.hpp"

namespace {
using namespace confgate;

void check(bool ok) {
  if (!ok) std::abort();
}

core::PluginLoader& loader() {
  static core::PluginLoader l({CONFGATE_FUZZ_PLUGIN_DIR});
  return l;
}

std::uint8_t next(const std::uint8_t*& p, const std::uint8_t* end) { return p < end ? *p++ : 0; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::uint8_t* p = data;
  const std::uint8_t* end = data + size;
  // The batch the predictor asked for, and what the model returned: 1-4
  // dimensions, a depth, maybe a view into a larger matrix (not continuous).
  const std::size_t n = 1 + next(p, end) % 64;
  const int dims = 1 + next(p, end) % 4;
  int sizes[4];
  std::size_t total = 1;
  for (int d = 0; d < dims; ++d) {
    sizes[d] = next(p, end) % 80;
    total *= static_cast<std::size_t>(sizes[d]);
  }
  static const int kDepths[] = {CV_32F, CV_64F, CV_8U, CV_32S, CV_16F};
  const int depth = kDepths[next(p, end) % 5];
  const bool view = next(p, end) % 4 == 0;
  cv::Mat y;
  if (total > 0 && total < 100000) {
    cv::Mat full(dims, sizes, depth);
    const std::size_t bytes = full.total() * full.elemSize();
    std::memset(full.data, 0, bytes);
    std::memcpy(full.data, p, std::min(bytes, static_cast<std::size_t>(end - p)));
    y = full;
    if (view && dims == 2 && sizes[0] > 1 && sizes[1] > 1)
      y = full(cv::Range(0, sizes[0]), cv::Range(0, sizes[1] - 1));  // rows no longer contiguous
  }
  std::vector<double> headings(n, 12345.0);
  const bool read = predictors::copy_headings(y, n, headings.data());
  for (std::size_t i = 0; i < n; ++i) {
    if (read) {
      float v;
      std::memcpy(&v, y.ptr<float>() + i, sizeof v);
      check(headings[i] == static_cast<double>(v) || (std::isnan(headings[i]) && std::isnan(v)));
    } else {
      check(std::isnan(headings[i]));
    }
  }
  // The paper's gate on those predictions (features that pass the area proxy).
  static core::GateCore core = [] {
    core::GateCoreOptions options;
    options.prediction_required = true;
    return core::GateCore(core::build_engine(loader(), presets::paper_gate()), nullptr, options);
  }();
  core.reset();
  for (std::size_t i = 0; i < n; ++i) {
    core::Sample s;
    s.sequence = i + 1;
    s.cx = s.cy = 0.5;
    s.area = 0.05;
    s.aspect_ratio = 1.0;
    s.prediction = headings[i];
    const core::GateOutput out = core.on_sample(s, {});
    if (out.decision.action == core::Action::kExecute) {
      check(read);
      // The model's value, as the gate wraps headings into [-180, 180).
      check(std::isfinite(headings[i]) &&
            (out.prediction == headings[i] || out.prediction == sdk::wrap_deg(headings[i])));
    }
  }
  return 0;
}
