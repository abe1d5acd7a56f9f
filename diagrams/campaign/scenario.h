#pragma once
/// Scenario — a campaign's view of one experiment example (dac_lwr_phantom, dac_planar_known,
/// dac_planar_unknown): its config (the example's config struct and field list, read through
/// ConfigReader exactly as `--config FILE` is) and its run without files (SimulateExperiment).
/// A config that a scenario reads here, written by Effective(), is a `--config` file for the
/// example program, which then simulates the same run.
///
/// The LWR scenario's robot is the example's: PlantRobotChoice of its plant section
/// (dac/diagrams/plant_effects.h).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dac/diagrams/experiments/config_io.h"
#include "dac/diagrams/experiments/experiment_runner.h"

namespace dac::campaign {

class Scenario {
 public:
  virtual ~Scenario() = default;
  virtual const std::string& name() const = 0;  ///< e.g. "lwr_phantom"
  std::string program() const { return "dac_" + name(); }
  /// The effective config of the scenario's defaults (ConfigWriter).
  virtual nlohmann::json DefaultConfig() const = 0;
  /// Reads `tree` over the defaults (throws experiments::ConfigError naming the key) and returns
  /// the effective config.
  virtual nlohmann::json Effective(const experiments::ConfigTree& tree) const = 0;
  /// Reads `tree` and builds the run's diagram, which opens every file the run reads (the arm's
  /// URDF, a surface template); throws the builder's error (which names the key and the file).
  virtual void Build(const experiments::ConfigTree& tree) const = 0;
  /// Reads `tree`, builds the diagram and simulates it without files or snapshots.
  virtual experiments::SimulationResult Simulate(const experiments::ConfigTree& tree) const = 0;
};

/// The scenario called `name`; throws std::invalid_argument listing the known ones.
const Scenario& FindScenario(const std::string& name);
std::vector<std::string> ScenarioNames();

}  // namespace dac::campaign
