#pragma once
/// RunExperiment — what the three experiment examples share after parsing their options: wrap
/// the experiment diagram with a RunRecorder, simulate it (NonStiffConfig) with snapshots at the
/// configured instants, and write into DIR:
///
///   <name>.csv              the run log (RunLog columns)
///   <name>.summary.json     the figures of the run (RunSummary)
///   <name>.snapshots.json   arm, constraint points and the field on a grid at each snapshot time
///   <name>.config.json      the effective config
///   <name>.dot, <name>_diagram.png   the diagram (graphviz)
///   <name>.html             the run in the browser viewer: one self-contained replay page
///                           (dac/diagrams/experiments/viewer_attachment.h; --viewer serves it
///                           live)
///   <name>_level_set.png, <name>_x.png, <name>_snapshots.png (+ <name>_user_force.png for the
///   LWR): the paper's plots, by diagrams/experiments/plots/plot_experiment.py (unless --no-plots)
///
/// Snapshot file (JSON): {"name", "kind": "planar"|"lwr", "threshold", "snapshots": [{"t",
/// "links": [[x,y,z] per link origin, root first, then the tool point], "tool": [x,y,z],
/// "points": [[x,y,z]] of the controller's cloud, "true_points": [[x,y,z]] (LWR: subsampled),
/// "grid": {"lower", "upper", "counts", "f_zlib": f at every grid node, x fastest then y then z,
/// compact: {"scale": 1e5, "null_at": [indices of non-finite values], "data": base64 of the zlib of
/// the int32 little-endian differences of round(f · scale), each from the one before}}}]}
/// (plot_experiment.py's grid_values reads it; ~0.1 MB a snapshot instead of 1.6 MB of numbers).
///
/// SimulateExperiment is the core without files: it wraps the diagram with the recorder,
/// simulates (through the snapshot instants, so a run with and without snapshots follows the
/// same steps) and returns the log, the switches, the summary and (if asked) the snapshots.
/// RunExperiment = SimulateExperiment + the files above. The campaign calls the core directly.

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dac/diagrams/experiment_diagram.h"
#include "dac/diagrams/experiments/config_io.h"
#include "dac/diagrams/experiments/experiment_configs.h"
#include "dac/diagrams/experiments/experiment_options.h"
#include "dac/diagrams/experiments/run_log.h"
#include "dac/diagrams/experiments/run_summary.h"
#include "dac/systems/framework/diagram_builder.h"

namespace dac::experiments {

struct ExperimentRun {
  std::string name;   ///< file stem and program name without "dac_", e.g. "planar_unknown"
  std::string title;  ///< plot titles
  std::string kind;   ///< "planar" (2D snapshots) or "lwr" (3D snapshots, user force)
  diagrams::ExperimentDiagram experiment;
  RunConfig run;
  bool has_tracking = false;
  bool has_settling = false;
  double f_engage = std::nan("");  ///< thresholds drawn on the level-set plot (NaN: none)
  double f_disengage = std::nan("");
  nlohmann::json config;  ///< effective config (ConfigWriter)
};

struct SimulateOptions {
  bool snapshots = true;  ///< evaluate the field on the grid at each snapshot time
  /// Called with the builder (the experiment and the recorder already added) before Build, to
  /// attach more measuring blocks to the experiment's exported outputs.
  std::function<void(systems::DiagramBuilder& builder, const systems::Diagram& experiment)> extend;
  /// Called with the built diagram before it is simulated (e.g. to render its picture meanwhile).
  std::function<void(const systems::Diagram& diagram)> built;
};

/// What SimulateExperiment returns: everything the files are made from.
struct SimulationResult {
  std::unique_ptr<systems::Diagram> diagram;  ///< experiment + recorder (for the .dot file)
  RunLog log;
  std::vector<ModeSwitchEvent> switches;
  nlohmann::json summary;    ///< ComputeSummary + name, threshold, simulator statistics
  nlohmann::json snapshots;  ///< the snapshot list (empty without SimulateOptions::snapshots)
};

SimulationResult SimulateExperiment(ExperimentRun run, const SimulateOptions& options = {});

struct ExperimentResult {
  nlohmann::json summary;  ///< with "process_phases_s": the phases up to writing it
  std::vector<std::filesystem::path> files;
  /// The wall time of each phase of the run (s): build_and_simulate, replay, log_and_summary,
  /// diagram_wait (what was left of graphviz's rendering), plots.
  nlohmann::ordered_json phases;
};

ExperimentResult RunExperiment(ExperimentRun run, const ExperimentOptions& options);

/// Prints the summary and the files written (what the examples end with).
void PrintResult(const std::string& program, const ExperimentResult& result);

/// Default config, then the --config file (if any), then --duration.
template <class Config>
Config LoadExperimentConfig(const ExperimentOptions& options) {
  Config config = Config::Default();
  if (!options.config.empty()) {
    const ConfigTree tree = LoadConfigTree(options.config);
    ConfigReader::Read(tree, config, [](ConfigReader& r, Config& c) { VisitFields(r, c); });
  }
  if (options.duration > 0.0) config.run.duration = options.duration;
  return config;
}

template <class Config>
nlohmann::json DumpConfig(const Config& config) {
  return ConfigWriter::Write(config, [](ConfigWriter& w, Config& c) { VisitFields(w, c); });
}

}  // namespace dac::experiments
