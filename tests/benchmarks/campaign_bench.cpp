// dac_bench_campaign — what a robustness campaign (examples/campaign) costs beyond its simulations,
// and how its local engine scales. The runs are those of a small LWR phantom campaign (6 s: the
// approach, the engage near 4.3 s and the push), 8 points of sensor latency, noise and push force.
//
//   BM_DirectRun                  baseline: the same runs in a hand-written loop — the scenario's
//                                 config read once, then per iteration BuildLwrPhantom, a
//                                 Simulator (NonStiffConfig, the run's tolerance) and AdvanceTo
//   BM_CampaignRun                Campaign::Run of the same runs: config tree, build, recorder,
//                                 simulation, summary, metrics
//   BM_CampaignOverheadRatio      the two in turn, run by run; counters direct_s, campaign_s and
//                                 the median of campaign/direct per run (target <= 1.2)
//   BM_LocalEngine/workers:W      the 8 runs on MakeLocalEngine(W); counter runs_per_s
//   BM_LocalEngineRatio           1 and 2 workers in turn on the 8 runs; counter speedup = median
//                                 of time(1 worker)/time(2 workers) (target >= 1.8 on 2 cores),
//                                 and plain_threads_speedup, the same runs on 1 and 2 plain
//                                 std::threads in fixed halves: what the machine itself gives
//
// Ratios are medians over rounds that alternate the two sides, so both see the same machine.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dac/diagrams/campaign/campaign.h"
#include "dac/diagrams/experiments/config_io.h"
#include "dac/diagrams/experiments/experiment_configs.h"
#include "dac/diagrams/lwr_phantom.h"
#include "dac/diagrams/plant_effects.h"
#include "dac/systems/analysis/campaign/engine.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/analysis/simulator_config.h"

namespace {

namespace cp = dac::campaign;
namespace xp = dac::experiments;

constexpr const char* kSpec = R"(name: bench
scenario: lwr_phantom
base: {run: {duration: 6.0}}
parameters:
  sensor.latency: {range: [0.0, 0.05]}
  sensor.noise_sigma: {range: [0.0, 0.001]}
  hand.max_force: {range: [10, 30]}
design: {type: latin_hypercube, points: 8}
seeds: 1
seed: 5
metrics: [min_clearance_m, first_engage_s, max_abs_torque_nm]
)";

const cp::Campaign& TheCampaign() {
  static const cp::Campaign campaign(
      cp::ParseSpec(xp::ParseConfigText(kSpec, "yaml", "campaign_bench.yaml")));
  return campaign;
}

std::size_t NumRuns() { return TheCampaign().num_runs(); }

// The runs' configs, read once (the hand-written loop's input).
const std::vector<xp::LwrPhantomExampleConfig>& Configs() {
  static const std::vector<xp::LwrPhantomExampleConfig> configs = [] {
    std::vector<xp::LwrPhantomExampleConfig> v;
    for (std::size_t i = 0; i < NumRuns(); ++i) {
      xp::LwrPhantomExampleConfig c = xp::LwrPhantomExampleConfig::Default();
      xp::ConfigReader::Read(
          TheCampaign().RunTree(i), c,
          [](xp::ConfigReader& r, xp::LwrPhantomExampleConfig& x) { VisitFields(r, x); });
      v.push_back(c);
    }
    return v;
  }();
  return configs;
}

void DirectRun(const xp::LwrPhantomExampleConfig& c) {
  auto experiment =
      dac::diagrams::BuildLwrPhantom(c.scenario, dac::diagrams::PlantRobotChoice(c.scenario.plant));
  dac::systems::SimulatorConfig config = dac::systems::NonStiffConfig();
  config.relative_tolerance = c.run.relative_tolerance;
  dac::systems::Simulator simulator(*experiment.diagram, nullptr, config);
  simulator.Initialize();
  simulator.AdvanceTo(c.run.duration);
  const double t = simulator.get_context().get_time();
  benchmark::DoNotOptimize(t);
}

void CampaignRun(std::size_t index) {
  const cp::RunResult r = TheCampaign().Run(index);
  if (!r.ok) throw std::runtime_error("campaign run " + std::to_string(index) + ": " + r.error);
  const double* values = r.values.data();
  benchmark::DoNotOptimize(values);
}

template <class F>
double Seconds(F&& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void BM_DirectRun(benchmark::State& state) {
  const auto& configs = Configs();
  std::size_t i = 0;
  for (auto _ : state) DirectRun(configs[i++ % configs.size()]);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DirectRun)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_CampaignRun(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) CampaignRun(i++ % NumRuns());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CampaignRun)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_CampaignOverheadRatio(benchmark::State& state) {
  const auto& configs = Configs();
  std::vector<double> ratios;
  double direct = 0, campaign = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < NumRuns(); ++i) {
      const double d = Seconds([&] { DirectRun(configs[i]); });
      const double c = Seconds([&] { CampaignRun(i); });
      direct += d;
      campaign += c;
      ratios.push_back(c / d);
    }
  }
  const double runs = static_cast<double>(ratios.size());
  state.counters["direct_s"] = direct / runs;
  state.counters["campaign_s"] = campaign / runs;
  state.counters["ratio"] = Median(ratios);
}
BENCHMARK(BM_CampaignOverheadRatio)->Unit(benchmark::kSecond)->Iterations(3);

double EngineSeconds(int workers) {
  std::vector<std::size_t> pending(NumRuns());
  for (std::size_t i = 0; i < pending.size(); ++i) pending[i] = i;
  const auto engine = cp::MakeLocalEngine(workers);
  std::size_t done = 0;
  const double s = Seconds([&] {
    engine->Run(
        pending, [](std::size_t i) { return TheCampaign().Run(i); },
        [&](const cp::RunResult& r) {
          if (!r.ok) throw std::runtime_error(r.error);
          ++done;
        });
  });
  if (done != pending.size()) throw std::runtime_error("engine lost runs");
  return s;
}

void BM_LocalEngine(benchmark::State& state) {
  const int workers = static_cast<int>(state.range(0));
  double total = 0;
  for (auto _ : state) total += EngineSeconds(workers);
  state.counters["runs_per_s"] =
      static_cast<double>(NumRuns()) * static_cast<double>(state.iterations()) / total;
}
BENCHMARK(BM_LocalEngine)
    ->ArgName("workers")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(3);

// The machine's own speedup for the same work: the runs split in two fixed halves over two plain
// threads, against one thread running all of them (no queue, no engine).
double PlainThreadsSeconds(int threads) {
  return Seconds([&] {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([t, threads] {
        for (std::size_t i = static_cast<std::size_t>(t); i < NumRuns();
             i += static_cast<std::size_t>(threads)) {
          CampaignRun(i);
        }
      });
    }
    for (auto& p : pool) p.join();
  });
}

void BM_LocalEngineRatio(benchmark::State& state) {
  std::vector<double> speedups, plain;
  double one = 0, two = 0;
  for (auto _ : state) {
    const double a = EngineSeconds(1);
    const double b = EngineSeconds(2);
    one += a;
    two += b;
    speedups.push_back(a / b);
    plain.push_back(PlainThreadsSeconds(1) / PlainThreadsSeconds(2));
  }
  const double n = static_cast<double>(speedups.size());
  state.counters["one_worker_s"] = one / n;
  state.counters["two_workers_s"] = two / n;
  state.counters["speedup"] = Median(speedups);
  state.counters["plain_threads_speedup"] = Median(plain);
}
BENCHMARK(BM_LocalEngineRatio)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
