// dac_planar_unknown — the paper's 2D simulation with unknown surface motion (§IV.A, Figs. 2–3):
// the planar arm's end effector held on a surface seen at 40 Hz (eq. 17) while its x follows a
// sinusoid. Writes DIR/planar_unknown.{csv,summary.json,snapshots.json,config.json,dot} and the
// plots (see dac/diagrams/experiments/experiment_runner.h).
//
//   dac_planar_unknown [--duration S] [--out DIR] [--config FILE] [--seed N] [--no-plots]
#include <CLI/CLI.hpp>

#include "dac/diagrams/experiments/experiment_runner.h"
#include "dac/diagrams/experiments/experiment_runs.h"
#include "examples/common/cli.h"

int main(int argc, char** argv) {
  namespace ex = dac::examples;
  namespace xp = dac::experiments;
  CLI::App app{"Planar arm on a surface seen at 40 Hz (unknown motion, eq. 17; Figs. 2-3)"};
  xp::ExperimentOptions options;
  ex::AddCommonOptions(app, &options, false);
  CLI11_PARSE(app, argc, argv);
  ex::FinishCommonOptions(app, &options);
  return ex::RunMain("dac_planar_unknown", [&] {
    auto config = xp::LoadExperimentConfig<xp::PlanarUnknownExampleConfig>(options);
    if (options.seed_given) config.scenario.sensor.seed = options.seed;
    xp::PrintResult("dac_planar_unknown",
                    xp::RunExperiment(xp::MakeExperimentRun(config), options));
  });
}
