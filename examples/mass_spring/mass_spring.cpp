// dac_mass_spring — a mass-spring-damper built from primitives, under a 1 kHz sampled PD
// controller that tracks a sine. Writes the log (CSV), a plot (PNG) and the diagram (DOT, PNG).
//
//   dac_mass_spring --duration 10 --out out
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "dac/diagrams/experiments/output_files.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/gain.h"
#include "dac/systems/primitives/integrator.h"
#include "dac/systems/primitives/multiplexer.h"
#include "dac/systems/primitives/sine.h"
#include "dac/systems/primitives/vector_logger.h"
#include "dac/systems/primitives/zero_order_hold.h"

using namespace dac::systems;

namespace {

// m ẍ = u − k x − c ẋ, as two integrators closed through a gain row.
std::unique_ptr<Diagram> MassSpring(double mass, double stiffness, double damping) {
  DiagramBuilder builder;
  auto* forces = builder.AddNamedSystem<Multiplexer>("forces", 3);  // [u, x, v]
  Eigen::MatrixXd row(1, 3);
  row << 1.0 / mass, -stiffness / mass, -damping / mass;
  auto* acceleration = builder.AddNamedSystem<Gain>("acceleration", row);
  auto* velocity = builder.AddNamedSystem<Integrator>("velocity", 1);
  auto* position = builder.AddNamedSystem<Integrator>("position", 1);
  builder.Connect(forces->get_output_port(), acceleration->get_input_port());
  builder.Connect(acceleration->get_output_port(), velocity->get_input_port());
  builder.Connect(velocity->get_output_port(), position->get_input_port());
  builder.Connect(position->get_output_port(), forces->get_input_port(1));
  builder.Connect(velocity->get_output_port(), forces->get_input_port(2));
  builder.ExportInput(forces->get_input_port(0), "force");
  builder.ExportOutput(position->get_output_port(), "x");
  builder.ExportOutput(velocity->get_output_port(), "v");
  return builder.Build("mass_spring");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"A mass-spring-damper under a 1 kHz sampled PD controller tracking a sine"};
  double duration = 10.0;
  std::string out = "out";
  double kp = 400.0, kd = 40.0;
  app.add_option("--duration", duration, "simulated time (s)")->check(CLI::PositiveNumber);
  app.add_option("--out", out, "output folder");
  app.add_option("--kp", kp, "proportional gain (N/m)")->check(CLI::NonNegativeNumber);
  app.add_option("--kd", kd, "derivative gain (N s/m)")->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  try {
    DiagramBuilder builder;
    auto* plant = builder.AddSystem(MassSpring(1.0, 10.0, 0.5));
    auto* reference = builder.AddNamedSystem<Sine>("reference", 0.1, 2 * M_PI * 0.5, 0.0, 1);
    auto* measured = builder.AddNamedSystem<Multiplexer>("measured", 3);  // [r, x, v]
    auto* sampler = builder.AddNamedSystem<ZeroOrderHold>("sampler", 0.001, 3);
    Eigen::MatrixXd pd(1, 3);
    pd << kp, -kp, -kd;
    auto* controller = builder.AddNamedSystem<Gain>("pd_controller", pd);
    auto* logged = builder.AddNamedSystem<Multiplexer>("logged", 4);
    auto* logger = builder.AddNamedSystem<VectorLogger>("logger", 4, 0.001);
    builder.Connect(reference->get_value_output_port(), measured->get_input_port(0));
    builder.Connect(plant->GetOutputPort("x"), measured->get_input_port(1));
    builder.Connect(plant->GetOutputPort("v"), measured->get_input_port(2));
    builder.Connect(measured->get_output_port(), sampler->get_input_port());
    builder.Connect(sampler->get_output_port(), controller->get_input_port());
    builder.Connect(controller->get_output_port(), plant->GetInputPort("force"));
    builder.Connect(reference->get_value_output_port(), logged->get_input_port(0));
    builder.Connect(plant->GetOutputPort("x"), logged->get_input_port(1));
    builder.Connect(plant->GetOutputPort("v"), logged->get_input_port(2));
    builder.Connect(controller->get_output_port(), logged->get_input_port(3));
    builder.Connect(logged->get_output_port(), logger->get_input_port());
    auto diagram = builder.Build("mass_spring_pd");

    Simulator simulator(*diagram, nullptr, NonStiffConfig());
    simulator.AdvanceTo(duration);

    const std::filesystem::path dir(out);
    std::filesystem::create_directories(dir);
    const auto csv = dir / "mass_spring.csv";
    logger->WriteCsv(logger->GetMyContextFromRoot(simulator.get_context()), csv.string(),
                     {"x_des", "x", "v", "u"});
    const auto diagram_files = dac::experiments::WriteDiagram(*diagram, dir, "mass_spring");
    const auto plot = dir / "mass_spring.png";
    dac::experiments::RunPlot({"--csv", csv.string(), "--out", plot.string(), "--title",
                               "Mass-spring under a 1 kHz PD controller", "--panel", "x_des,x:m",
                               "--panel", "u:N"});
    const auto& stats = simulator.get_statistics();
    std::cout << "simulated " << duration << " s in " << stats.wall_time_s << " s wall ("
              << duration / stats.wall_time_s << "x real time); " << stats.ToString() << "\n"
              << "wrote " << csv.string() << ", " << plot.string() << ", "
              << diagram_files.dot.string() << ", " << diagram_files.png.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "dac_mass_spring: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
