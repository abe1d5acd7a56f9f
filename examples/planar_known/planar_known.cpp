// dac_planar_known — the paper's 2D simulation with known surface motion (§IV.A, Figs. 4–5):
// every constraint point moves on known sinusoids in x and y and the controller feeds that
// motion forward (eq. 15–16); the end effector's x follows a sinusoid. Writes
// DIR/planar_known.{csv,summary.json,snapshots.json,config.json,dot} and the plots.
//
//   dac_planar_known [--duration S] [--out DIR] [--config FILE] [--seed N] [--no-plots]
// (--seed is accepted for a uniform command line; this scenario has no random element.)
#include <CLI/CLI.hpp>

#include "dac/diagrams/experiments/experiment_runner.h"
#include "dac/diagrams/experiments/experiment_runs.h"
#include "examples/common/cli.h"

int main(int argc, char** argv) {
  namespace ex = dac::examples;
  namespace xp = dac::experiments;
  CLI::App app{"Planar arm on a surface with known sinusoidal motion (eq. 15-16; Figs. 4-5)"};
  xp::ExperimentOptions options;
  ex::AddCommonOptions(app, &options, false);
  CLI11_PARSE(app, argc, argv);
  ex::FinishCommonOptions(app, &options);
  return ex::RunMain("dac_planar_known", [&] {
    auto config = xp::LoadExperimentConfig<xp::PlanarKnownExampleConfig>(options);
    xp::PrintResult("dac_planar_known", xp::RunExperiment(xp::MakeExperimentRun(config), options));
  });
}
