#pragma once
/// CampaignSpec — what `dac_campaign SPEC` reads: a robustness study over one scenario, as a
/// YAML or JSON file (read with the examples' ConfigTree loader):
///
///   name: robustness            # file stem of the outputs (letters, digits, '_', '-', '.')
///   scenario: lwr_phantom       # lwr_phantom | planar_known | planar_unknown
///   base: {run: {duration: 26}} # optional: scenario config keys, as --config takes them
///   parameters:                 # scenario config keys (dotted paths): a range or a list
///     sensor.latency: {range: [0.0, 0.05]}
///     phantom.natural_frequency: {values: [2, 3, 4]}
///     hand.max_force: {range: [10, 30], levels: 3}   # levels: grid only, this key's own
///   design: {type: latin_hypercube, points: 200}     # grid {levels: L} | random | latin_hypercube
///   seeds: 3                    # runs per point (replicates)
///   seed: 1                     # campaign seed: every run's seed derives from it
///   metrics: [min_clearance_m, penetration, ...]     # default: DefaultMetrics()
///   failure: {metric: min_clearance_m, below: 0.0}   # or {metric: ..., above: x}
///   worst: 5                    # how many worst runs get a config file (default 5)
///   map: [sensor.latency, hand.max_force]   # the failure map's axes (default: the two most
///                                           # influential parameters)
///
/// The parameters are taken in the order of their keys (the loader's maps are sorted): the
/// table's columns and the design's streams follow it.
///
/// ParseSpec checks the spec's own structure and throws ConfigError naming the file and the key
/// (with its YAML line): unknown top-level key, missing name/scenario/parameters/design, a name
/// that is not a file stem, a parameter without exactly one of range/values, a range that is not
/// [lower, upper] numbers with lower < upper, an empty values list, unknown design type, points
/// < 1 or levels < 1, seeds < 1, a non-integer where an integer is wanted, an unknown or
/// repeated metric, a failure rule without metric or bound, a map that is not two different
/// parameters. Whether the parameters are keys of
/// the scenario, and their values valid there, is checked by Campaign (campaign.h), which
/// applies every point through the scenario's ConfigReader before any run.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dac/diagrams/experiments/config_io.h"

namespace dac::campaign {

struct Parameter {
  std::string key;  ///< dotted scenario config path, e.g. "sensor.latency"
  bool is_range = false;
  double lower = 0.0, upper = 0.0;     ///< range: lower < upper
  std::vector<nlohmann::json> values;  ///< values list (any JSON values, applied as given)
  int levels = 0;                      ///< grid levels of this key (0: the design's)
  bool integer = false;  ///< the scenario's key holds an integer: range samples are rounded
};

enum class DesignType { kGrid, kRandom, kLatinHypercube };

struct DesignSpec {
  DesignType type = DesignType::kLatinHypercube;
  int points = 0;  ///< random, latin_hypercube: ≥ 1
  int levels = 0;  ///< grid: levels of each range parameter without its own (≥ 1)
};

struct FailureRule {
  std::string metric = "min_clearance_m";
  bool below = true;  ///< failure when metric < bound (else metric > bound)
  double bound = 0.0;
};

struct CampaignSpec {
  std::string source = "<spec>";  ///< file name, for messages
  std::string name;
  std::string scenario;
  nlohmann::json base = nlohmann::json::object();
  std::vector<Parameter> parameters;
  DesignSpec design;
  int seeds = 1;
  std::uint64_t seed = 1;
  std::vector<std::string> metrics;
  FailureRule failure;
  int worst = 5;
  std::vector<std::string> map;  ///< the failure map's two parameters (empty: most influential)
  std::map<std::string, int> key_lines;  ///< "parameters.sensor.latency" → line (YAML)
};

/// The metrics a campaign can ask for: the scalar figures of every example's summary.
const std::vector<std::string>& KnownMetrics();
/// min_clearance_m, penetration, time_inside_s, first_engage_s, last_disengage_s,
/// level_set_rms_engaged, max_abs_torque_nm, realtime_factor.
const std::vector<std::string>& DefaultMetrics();
/// Metrics that measure the machine, not the run (excluded from run-for-run identity).
bool IsTimingMetric(const std::string& metric);

CampaignSpec ParseSpec(const experiments::ConfigTree& tree);
CampaignSpec LoadSpec(const std::filesystem::path& file);

}  // namespace dac::campaign
