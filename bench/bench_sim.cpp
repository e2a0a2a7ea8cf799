// Simulator throughput on one thread: geometric frames (project + noise
// model) and vision frames (render 640x640 + colour detection). Prints the
// vision speed-up over the prior work's 31 ms per frame end to end.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <string>

#include <opencv2/core.hpp>

#include "confgate/vision/detector.hpp"
#include "confgate/vision/renderer.hpp"
#include "confgate/vision/simulator.hpp"

namespace {
using namespace confgate::vision;

void BM_GeometricSimulator(benchmark::State& state) {
  SimConfig c;
  c.frames = 1 << 30;
  Simulator sim(c);
  SimFrame f;
  for (auto _ : state) {
    sim.next(f);
    benchmark::DoNotOptimize(f.detection.x1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GeometricSimulator);

void BM_VisionRenderAndDetect(benchmark::State& state) {
  SimConfig c;
  c.frames = 1 << 30;
  Simulator sim(c);
  Renderer renderer(c.camera, c, RenderConfig{});
  ColorBlobDetector detector;
  SimFrame f;
  for (auto _ : state) {
    sim.next(f);
    const PixelDetection d = detector.detect(renderer.render(f));
    benchmark::DoNotOptimize(d.box.x1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VisionRenderAndDetect)->Unit(benchmark::kMillisecond);

class Reporter : public benchmark::ConsoleReporter {
 public:
  Reporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_Defaults : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs)
      if (r.run_type == Run::RT_Iteration)
        seconds_[r.run_name.function_name] = r.real_accumulated_time / static_cast<double>(r.iterations);
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    if (auto it = seconds_.find("BM_VisionRenderAndDetect"); it != seconds_.end())
      std::printf(
          "\nvision frame: %.2f ms rendered + detected on one thread, %.1fx faster than the prior work's 31 ms\n",
          it->second * 1e3, 0.031 / it->second);
  }

 private:
  std::map<std::string, double> seconds_;
};

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the target says
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
