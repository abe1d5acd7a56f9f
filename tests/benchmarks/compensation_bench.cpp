// dac_bench_compensation — what the latency compensation (SurfaceMotionPredictor and
// UncertaintyMargin in front of the MetaballField, diagrams/surface_compensation.h) adds to the
// LWR's 1 kHz control tick under the RealtimeExecutor (free run, TickSource::kExternal):
//
//   BM_ControlTick/compensated:0  baseline: a moving robot state → RobotDynamicsEvaluator →
//                                 HandsOnController ← MetaballField over the tracker's frames as
//                                 they come (a 1000-point patch, 40 Hz, 100 ms late: eq. 17)
//   BM_ControlTick/compensated:1  the same tracker → predictor → field (template, frame motion)
//                                 and predictor → margin → field threshold (eq. 15)
//   BM_CompensationShare          the two in turn, 1000 ticks each, repeated: "share" is the
//                                 median of (compensated − baseline) / compensated per tick
// "per_tick" is the time per tick; "p50_ns"/"p99_ns" the executor's compute-time histogram.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "dac/hardware/realtime/realtime_executor.h"
#include "support/compensated_control.h"

namespace {

namespace sys = dac::systems;

constexpr double kTick = dac::test_support::compensated_control::kTick;
constexpr int kTicks = 1000;
using dac::test_support::ControlDiagram;

struct Loop {
  std::unique_ptr<sys::Diagram> diagram;
  std::unique_ptr<dac::hardware::RealtimeExecutor> executor;
  explicit Loop(bool compensated) : diagram(ControlDiagram(compensated)) {
    dac::hardware::RealtimeExecutorConfig config;
    config.tick_source = dac::hardware::TickSource::kExternal;
    config.realtime = dac::hardware::RealtimeConfig::kIgnore;
    config.histogram_bin_width = std::chrono::nanoseconds(100);
    config.histogram_bins = 100'000;  // 0…10 ms
    executor = std::make_unique<dac::hardware::RealtimeExecutor>(*diagram, nullptr, config);
    executor->Initialize();
    Run(0.3);  // the first frames, the filter's start, lazy buffers
  }
  void Run(double duration) { executor->Run(duration); }  // Run takes a duration
};

void BM_ControlTick(benchmark::State& state) {
  Loop loop(state.range(0) != 0);
  const auto& compute = loop.executor->statistics().compute_time;
  for (auto _ : state) {
    loop.Run(kTicks * kTick);
    benchmark::DoNotOptimize(loop.executor->statistics().ticks);
  }
  state.counters["per_tick"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kTicks,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["p50_ns"] = static_cast<double>(compute.Percentile(0.50));
  state.counters["p99_ns"] = static_cast<double>(compute.Percentile(0.99));
}
BENCHMARK(BM_ControlTick)->ArgName("compensated")->Arg(0)->Arg(1);

void BM_CompensationShare(benchmark::State& state) {
  Loop base(false), compensated(true);
  std::vector<double> shares;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    base.Run(kTicks * kTick);
    const auto t1 = std::chrono::steady_clock::now();
    compensated.Run(kTicks * kTick);
    const auto t2 = std::chrono::steady_clock::now();
    const double a = std::chrono::duration<double>(t1 - t0).count();
    const double b = std::chrono::duration<double>(t2 - t1).count();
    shares.push_back((b - a) / b);
  }
  std::sort(shares.begin(), shares.end());
  state.counters["share"] = shares[shares.size() / 2];
}
BENCHMARK(BM_CompensationShare)->Iterations(200);

}  // namespace

BENCHMARK_MAIN();
