// dac_bench_python — a block written in Python (dac.LeafSystem) against the same block in C++.
//
// The diagram: a constant source -> a hold (a periodic discrete update every 1 ms, d = u, and an
// output y = d) -> a periodic VectorLogger at 1 ms, simulated from Python (dac.Simulator, which
// releases the GIL; the Python block takes it back for each call). The hold is either the C++
// ZeroOrderHold (BM_HoldTick/cpp, the baseline) or a Python LeafSystem doing the same
// (BM_HoldTick/python). Each iteration advances 1000 ticks; the time per item is per tick.
// BM_PythonOverheadPerTick runs both in turn and reports the difference per tick (two Python
// calls: the update and the output) as the counter overhead_us, robust to a loaded machine.
//
// BM_FlagshipRatio: the flagship (the LWR phantom scenario, 5 s of it) run from Python
// (dac.run_experiment with a dict config) against the same run called from C++
// (SimulateExperiment), in turn; the counter python_over_cpp is the ratio of their wall times.
//
// BM_LogToNumpy: a VectorLogger's 10^5 samples of 7 entries (5.6 MB) to numpy: a copy
// (GetLog(context).data(), /0) against the samples moved out (TakeLog, /1); the log is refilled
// (untimed) before each. Only the conversion is timed; the refill after a take logs into a fresh
// buffer (its CPU time shows the allocations the taken capacity costs the next run).
//
// BM_FlagshipBlocksRatio: the flagship assembled block by block in Python
// (examples/python/flagship_blocks.py: the blocks added, connected and wrapped with the run's
// recorder from Python, then simulated with dac.Simulator), 5 s of it, against the C++ builder's
// build and run (BuildLwrPhantom through MakeExperimentRun, SimulateExperiment), in turn; both
// times include building the diagram and freeing it: in Python, the young generations'
// collection (gc.collect(1)) that frees the run's Python objects each iteration, and one full
// collection after the last (a full one each time would also traverse every other object of the
// interpreter, ≈ 2 ms unrelated to the run). python_over_cpp is the ratio of their wall times.
#include <benchmark/benchmark.h>
#include <pybind11/embed.h>

#include <chrono>
#include <string>

#include "dac/diagrams/experiments/experiment_configs.h"
#include "dac/diagrams/experiments/experiment_runner.h"
#include "dac/diagrams/experiments/experiment_runs.h"

namespace py = pybind11;

namespace {

constexpr int kTicksPerIteration = 1000;

const char* kSetup = R"(
import sys
sys.path.insert(0, PACKAGE_DIR)
sys.path.insert(0, EXAMPLES_DIR)
import numpy as np
import dac

class Hold(dac.LeafSystem):
    def __init__(self):
        super().__init__()
        self.DeclareVectorInputPort("u", 1)
        self.DeclareDiscreteState(np.zeros(1))
        self.DeclareVectorOutputPort("y", 1, self.calc, depends_on="d")
        self.DeclarePeriodicDiscreteUpdateEvent(1e-3, 0.0, self.update)

    def update(self, context, values):
        values.get_mutable_vector(0)[:] = self.EvalVectorInput(context, 0)

    def calc(self, context, out):
        out[:] = context.get_discrete_state(0)

def make(python_block):
    b = dac.DiagramBuilder()
    src = b.AddSystem(dac.ConstantVectorSource(np.ones(1)))
    hold = b.AddSystem(Hold() if python_block else dac.ZeroOrderHold(1e-3, 1))
    logger = b.AddSystem(dac.VectorLogger(1, 1e-3))
    b.Connect(src.get_output_port(), hold.get_input_port())
    b.Connect(hold.get_output_port(), logger.get_input_port())
    config = dac.SimulatorConfig()
    config.progress_bar = False
    simulator = dac.Simulator(b.Build(), None, config)
    simulator.Initialize()
    return simulator

def make_log_source():
    b = dac.DiagramBuilder()
    src = b.AddSystem(dac.ConstantVectorSource(np.arange(7.0)))
    logger = b.AddSystem(dac.VectorLogger(7, 1e-3))
    b.Connect(src.get_output_port(), logger.get_input_port())
    config = dac.SimulatorConfig()
    config.progress_bar = False
    simulator = dac.Simulator(b.Build(), None, config)
    return simulator, logger, logger.GetMyContextFromRoot(simulator.get_context())
)";

py::object MakeSimulator(bool python_block) {
  py::module_ main = py::module_::import("__main__");
  return main.attr("make")(python_block);
}

/// Advances `simulator` by kTicksPerIteration ticks from `*t`; returns the seconds it took.
double AdvanceTicks(py::object& simulator, double* t) {
  *t += kTicksPerIteration * 1e-3;
  const auto start = std::chrono::steady_clock::now();
  simulator.attr("AdvanceTo")(*t);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void BM_HoldTick(benchmark::State& state) {
  py::object simulator = MakeSimulator(state.range(0) == 1);
  double t = 0;
  for (auto _ : state) {
    state.SetIterationTime(AdvanceTicks(simulator, &t));
  }
  state.SetItemsProcessed(state.iterations() * kTicksPerIteration);
  state.SetLabel(state.range(0) == 1 ? "python" : "cpp");
}
BENCHMARK(BM_HoldTick)->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMicrosecond);

void BM_PythonOverheadPerTick(benchmark::State& state) {
  py::object cpp = MakeSimulator(false);
  py::object python = MakeSimulator(true);
  double t_cpp = 0;
  double t_python = 0;
  double cpp_s = 0;
  double python_s = 0;
  for (auto _ : state) {
    cpp_s += AdvanceTicks(cpp, &t_cpp);
    python_s += AdvanceTicks(python, &t_python);
  }
  const double ticks = static_cast<double>(state.iterations()) * kTicksPerIteration;
  state.counters["cpp_us_per_tick"] = 1e6 * cpp_s / ticks;
  state.counters["python_us_per_tick"] = 1e6 * python_s / ticks;
  state.counters["overhead_us"] = 1e6 * (python_s - cpp_s) / ticks;
  state.counters["overhead_us_per_call"] = 1e6 * (python_s - cpp_s) / ticks / 2;  // 2 calls/tick
}
BENCHMARK(BM_PythonOverheadPerTick)->Unit(benchmark::kMillisecond);

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The baseline of both flagship ratios: `duration` s of the flagship built and simulated in
/// C++ (no snapshots), its diagram freed; the wall time in s.
double CppFlagshipSeconds(double duration) {
  namespace xp = dac::experiments;
  const auto start = std::chrono::steady_clock::now();
  {
    xp::LwrPhantomExampleConfig config = xp::LwrPhantomExampleConfig::Default();
    config.run.duration = duration;
    xp::SimulateOptions options;
    options.snapshots = false;
    auto result = xp::SimulateExperiment(xp::MakeExperimentRun(config), options);
    benchmark::DoNotOptimize(result.summary);
  }
  return Seconds(start);
}

void BM_FlagshipRatio(benchmark::State& state) {
  constexpr double kDuration = 5.0;
  py::module_ dac_module = py::module_::import("dac");
  py::dict config;
  py::dict run;
  run["duration"] = kDuration;
  config["run"] = run;
  double cpp_s = 0;
  double python_s = 0;
  for (auto _ : state) {
    cpp_s += CppFlagshipSeconds(kDuration);
    const auto start = std::chrono::steady_clock::now();
    py::object py_result = dac_module.attr("run_experiment")("lwr_phantom", config);
    python_s += Seconds(start);
  }
  state.counters["cpp_s"] = cpp_s / static_cast<double>(state.iterations());
  state.counters["python_s"] = python_s / static_cast<double>(state.iterations());
  state.counters["python_over_cpp"] = python_s / cpp_s;
}
BENCHMARK(BM_FlagshipRatio)->Unit(benchmark::kMillisecond)->Iterations(10);

void BM_FlagshipBlocksRatio(benchmark::State& state) {
  constexpr double kDuration = 5.0;
  py::module_ blocks = py::module_::import("flagship_blocks");
  py::object collect = py::module_::import("gc").attr("collect");
  py::dict run;
  run["duration"] = kDuration;
  py::dict overrides;
  overrides["run"] = run;
  double cpp_s = 0;
  double python_s = 0;
  for (auto _ : state) {
    cpp_s += CppFlagshipSeconds(kDuration);
    const auto start = std::chrono::steady_clock::now();
    {
      py::object py_result = blocks.attr("run_flagship")(blocks.attr("scenario_config")(overrides));
    }
    collect(1);  // the diagram freed (its Python objects' cycles need the collector)
    python_s += Seconds(start);
  }
  // Whatever a young collection left (objects promoted meanwhile) freed too, once.
  const auto start = std::chrono::steady_clock::now();
  collect();
  python_s += Seconds(start);
  state.counters["cpp_s"] = cpp_s / static_cast<double>(state.iterations());
  state.counters["python_s"] = python_s / static_cast<double>(state.iterations());
  state.counters["python_over_cpp"] = python_s / cpp_s;
}
BENCHMARK(BM_FlagshipBlocksRatio)->Unit(benchmark::kMillisecond)->Iterations(20);

void BM_LogToNumpy(benchmark::State& state) {
  constexpr double kSeconds = 100.0;  // 10^5 samples at 1 kHz
  py::tuple made = py::module_::import("__main__").attr("make_log_source")();
  py::object simulator = made[0];
  py::object logger = made[1];
  py::object context = made[2];
  const bool take = state.range(0) == 1;
  double t = 0;
  for (auto _ : state) {
    logger.attr("ClearLog")(context);
    t += kSeconds;
    simulator.attr("AdvanceTo")(t);
    const auto start = std::chrono::steady_clock::now();
    py::object arrays =
        take ? logger.attr("TakeLog")(context) : logger.attr("GetLog")(context).attr("data")();
    state.SetIterationTime(Seconds(start));
  }
  state.SetLabel(take ? "take" : "copy");
}
BENCHMARK(BM_LogToNumpy)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Iterations(300)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  py::scoped_interpreter interpreter;
  py::module_ main = py::module_::import("__main__");
  main.attr("PACKAGE_DIR") = DAC_PYTHON_PACKAGE_DIR;
  main.attr("EXAMPLES_DIR") = DAC_PYTHON_EXAMPLES_DIR;
  py::exec(kSetup);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
