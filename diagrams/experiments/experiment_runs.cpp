#include "dac/diagrams/experiments/experiment_runs.h"

#include <string>
#include <utility>

#include "dac/diagrams/lwr_phantom.h"
#include "dac/diagrams/planar_known_motion.h"
#include "dac/diagrams/planar_unknown_motion.h"
#include "dac/diagrams/plant_effects.h"

namespace dac::experiments {

ExperimentRun MakeExperimentRun(const LwrPhantomExampleConfig& config) {
  const bool predicted = config.scenario.predicted;
  return ExperimentRun{
      .name = "lwr_phantom",
      .title = std::string("LWR 4+ on the moving phantom, ") +
               (predicted ? "predicted motion (eq. 15)" : "unpredicted motion (eq. 17)"),
      .kind = "lwr",
      .experiment = diagrams::BuildLwrPhantom(config.scenario,
                                              diagrams::PlantRobotChoice(config.scenario.plant)),
      .run = config.run,
      .has_tracking = false,
      .has_settling = false,
      .f_engage = config.scenario.controller.engage_level,
      .f_disengage = config.scenario.controller.disengage_level,
      .config = DumpConfig(config)};
}

ExperimentRun MakeExperimentRun(const PlanarKnownExampleConfig& config) {
  return ExperimentRun{.name = "planar_known",
                       .title = "Planar arm, known surface motion (eq. 15-16)",
                       .kind = "planar",
                       .experiment = diagrams::BuildPlanarKnownMotion(config.scenario),
                       .run = config.run,
                       .has_tracking = true,
                       .has_settling = true,
                       .config = DumpConfig(config)};
}

ExperimentRun MakeExperimentRun(const PlanarUnknownExampleConfig& config) {
  return ExperimentRun{.name = "planar_unknown",
                       .title = "Planar arm, unknown surface motion (40 Hz updates, eq. 17)",
                       .kind = "planar",
                       .experiment = diagrams::BuildPlanarUnknownMotion(config.scenario),
                       .run = config.run,
                       .has_tracking = true,
                       .has_settling = false,
                       .config = DumpConfig(config)};
}

}  // namespace dac::experiments
