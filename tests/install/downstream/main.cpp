// A user's program: ẋ = −x through an Integrator and a Gain, simulated for 1 s.
#include <cmath>
#include <cstdio>

#include <dac/systems/analysis/simulator.h>
#include <dac/systems/framework/diagram_builder.h>
#include <dac/systems/primitives/gain.h>
#include <dac/systems/primitives/integrator.h>

int main() {
  using namespace dac::systems;
  DiagramBuilder builder;
  auto* integrator = builder.AddNamedSystem<Integrator>("x", Eigen::VectorXd::Ones(1));
  auto* gain = builder.AddNamedSystem<Gain>("minus_one", -1.0, 1);
  builder.Connect(integrator->get_output_port(), gain->get_input_port());
  builder.Connect(gain->get_output_port(), integrator->get_input_port());
  auto diagram = builder.Build("decay");
  SimulatorConfig config;
  config.relative_tolerance = 1e-9;
  config.absolute_tolerance = 1e-12;
  Simulator simulator(*diagram, nullptr, config);
  simulator.AdvanceTo(1.0);
  const double x = simulator.get_context().get_continuous_state()[0];
  std::printf("x(1) = %.6f\n", x);
  // The check (run_downstream.cmake also matches the printed value): x(1) = e^{-1}.
  return std::abs(x - std::exp(-1.0)) < 1e-6 ? 0 : 1;
}
