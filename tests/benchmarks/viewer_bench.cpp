// dac_bench_viewer — what the browser viewer costs the flagship simulation: the LWR phantom
// experiment (diagrams::BuildLwrPhantom, default config) simulated for kDuration s of sim time
// under the Simulator (NonStiffConfig),
//
//   BM_Flagship/without  baseline: the experiment diagram alone
//   BM_Flagship/with     the same diagram with a Visualizer on its exported outputs publishing at
//                        30 Hz, its ViewerFeed thread (link poses, the surface at ≤ 5 Hz, JSON),
//                        a ViewerServer on 127.0.0.1 and one SSE client reading /events (an
//                        httplib client thread); timed: the simulation and the feed's Flush
//   BM_FlagshipRatio     the two in turn, once each per iteration; counters: the medians of the
//                        per-turn wall times and of their ratios (robust to a noisy machine: both
//                        runs of a turn share its slow or fast phases): "with/without" the
//                        simulation alone, "drained/without" until the feed has also handed the
//                        last frame to the server (Flush), "sim_thread_cpu_with/without" the
//                        simulating thread's CPU time (what the Visualizer's publishes cost it;
//                        the feed, server and client run on other threads, so on a loaded
//                        2-core machine the wall-time ratios also show their competition)
// Building the diagrams, starting the threads and connecting the client are not timed.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "dac/diagrams/lwr_phantom.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/analysis/simulator_config.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/visualization/robot_visuals.h"
#include "dac/systems/visualization/viewer_feed.h"
#include "dac/systems/visualization/viewer_server.h"
#include "dac/systems/visualization/visualizer.h"
// Last: <httplib.h> pulls in <resolv.h>, whose macros break Eigen headers included after it.
#include <httplib.h>

namespace {

namespace vis = dac::visualization;
constexpr double kDuration = 3.0;  // s of sim time

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// The flagship alone, or with the whole viewer attached.
class Flagship {
 public:
  explicit Flagship(bool with_viewer) {
    const auto config = dac::diagrams::LwrPhantomConfig::Default();
    dac::diagrams::ExperimentDiagram e = dac::diagrams::BuildLwrPhantom(config);
    if (!with_viewer) {
      diagram_ = std::move(e.diagram);
    } else {
      dac::systems::DiagramBuilder b;
      const dac::systems::Diagram& x = *e.diagram;
      b.AddSystem(std::move(e.diagram));
      auto* v = b.AddNamedSystem<vis::Visualizer>("viewer", e.model.num_joints());
      b.Connect(x.GetOutputPort("robot_state"), v->get_robot_state_input_port());
      b.Connect(x.GetOutputPort("tool_position"), v->get_tool_position_input_port());
      b.Connect(x.GetOutputPort("field"), v->get_field_input_port());
      b.Connect(x.GetOutputPort("engaged"), v->get_engaged_input_port());
      b.Connect(x.GetOutputPort("user_force"), v->get_user_force_input_port());
      b.Connect(x.GetOutputPort("level_set"), v->get_level_set_input_port());
      diagram_ = b.Build("flagship_with_viewer");
      server_ = std::make_shared<vis::ViewerServer>();
      feed_ = std::make_unique<vis::ViewerFeed>(v->channel(), e.model,
                                                vis::LoadRobotVisuals(config.arm.urdf, e.model));
      feed_->AddSink(server_);
      feed_->Start();
      client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
      reader_ = std::thread([this] {
        client_->Get("/events", [this](const char*, std::size_t size) {
          received_ += size;
          return !stop_.load();
        });
      });
      while (server_->num_clients() < 1) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    simulator_ = std::make_unique<dac::systems::Simulator>(*diagram_, nullptr,
                                                           dac::systems::NonStiffConfig());
    simulator_->Initialize();
  }

  ~Flagship() {
    if (feed_) feed_->Stop();
    stop_ = true;
    if (server_) server_->Stop();
    if (reader_.joinable()) reader_.join();
  }

  /// The timed part: kDuration s of simulation. Returns its wall time, that of the feed's
  /// remaining work after it (Flush: every frame handed to the server), and the simulating
  /// thread's CPU time, in s.
  std::array<double, 3> Run() {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = ThreadCpuSeconds();
    simulator_->AdvanceTo(kDuration);
    const double cpu = ThreadCpuSeconds() - cpu_start;
    const auto simulated = std::chrono::steady_clock::now();
    if (feed_) feed_->Flush();
    const auto flushed = std::chrono::steady_clock::now();
    return {std::chrono::duration<double>(simulated - start).count(),
            std::chrono::duration<double>(flushed - simulated).count(), cpu};
  }

  std::size_t received() const { return received_.load(); }

 private:
  std::unique_ptr<dac::systems::Diagram> diagram_;
  std::unique_ptr<dac::systems::Simulator> simulator_;
  std::shared_ptr<vis::ViewerServer> server_;
  std::unique_ptr<vis::ViewerFeed> feed_;
  std::unique_ptr<httplib::Client> client_;
  std::thread reader_;
  std::atomic<bool> stop_{false};
  std::atomic<std::size_t> received_{0};
};

void BM_Flagship(benchmark::State& state) {
  const bool with_viewer = state.range(0) != 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto f = std::make_unique<Flagship>(with_viewer);
    state.ResumeTiming();
    f->Run();
    state.PauseTiming();
    f.reset();
    state.ResumeTiming();
  }
  state.counters["sim_s"] = kDuration;
}

double Median(std::vector<double> x) {
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
  return x[x.size() / 2];
}

void BM_FlagshipRatio(benchmark::State& state) {
  std::vector<double> without, with, drained, ratio, drained_ratio, cpu_ratio;
  std::size_t received = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto a = std::make_unique<Flagship>(false);
    auto b = std::make_unique<Flagship>(true);
    state.ResumeTiming();
    const auto ra = a->Run();
    const auto rb = b->Run();
    state.PauseTiming();
    received = b->received();
    a.reset();
    b.reset();
    state.ResumeTiming();
    without.push_back(ra[0]);
    with.push_back(rb[0]);
    drained.push_back(rb[0] + rb[1]);
    ratio.push_back(rb[0] / ra[0]);
    drained_ratio.push_back((rb[0] + rb[1]) / ra[0]);
    cpu_ratio.push_back(rb[2] / ra[2]);
  }
  state.counters["without_ms"] = 1e3 * Median(without);
  state.counters["with_ms"] = 1e3 * Median(with);
  state.counters["with_drained_ms"] = 1e3 * Median(drained);
  state.counters["with/without"] = Median(ratio);
  state.counters["drained/without"] = Median(drained_ratio);
  state.counters["sim_thread_cpu_with/without"] = Median(cpu_ratio);
  state.counters["sse_bytes"] = static_cast<double>(received);
}

BENCHMARK(BM_Flagship)
    ->ArgName("with_viewer")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
BENCHMARK(BM_FlagshipRatio)->Unit(benchmark::kMillisecond)->Iterations(9);

}  // namespace

BENCHMARK_MAIN();
