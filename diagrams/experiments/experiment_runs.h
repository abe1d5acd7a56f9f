#pragma once
/// The ExperimentRun of each experiment example: its name, plot title, what its summary reports
/// (tracking, settling), its diagram built from the config, and the effective config. The
/// examples' mains and the campaign's scenarios both make their runs here, so a campaign run is
/// the example's run.
///
///   lwr_phantom     BuildLwrPhantom with PlantRobotChoice(config.scenario.plant) (the plant
///                   section: Simbody, perturbed inertials, friction, noise, jitter)
///   planar_known    BuildPlanarKnownMotion; reports tracking and settling
///   planar_unknown  BuildPlanarUnknownMotion; reports tracking

#include "dac/diagrams/experiments/experiment_configs.h"
#include "dac/diagrams/experiments/experiment_runner.h"

namespace dac::experiments {

ExperimentRun MakeExperimentRun(const LwrPhantomExampleConfig& config);
ExperimentRun MakeExperimentRun(const PlanarKnownExampleConfig& config);
ExperimentRun MakeExperimentRun(const PlanarUnknownExampleConfig& config);

}  // namespace dac::experiments
