// dac_lwr_phantom — the paper's hands-on experiment (§III.D, §IV.B, Figs. 6–7), simulated: the
// LWR 4+ under the hands-on controller over a gel phantom moving ≈ 1 cm at 0.45 Hz; a simulated
// operator brings the tool to the surface, pushes with up to 20 N, slides, and pulls away.
// --predicted: the controller uses the phantom's known motion (eq. 15); --unpredicted (default):
// the two markers, moving the phantom's rest surface, sampled at 40 Hz (eq. 17).
// The config's plant section makes the simulated arm differ from the controller's model
// (Simbody's dynamics, perturbed inertials, friction, torque noise, command jitter); --seed sets
// the sensor's and the plant's seeds.
// Writes DIR/lwr_phantom.{csv,summary.json,snapshots.json,config.json,dot} and the plots, and
// prints the summary and where the files are.
//
//   dac_lwr_phantom [--duration S] [--out DIR] [--config FILE] [--seed N]
//                   [--predicted | --unpredicted] [--no-plots]
#include <CLI/CLI.hpp>

#include "dac/diagrams/experiments/experiment_runner.h"
#include "dac/diagrams/experiments/experiment_runs.h"
#include "examples/common/cli.h"

int main(int argc, char** argv) {
  namespace ex = dac::examples;
  namespace xp = dac::experiments;
  CLI::App app{"LWR 4+ hands-on run over a moving phantom (Figs. 6-7)"};
  xp::ExperimentOptions options;
  ex::AddCommonOptions(app, &options, true);
  CLI11_PARSE(app, argc, argv);
  ex::FinishCommonOptions(app, &options);
  return ex::RunMain("dac_lwr_phantom", [&] {
    auto config = xp::LoadExperimentConfig<xp::LwrPhantomExampleConfig>(options);
    // One seed reproduces all of a run's randomness: the sensor's and the plant's.
    if (options.seed_given) {
      config.scenario.sensor.seed = options.seed;
      config.scenario.plant.seed = options.seed;
    }
    if (options.predicted) config.scenario.predicted = true;
    if (options.unpredicted) config.scenario.predicted = false;
    xp::PrintResult("dac_lwr_phantom", xp::RunExperiment(xp::MakeExperimentRun(config), options));
  });
}
