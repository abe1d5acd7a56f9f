// dac_bench_visualization — what the Visualizer adds to a real-time tick, and what the feed's
// surface extraction costs.
//
//   BM_ControlTick/without  baseline: the LWR's 1 kHz hands-on control diagram (a moving robot
//                           state → RobotDynamicsEvaluator → HandsOnController ← MetaballField over
//                           1000 points, a zero-order hold on the torque) under the
//                           RealtimeExecutor, free run (TickSource::kExternal, nothing blocking);
//                           1000 ticks per iteration
//   BM_ControlTick/with     the same diagram and a Visualizer (publish every 33 ticks) fed from it
//                           "per_tick" is the time per tick; "p50_ns"/"p99_ns" the executor's
//                           compute-time histogram (100 ns bins) over every tick run
//   BM_Publish              manual time: one publish of a Visualizer alone (7 joints, a 1000-point
//                           cloud that stays still), timed one by one; "p99_ns" over the publishes
//   BM_PublishMovingCloud   the same with the cloud moved before each publish (so it is copied)
//   BM_ExtractSurface/N     ExtractLevelSurface over ChooseSurfaceRegion of an N-point patch
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "dac/hardware/realtime/realtime_executor.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/control/hands_on_controller.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/event_engine.h"
#include "dac/systems/multibody/robot_dynamics_evaluator.h"
#include "dac/systems/primitives/constant_vector_source.h"
#include "dac/systems/primitives/zero_order_hold.h"
#include "dac/systems/visualization/level_surface.h"
#include "dac/systems/visualization/visualizer.h"
#include "support/moving_lwr_state.h"

namespace {

namespace sys = dac::systems;
namespace ctl = dac::control;
using dac::multibody::RobotDynamics;
using dac::multibody::RobotState;

using dac::test_support::lwr_tick::kTick;
using dac::test_support::lwr_tick::Lwr;
using dac::test_support::lwr_tick::MovingState;
using dac::test_support::lwr_tick::NominalQ;
constexpr int kTicks = 1000;

/// N points on a horizontal grid of spacing 2.5 mm, 3 mm under the tool at the nominal q.
dac::constraints::PointCloud CloudUnderTool(int num_points) {
  auto ws = Lwr().MakeWorkspace();
  RobotDynamics d(7);
  Lwr().ComputeDynamics(ws, NominalQ(), Eigen::VectorXd::Zero(7), d);
  const int rows = static_cast<int>(std::lround(4.0 * std::sqrt(num_points / 10.0)));
  const int cols = num_points / rows;
  Eigen::Matrix3Xd p(3, rows * cols);
  int k = 0;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      p.col(k++) = d.tool_position +
                   Eigen::Vector3d((i - rows / 2 + 0.5) * 0.0025, (j - cols / 2) * 0.0025, -0.003);
    }
  }
  return dac::constraints::PointCloud(p);
}

/// The tool position of a RobotDynamics, as a vector[3].
class ToolPosition final : public sys::LeafSystem {
 public:
  ToolPosition()
      : u_(DeclareAbstractInputPort<RobotDynamics>("dynamics", RobotDynamics(7))),
        y_(DeclareVectorOutputPort("x", 3, [this](const sys::Context& c, Eigen::VectorXd* x) {
          *x = u_.Eval(c).tool_position;
        })) {}
  const sys::InputPortOf<RobotDynamics>& get_input_port() const { return u_; }
  const sys::OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }

 private:
  sys::InputPortOf<RobotDynamics> u_;
  sys::OutputPortOf<Eigen::VectorXd> y_;
};

std::unique_ptr<sys::Diagram> ControlDiagram(bool with_visualizer) {
  ctl::HandsOnControllerOptions o;
  o.disengage_level = 1.0;  // stays constrained (see control_bench.cpp)
  o.use_witnesses = false;  // the executor runs no witnesses: the periodic update switches
  sys::DiagramBuilder b;
  auto* state = b.AddNamedSystem<MovingState>("state");
  auto* robot = b.AddNamedSystem<dac::multibody::RobotDynamicsEvaluator>("robot", Lwr());
  auto* metaballs = b.AddNamedSystem<dac::constraints::MetaballField>(
      "metaballs", dac::constraints::ImplicitFieldOptions{});
  auto* controller = b.AddNamedSystem<ctl::HandsOnController>("controller", 7, o);
  auto* hold = b.AddNamedSystem<sys::ZeroOrderHold>("hold", kTick, 7);
  b.Connect(state->get_output_port(), robot->get_robot_state_input_port());
  b.Connect(state->get_output_port(), controller->get_robot_state_input_port());
  b.Connect(robot->get_dynamics_output_port(), controller->get_dynamics_input_port());
  b.FixInput(metaballs->get_cloud_input_port(), CloudUnderTool(1000));
  b.Connect(metaballs->get_field_output_port(), controller->get_field_input_port());
  b.Connect(controller->get_torque_output_port(), hold->get_input_port());
  if (with_visualizer) {
    dac::visualization::VisualizerOptions vo;
    vo.publish_period = dac::visualization::PublishPeriodForTick(1.0 / 30.0, kTick);
    auto* viz = b.AddNamedSystem<dac::visualization::Visualizer>("viz", 7, vo);
    auto* tool = b.AddNamedSystem<ToolPosition>("tool");
    auto* zero3 = b.AddNamedSystem<sys::ConstantVectorSource>("zero3", Eigen::VectorXd::Zero(3));
    b.Connect(robot->get_dynamics_output_port(), tool->get_input_port());
    b.Connect(state->get_output_port(), viz->get_robot_state_input_port());
    b.Connect(tool->get_output_port(), viz->get_tool_position_input_port());
    b.Connect(metaballs->get_field_output_port(), viz->get_field_input_port());
    b.Connect(controller->get_mode_output_port(), viz->get_engaged_input_port());
    b.Connect(zero3->get_output_port(), viz->get_user_force_input_port());
    b.Connect(controller->get_level_set_output_port(), viz->get_level_set_input_port());
  }
  return b.Build(with_visualizer ? "control_with_viz" : "control");
}

void BM_ControlTick(benchmark::State& state) {
  const bool with = state.range(0) != 0;
  auto diagram = ControlDiagram(with);
  dac::hardware::RealtimeExecutorConfig config;
  config.tick_source = dac::hardware::TickSource::kExternal;
  config.realtime = dac::hardware::RealtimeConfig::kIgnore;
  config.histogram_bin_width = std::chrono::nanoseconds(100);
  config.histogram_bins = 100'000;  // 0…10 ms
  dac::hardware::RealtimeExecutor executor(*diagram, nullptr, config);
  executor.Initialize();
  executor.Run(0.1);  // first ticks: the field's index, lazy buffers
  const auto& compute = executor.statistics().compute_time;
  for (auto _ : state) {
    executor.Run(kTicks * kTick);
    benchmark::DoNotOptimize(executor.statistics().ticks);
  }
  state.counters["per_tick"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kTicks,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["p50_ns"] = static_cast<double>(compute.Percentile(0.50));
  state.counters["p99_ns"] = static_cast<double>(compute.Percentile(0.99));
  state.counters["max_ns"] = static_cast<double>(compute.max_ns());
}
BENCHMARK(BM_ControlTick)->ArgName("with_visualizer")->Arg(0)->Arg(1);

/// A Visualizer alone, its inputs fixed, run through the event engine one publish at a time.
void Publishes(benchmark::State& state, bool move_cloud) {
  const double period = 1.0 / 30.0;
  dac::visualization::Visualizer viz(7, {.publish_period = period});
  auto context = viz.CreateDefaultContext();
  viz.get_robot_state_input_port().FixValue(context.get(),
                                            RobotState{NominalQ(), Eigen::VectorXd::Zero(7)});
  viz.get_tool_position_input_port().FixValue(context.get(), Eigen::Vector3d(0.5, 0.1, 0.3));
  viz.get_user_force_input_port().FixValue(context.get(), Eigen::Vector3d(1, 2, 3));
  viz.get_engaged_input_port().FixValue(context.get(), Eigen::VectorXd::Ones(1));
  viz.get_level_set_input_port().FixValue(context.get(), Eigen::VectorXd::Constant(1, 0.01));
  const dac::constraints::ImplicitField field(CloudUnderTool(1000), {});
  viz.get_field_input_port().FixValue(context.get(), field);
  // Two frames of the cloud, 0.1 mm apart, fixed in turn (outside the timed region).
  dac::constraints::ImplicitField moved = field;
  dac::constraints::FrameMotion motion;
  motion.translation.x() = 1e-4;
  moved.SetFrameMotion(motion);
  sys::EventEngine engine(viz, context.get());
  std::vector<double> ns;
  ns.reserve(1'000'000);
  std::int64_t k = 0;
  for (auto _ : state) {
    context->SetTime(static_cast<double>(k++) * period);
    if (move_cloud) viz.get_field_input_port().FixValue(context.get(), k % 2 ? moved : field);
    const auto start = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(engine.RunPeriodicEventsDue());
    const auto stop = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(stop - start).count();
    state.SetIterationTime(elapsed);
    if (ns.size() < ns.capacity()) ns.push_back(elapsed * 1e9);
  }
  std::sort(ns.begin(), ns.end());
  if (!ns.empty()) {
    state.counters["p50_ns"] = ns[ns.size() / 2];
    state.counters["p99_ns"] =
        ns[static_cast<std::size_t>(0.99 * static_cast<double>(ns.size() - 1))];
  }
  state.counters["frames"] = static_cast<double>(viz.channel()->frames_written());
}

void BM_Publish(benchmark::State& state) { Publishes(state, false); }
BENCHMARK(BM_Publish)->UseManualTime();
void BM_PublishMovingCloud(benchmark::State& state) { Publishes(state, true); }
BENCHMARK(BM_PublishMovingCloud)->UseManualTime();

void BM_ExtractSurface(benchmark::State& state) {
  const dac::constraints::ImplicitField field(CloudUnderTool(static_cast<int>(state.range(0))), {});
  const auto region = dac::visualization::ChooseSurfaceRegion(field);
  std::size_t triangles = 0;
  for (auto _ : state) {
    const auto mesh = dac::visualization::ExtractLevelSurface(
        field, region.box, region.cell_size, dac::visualization::kConstraintSurfaceLevel);
    triangles = mesh.num_triangles();
    benchmark::DoNotOptimize(mesh.indices.data());
  }
  const Eigen::Array3d cells = (region.box.sizes().array() / region.cell_size).ceil();
  state.counters["cells"] = cells.prod();
  state.counters["triangles"] = static_cast<double>(triangles);
}
BENCHMARK(BM_ExtractSurface)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
