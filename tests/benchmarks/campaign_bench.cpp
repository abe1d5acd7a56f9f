// dac_bench_campaign — what a robustness campaign (examples/campaign) costs beyond its simulations,
// and how its local engine scales. The runs are those of a small LWR phantom campaign (6 s: the
// approach, the engage near 4.3 s and the push), 16 points of sensor latency, noise and push force
// x 2 seeds = 32 runs (enough that the queue's tail, one worker idle while the other finishes the
// last run, is a small part of the time).
//
//   BM_DirectRun                  baseline: the same runs in a hand-written loop — the scenario's
//                                 config read once, then per iteration BuildLwrPhantom, a
//                                 Simulator (NonStiffConfig, the run's tolerance) and AdvanceTo
//   BM_CampaignRun                Campaign::Run of the same runs: config tree, build, recorder,
//                                 simulation, summary, metrics
//   BM_CampaignOverheadRatio      the two in turn, run by run; counters direct_s, campaign_s and
//                                 the median of campaign/direct per run (target <= 1.2)
//   BM_LocalEngine/workers:W      the 32 runs as dac_campaign runs them (RunCampaign on
//                                 MakeLocalEngine(W): lock, journal fsync'd per run, table,
//                                 summary; no plots); counter runs_per_s
//   BM_LocalEngineRatio           1 and 2 workers in turn; counter speedup = median of
//                                 time(1 worker)/time(2 workers) (target >= 1.9 on 2 cores), and
//                                 the baseline plain_threads_speedup: the bare runs on 1 and 2
//                                 plain std::threads in fixed halves (no queue, no journal), what
//                                 the machine itself gives; idle_fraction: the share of the two
//                                 workers' time spent outside a run (the tail and the engine's own
//                                 cost); run_slowdown: a run's time with two at once over alone
//                                 (the machine's sharing); one_worker_vs_plain: the whole campaign
//                                 on 1 worker over the bare runs on 1 thread
//
// Ratios are medians over rounds that alternate the sides, so all see the same machine.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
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
design: {type: latin_hypercube, points: 16}
seeds: 2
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

// One campaign on the local engine as dac_campaign runs it (RunCampaign: the folder's lock, the
// journal written and fsync'd per run, the table and summary; no plots) into a fresh folder: its
// wall time, and the runs' own wall times (measured inside the run function), summed.
struct EnginePass {
  double seconds = 0;
  double run_seconds = 0;
};

EnginePass EngineSeconds(int workers) {
  // The campaigns' folder, removed at exit.
  struct Folder {
    std::filesystem::path path;
    Folder() {
      std::string dir =
          (std::filesystem::temp_directory_path() / "dac_bench_campaign_XXXXXX").string();
      if (::mkdtemp(dir.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
      path = dir;
    }
    ~Folder() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Folder out;
  const auto engine = cp::MakeLocalEngine(workers);
  cp::CampaignOptions options;
  options.out = out.path;
  options.force = true;
  options.no_plots = true;
  std::mutex mutex;
  EnginePass pass;
  cp::CampaignReport report;
  pass.seconds = Seconds([&] {
    report = cp::RunCampaign(TheCampaign(), *engine, options, [&](std::size_t i) {
      cp::RunResult r = TheCampaign().Run(i);
      const std::lock_guard<std::mutex> lock(mutex);
      pass.run_seconds += r.wall_time_s;
      return r;
    });
  });
  if (report.ok != NumRuns()) throw std::runtime_error("the campaign lost or failed runs");
  return pass;
}

void BM_LocalEngine(benchmark::State& state) {
  const int workers = static_cast<int>(state.range(0));
  double total = 0;
  for (auto _ : state) total += EngineSeconds(workers).seconds;
  state.counters["runs_per_s"] =
      static_cast<double>(NumRuns()) * static_cast<double>(state.iterations()) / total;
}
BENCHMARK(BM_LocalEngine)
    ->ArgName("workers")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(2);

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
  std::vector<double> speedups, plain, idle, slowdown, one_vs_plain;
  double one = 0, two = 0;
  for (auto _ : state) {
    const EnginePass a = EngineSeconds(1);
    const EnginePass b = EngineSeconds(2);
    const double p1 = PlainThreadsSeconds(1);
    const double p2 = PlainThreadsSeconds(2);
    one += a.seconds;
    two += b.seconds;
    speedups.push_back(a.seconds / b.seconds);
    plain.push_back(p1 / p2);
    // Of the two workers' time, the share not spent inside a run: the queue's tail (one worker
    // done, the other on its last run) and whatever the engine costs between runs.
    idle.push_back(1.0 - b.run_seconds / (2.0 * b.seconds));
    // A run's own time with two at once against one alone: what the machine's sharing costs.
    slowdown.push_back(b.run_seconds / a.run_seconds);
    one_vs_plain.push_back(a.seconds / p1);
  }
  const double n = static_cast<double>(speedups.size());
  state.counters["one_worker_s"] = one / n;
  state.counters["two_workers_s"] = two / n;
  state.counters["speedup"] = Median(speedups);
  state.counters["plain_threads_speedup"] = Median(plain);
  state.counters["idle_fraction"] = Median(idle);
  state.counters["run_slowdown"] = Median(slowdown);
  state.counters["one_worker_vs_plain"] = Median(one_vs_plain);
}
BENCHMARK(BM_LocalEngineRatio)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
