// dac_planar_known — the paper's 2D simulation with known surface motion (§IV.A, Figs. 4–5):
// every constraint point moves on known sinusoids in x and y and the controller feeds that
// motion forward (eq. 15–16); the end effector's x follows a sinusoid. Writes
// DIR/planar_known.{csv,summary.json,snapshots.json,config.json,dot} and the plots.
//
//   dac_planar_known [--duration S] [--out DIR] [--config FILE] [--seed N] [--no-plots]
// (--seed is accepted for a uniform command line; this scenario has no random element.)
#include <CLI/CLI.hpp>

#include "examples/common/experiment_runner.h"
#include "examples/common/experiment_runs.h"

int main(int argc, char** argv) {
  namespace ex = dac::examples;
  CLI::App app{"Planar arm on a surface with known sinusoidal motion (eq. 15-16; Figs. 4-5)"};
  ex::CommonOptions options;
  ex::AddCommonOptions(app, &options, false);
  CLI11_PARSE(app, argc, argv);
  ex::FinishCommonOptions(app, &options);
  return ex::RunMain("dac_planar_known", [&] {
    auto config = ex::LoadExampleConfig<ex::PlanarKnownExampleConfig>(options);
    ex::PrintResult("dac_planar_known", ex::RunExperiment(ex::MakeExperimentRun(config), options));
  });
}
