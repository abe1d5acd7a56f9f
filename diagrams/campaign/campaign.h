#pragma once
/// Campaign — a CampaignSpec checked against its scenario, and what a run of it is; RunCampaign
/// runs the pending runs on an Engine and writes the outputs.
///
/// Construction validates everything before any run: the scenario exists; no parameter is a
/// seed key (the campaign sets those); and every point of the design, applied over `base` to
/// the scenario's defaults, reads through the scenario's ConfigReader — which rejects unknown
/// keys, values of the wrong type and values out of range, naming the key (the message names
/// the spec and the point). Integer keys of the scenario get integer samples.
///
/// Run `index` = point · seeds + replicate. Its config: the defaults, then `base`, then the
/// point's parameter values, then the seeds: every integer key named `seed` of the scenario's
/// config (sensor.seed, plant.seed) is set to RunSeed(spec seed, point, replicate), the table's
/// seed column — as the example's --seed sets them all. Run() simulates it without files
/// (SimulateExperiment) and returns the spec's metrics; it never throws: a build error, a Simulator
/// error or a diverged run (a non-finite tool position or torque in the log) is a failed result
/// with its text.
///
/// RunCampaign owns DIR (options.out) while it runs: the root process takes DIR/.campaign.lock
/// (folder_lock.h) before any process writes, and a second campaign on DIR is refused, naming
/// the first. It writes, with N = spec.name:
///   N.journal       during the campaign, one line per finished run (journal.h)
///   N.csv           at the end, every finished run by run index: run, point, replicate, seed,
///                   each parameter, each metric, ok, error, wall_time_s
///   N.summary.json  counts, failures, per-metric min/mean/max/quantiles, per-parameter
///                   influence |Spearman(parameter, failure metric)|, the worst runs, the errors
///   N_worst/run_<i>.json   the worst runs' full effective configs (`--config` files for the
///                   scenario's example program)
///   N_logs/run_<i>.csv     each run's log (--keep-logs only)
///   N_scatter.png, N_failure_map.png   by diagrams/experiments/plots/plot_campaign.py (unless
///   no_plots)
/// Identity: whatever the engine and worker count, the table is the same row for row except the
/// timing columns (wall_time_s, and the realtime_factor / wall_time_s metrics if asked for).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dac/diagrams/campaign/design.h"
#include "dac/diagrams/campaign/scenario.h"
#include "dac/diagrams/campaign/spec.h"
#include "dac/diagrams/experiments/config_io.h"
#include "dac/systems/analysis/campaign/engine.h"

namespace dac::campaign {

struct CampaignOptions {
  std::filesystem::path out = "out";
  bool resume = false;     ///< go on with DIR/N.journal
  bool force = false;      ///< start over, replacing DIR/N.journal
  bool keep_logs = false;  ///< write each run's log CSV
  bool no_plots = false;
  std::size_t limit = std::numeric_limits<std::size_t>::max();  ///< run only the first K pending
  std::ostream* progress = nullptr;  ///< progress lines (every ~5 % or 10 s); null: none
};

class Campaign {
 public:
  /// Validates (see the header comment); throws experiments::ConfigError naming the spec and key.
  explicit Campaign(CampaignSpec spec);

  const CampaignSpec& spec() const { return spec_; }
  const Scenario& scenario() const { return *scenario_; }
  const Design& design() const { return design_; }
  std::size_t num_runs() const { return design_.size() * static_cast<std::size_t>(spec_.seeds); }
  std::size_t point_of(std::size_t index) const {
    return index / static_cast<std::size_t>(spec_.seeds);
  }
  int replicate_of(std::size_t index) const {
    return static_cast<int>(index % static_cast<std::size_t>(spec_.seeds));
  }
  std::uint64_t seed_of(std::size_t index) const;
  /// The integer `seed` keys the campaign sets (dotted paths).
  const std::vector<std::string>& seed_keys() const { return seed_keys_; }

  /// The run's config tree (base + point + seeds), for the scenario's ConfigReader.
  experiments::ConfigTree RunTree(std::size_t index) const;
  /// The run's full effective config (a `--config` file for the example program).
  nlohmann::json RunConfig(std::size_t index) const;
  /// The --dry-run's second half: builds the diagram of the first run of every distinct
  /// combination of the non-numeric parameter values (strings: file names and choices;
  /// booleans; lists) — with no such parameter, run 0 alone, which covers base and the defaults.
  /// A numeric value opens no file, so every file any run reads is opened. Throws
  /// experiments::ConfigError naming the spec, the run index, its point's values and the builder's
  /// error (which names the key and the file). Returns how many runs it built.
  std::size_t BuildDistinctRuns() const;
  /// Simulates run `index`; never throws. With `log_dir`, writes its log as run_<index>.csv.
  RunResult Run(std::size_t index, const std::filesystem::path& log_dir = {}) const;
  /// What the journal's header holds: the campaign's identity (scenario, base, design, seeds,
  /// metrics, and the design's size).
  nlohmann::json JournalHeader() const;

 private:
  CampaignSpec spec_;
  const Scenario* scenario_ = nullptr;
  Design design_;
  std::vector<std::string> seed_keys_;
};

struct CampaignReport {
  std::size_t total = 0;                         ///< runs in the design
  std::size_t resumed = 0;                       ///< finished before (from the journal)
  std::size_t ran = 0;                           ///< finished by this call
  std::size_t ok = 0, errors = 0, failures = 0;  ///< over all finished runs
  std::size_t first_error_run = 0;               ///< the lowest errored run (errors > 0)
  std::string first_error;                       ///< its error text
  bool complete = false;
  std::vector<std::filesystem::path> files;
};

/// Runs the campaign's pending runs on `engine` (`run`: Campaign::Run unless given, e.g. a
/// test's fault injection) and, on the root process, writes the outputs. Throws before any run,
/// on every process (Engine::OnRoot), for a folder another campaign holds, a journal that exists
/// without resume/force, or one that belongs to another campaign.
CampaignReport RunCampaign(const Campaign& campaign, Engine& engine, const CampaignOptions& options,
                           const RunFunction& run = {});

}  // namespace dac::campaign
