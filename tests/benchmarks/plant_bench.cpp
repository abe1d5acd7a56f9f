// dac_bench_plant — simulating the LWR 4+ MultibodyPlant alone under a 1 kHz sampled torque, as a
// controller would drive it: 10 s of simulated time per run, reported as real-time factor
// (simulated seconds per wall second), integrator steps and RHS (derivative) evaluations.
//
//   torque = ZeroOrderHold(1 ms) of  g(q) + A(q) α(t),  α_i(t) = 2 rad/s² sin(2π 0.5 t + i)
//   (gravity compensation plus a small sinusoidal joint acceleration, from the plant's
//   "dynamics" output, sampled every millisecond)
//
//   BM_LwrPlantZoh/<integrator>/<armature>/<damping>
//     integrator 0  CVODE Adams + fixed point  (NonStiffConfig(): rtol 1e-4, atol 1e-7)
//                1  CVODE BDF + Newton         (same tolerances)
//                2  ARKODE explicit RK         (same tolerances)
//     armature   0  none (A(7,7) ≈ 8.7e-5 kg m²)
//                1  Lwr4PlusArmatureEstimate() (estimates, see robot_model.h)
//     damping    0  D = 0;  1  D = 0.5 N m s/rad on every joint
//
// The three integrators are each other's baselines. One iteration per run (10 s of simulated
// time each); counters: rtf, steps, rhs, rhs_per_ms.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/multibody_plant.h"
#include "dac/systems/primitives/zero_order_hold.h"

namespace {

namespace mb = dac::multibody;
namespace sys = dac::systems;

const std::string kLwr = std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/lwr4plus.urdf";

/// τ = g(q) + A(q) α(t): the benchmark's stand-in for a 1 kHz controller.
///   input "dynamics" (RobotDynamics), output "torque" (vector[n]).
class GravityPlusSine final : public sys::LeafSystem {
 public:
  explicit GravityPlusSine(int n)
      : n_(n),
        alpha_(n),
        dynamics_(DeclareAbstractInputPort<mb::RobotDynamics>("dynamics", mb::RobotDynamics(n))),
        torque_(DeclareVectorOutputPort(
            "torque", n, &GravityPlusSine::Calc,
            {sys::DependencyTicket::time(), sys::DependencyTicket::input(dynamics_)})) {}
  const sys::InputPortOf<mb::RobotDynamics>& get_dynamics_input_port() const { return dynamics_; }
  const sys::OutputPortOf<Eigen::VectorXd>& get_torque_output_port() const { return torque_; }

 private:
  void Calc(const sys::Context& context, Eigen::VectorXd* out) const {
    const mb::RobotDynamics& d = dynamics_.Eval(context);
    const double t = context.get_time();
    for (int i = 0; i < n_; ++i) alpha_[i] = 2.0 * std::sin(2.0 * M_PI * 0.5 * t + i);
    out->noalias() = d.mass_matrix * alpha_;
    *out += d.gravity;
  }
  int n_;
  mutable Eigen::VectorXd alpha_;  // scratch (single-threaded benchmark)
  sys::InputPortOf<mb::RobotDynamics> dynamics_;
  sys::OutputPortOf<Eigen::VectorXd> torque_;
};

void BM_LwrPlantZoh(benchmark::State& state) {
  const int scheme = static_cast<int>(state.range(0));
  mb::RobotModelOptions model_options;
  if (state.range(1) != 0) model_options.armature = mb::Lwr4PlusArmatureEstimate();
  const mb::RobotModel model = mb::RobotModel::FromUrdfFile(kLwr, model_options);
  mb::MultibodyPlantOptions options;
  options.joint_damping = Eigen::VectorXd::Constant(7, state.range(2) != 0 ? 0.5 : 0.0);
  options.initial_positions.resize(7);
  options.initial_positions << 0.2, 0.6, -0.3, -1.1, 0.4, 0.7, 0.1;

  sys::DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<mb::MultibodyPlant>("plant", model, options);
  auto* controller = builder.AddNamedSystem<GravityPlusSine>("controller", 7);
  auto* hold = builder.AddNamedSystem<sys::ZeroOrderHold>("hold", 0.001, 7);
  builder.Connect(plant->get_dynamics_output_port(), controller->get_dynamics_input_port());
  builder.Connect(controller->get_torque_output_port(), hold->get_input_port());
  builder.Connect(hold->get_output_port(), plant->get_torque_input_port());
  builder.FixInput(plant->get_tool_force_input_port(), Eigen::VectorXd::Zero(3));
  auto diagram = builder.Build("lwr_zoh");

  sys::SimulatorConfig config = sys::NonStiffConfig();
  config.progress_bar = false;
  if (scheme == 1) {
    config.integrator = sys::IntegratorScheme::kCvodeBdf;
    config.nonlinear_solver = sys::NonlinearSolverType::kNewton;
  } else if (scheme == 2) {
    config.integrator = sys::IntegratorScheme::kArkodeExplicitRk;
  }
  const double t_end = 10.0;
  sys::SimulatorStatistics stats;
  Eigen::VectorXd q_end;
  for (auto _ : state) {
    sys::Simulator simulator(*diagram, nullptr, config);
    simulator.Initialize();
    simulator.AdvanceTo(t_end);
    stats = simulator.get_statistics();
    q_end = plant->GetPositions(simulator.get_context());
  }
  const char* names[] = {"adams+fixed-point", "bdf+newton", "arkode-erk"};
  state.SetLabel(std::string(names[scheme]) + (state.range(1) ? ", armature" : ", no armature") +
                 (state.range(2) ? ", D=0.5" : ", D=0"));
  state.counters["rtf"] = t_end / stats.wall_time_s;
  state.counters["steps"] = static_cast<double>(stats.steps);
  state.counters["rhs"] = static_cast<double>(stats.rhs_evaluations);
  state.counters["rhs_per_ms"] = static_cast<double>(stats.rhs_evaluations) / (t_end * 1000.0);
  state.counters["q_drift"] = (q_end - options.initial_positions).lpNorm<Eigen::Infinity>();
}
BENCHMARK(BM_LwrPlantZoh)
    ->ArgsProduct({{0, 1, 2}, {0, 1}, {0, 1}})
    ->ArgNames({"integrator", "armature", "damping"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
