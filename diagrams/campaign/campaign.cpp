#include "dac/diagrams/campaign/campaign.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "dac/diagrams/experiments/output_files.h"
#include "dac/diagrams/experiments/run_summary.h"
#include "dac/systems/analysis/campaign/folder_lock.h"
#include "dac/systems/analysis/campaign/journal.h"
#include "dac/systems/analysis/campaign/statistics.h"

namespace dac::campaign {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using experiments::ConfigError;

std::vector<std::string> SplitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = key.find('.', begin);
    parts.push_back(key.substr(begin, dot - begin));
    if (dot == std::string::npos) return parts;
    begin = dot + 1;
  }
}

const json* Lookup(const json& root, const std::string& key) {
  const json* node = &root;
  for (const auto& part : SplitKey(key)) {
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &(*node)[part];
  }
  return node;
}

// Sets root[a][b]… = value, creating maps; throws naming `what` where a non-map is in the way.
void Assign(json& root, const std::string& key, const json& value, const std::string& source,
            const std::string& what) {
  json* node = &root;
  const auto parts = SplitKey(key);
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    json& child = (*node)[parts[i]];
    if (child.is_null()) child = json::object();
    if (!child.is_object()) {
      throw ConfigError(source + ": '" + what + "': '" + parts[i] +
                        "' is a value in the scenario config, not a section");
    }
    node = &child;
  }
  (*node)[parts.back()] = value;
}

void FindSeedKeys(const json& node, const std::string& path, std::vector<std::string>* out) {
  if (!node.is_object()) return;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string child = path.empty() ? it.key() : path + "." + it.key();
    if (it.key() == "seed" && it.value().is_number_integer()) out->push_back(child);
    FindSeedKeys(it.value(), child, out);
  }
}

double MetricValue(const json& summary, const std::string& metric) {
  if (!summary.contains(metric)) return std::nan("");
  const json& v = summary[metric];
  if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
  if (v.is_number()) return v.get<double>();
  return std::nan("");
}

// A diverged run: the first non-finite tool coordinate or torque of the log.
std::string Divergence(const experiments::RunLog& log) {
  for (int c = 0; c < log.num_columns(); ++c) {
    const std::string& name = log.names()[static_cast<std::size_t>(c)];
    if (name != "ee_x" && name != "ee_y" && name != "ee_z" && name.rfind("tau_", 0) != 0) {
      continue;
    }
    for (int r = 0; r < log.num_rows(); ++r) {
      if (!std::isfinite(log.At(r, c))) {
        std::ostringstream s;
        s << "diverged: " << name << " = " << log.At(r, c) << " at t = " << log.At(r, 0) << " s";
        return s.str();
      }
    }
  }
  return "";
}

std::string Cell(double x) {
  if (std::isnan(x)) return "nan";
  return json(x).dump();  // shortest round-trip form
}

std::string CsvQuote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string ValueCell(const json& v) {
  if (v.is_string()) return CsvQuote(v.get<std::string>());
  return CsvQuote(v.dump());
}

// A parameter value as a number for the statistics: numbers as they are, booleans 0/1, other
// values by their position in the values list.
double NumericValue(const Parameter& p, const json& v) {
  if (v.is_number()) return v.get<double>();
  if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
  for (std::size_t k = 0; k < p.values.size(); ++k) {
    if (p.values[k] == v) return static_cast<double>(k);
  }
  return std::nan("");
}

}  // namespace

// ---------------------------------------------------------------------------- Campaign

Campaign::Campaign(CampaignSpec spec) : spec_(std::move(spec)) {
  try {
    scenario_ = &FindScenario(spec_.scenario);
  } catch (const std::invalid_argument& e) {
    std::string where = spec_.source + ": 'scenario'";
    if (auto it = spec_.key_lines.find("scenario"); it != spec_.key_lines.end()) {
      where += " (line " + std::to_string(it->second) + ")";
    }
    throw ConfigError(where + ": " + e.what());
  }
  const json defaults = scenario_->DefaultConfig();
  FindSeedKeys(defaults, "", &seed_keys_);
  for (auto& p : spec_.parameters) {
    const std::string where = spec_.source + ": 'parameters." + p.key + "'";
    if (std::find(seed_keys_.begin(), seed_keys_.end(), p.key) != seed_keys_.end()) {
      throw ConfigError(where +
                        ": is set by the campaign from (seed, point, replicate); vary "
                        "'seeds' and 'seed' instead");
    }
    const json* def = Lookup(defaults, p.key);
    p.integer = def != nullptr && def->is_number_integer();
  }
  design_ = MakeDesign(spec_);
  // The dry run: every point through the scenario's reader.
  for (std::size_t point = 0; point < design_.size(); ++point) {
    scenario_->Effective(RunTree(point * static_cast<std::size_t>(spec_.seeds)));
  }
}

std::uint64_t Campaign::seed_of(std::size_t index) const {
  return RunSeed(spec_.seed, point_of(index), replicate_of(index));
}

experiments::ConfigTree Campaign::RunTree(std::size_t index) const {
  const std::size_t point = point_of(index);
  experiments::ConfigTree tree;
  std::ostringstream source;
  source << spec_.source << " (point " << point;
  for (std::size_t p = 0; p < spec_.parameters.size(); ++p) {
    source << (p == 0 ? ": " : ", ") << spec_.parameters[p].key << " = "
           << design_.points[point][p].dump();
  }
  source << ")";
  tree.source = source.str();
  tree.root = spec_.base;
  for (const auto& [key, line] : spec_.key_lines) {
    if (key.rfind("base.", 0) == 0) tree.key_lines[key.substr(5)] = line;
  }
  for (std::size_t p = 0; p < spec_.parameters.size(); ++p) {
    const Parameter& par = spec_.parameters[p];
    Assign(tree.root, par.key, design_.points[point][p], tree.source, "parameters." + par.key);
    if (auto it = spec_.key_lines.find("parameters." + par.key); it != spec_.key_lines.end()) {
      tree.key_lines[par.key] = it->second;
    }
  }
  const std::uint64_t seed = seed_of(index);
  for (const auto& key : seed_keys_) Assign(tree.root, key, seed, tree.source, key);
  return tree;
}

std::size_t Campaign::BuildDistinctRuns() const {
  std::set<std::vector<json>> built;
  for (std::size_t point = 0; point < design_.size(); ++point) {
    std::vector<json> files;  // the point's non-numeric values, the rest null
    for (const json& v : design_.points[point]) files.push_back(v.is_number() ? json() : v);
    if (!built.insert(files).second) continue;
    const std::size_t index = point * static_cast<std::size_t>(spec_.seeds);
    const experiments::ConfigTree tree = RunTree(index);
    try {
      scenario_->Build(tree);
    } catch (const std::exception& e) {
      throw ConfigError(tree.source + ": run " + std::to_string(index) +
                        " does not build: " + e.what());
    }
  }
  return built.size();
}

json Campaign::RunConfig(std::size_t index) const { return scenario_->Effective(RunTree(index)); }

RunResult Campaign::Run(std::size_t index, const fs::path& log_dir) const {
  const auto start = std::chrono::steady_clock::now();
  RunResult r;
  r.index = index;
  try {
    const experiments::SimulationResult sim = scenario_->Simulate(RunTree(index));
    const std::string diverged = Divergence(sim.log);
    if (!diverged.empty()) throw std::runtime_error(diverged);
    for (const auto& m : spec_.metrics) r.values.push_back(MetricValue(sim.summary, m));
    if (!log_dir.empty()) sim.log.WriteCsv(log_dir / ("run_" + std::to_string(index) + ".csv"));
  } catch (const std::exception& e) {
    r.ok = false;
    r.error = e.what();
    r.values.assign(spec_.metrics.size(), std::nan(""));
  } catch (...) {
    r.ok = false;
    r.error = "unknown exception";
    r.values.assign(spec_.metrics.size(), std::nan(""));
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

json Campaign::JournalHeader() const {
  json params = json::array();
  for (const auto& p : spec_.parameters) {
    json j = {{"key", p.key}};
    if (p.is_range) {
      j["range"] = {p.lower, p.upper};
      j["levels"] = p.levels;
    } else {
      j["values"] = p.values;
    }
    params.push_back(j);
  }
  const char* type = spec_.design.type == DesignType::kGrid     ? "grid"
                     : spec_.design.type == DesignType::kRandom ? "random"
                                                                : "latin_hypercube";
  return json{{"dac_campaign_journal", 1},
              {"name", spec_.name},
              {"scenario", spec_.scenario},
              {"base", spec_.base},
              {"parameters", params},
              {"design",
               {{"type", type}, {"points", spec_.design.points}, {"levels", spec_.design.levels}}},
              {"seeds", spec_.seeds},
              {"seed", spec_.seed},
              {"metrics", spec_.metrics},
              {"runs", num_runs()}};
}

// ------------------------------------------------------------------------- RunCampaign

namespace {

bool IsFailure(const CampaignSpec& spec, const RunResult& r) {
  if (!r.ok) return true;
  const auto it = std::find(spec.metrics.begin(), spec.metrics.end(), spec.failure.metric);
  const double v = r.values[static_cast<std::size_t>(it - spec.metrics.begin())];
  return spec.failure.below ? v < spec.failure.bound : v > spec.failure.bound;
}

void WriteTable(const Campaign& c, const std::vector<RunResult>& results, const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "'");
  const CampaignSpec& spec = c.spec();
  out << "run,point,replicate,seed";
  for (const auto& p : spec.parameters) out << ',' << CsvQuote(p.key);
  for (const auto& m : spec.metrics) out << ',' << m;
  out << ",ok,error,wall_time_s\n";
  for (const auto& r : results) {
    const std::size_t point = c.point_of(r.index);
    out << r.index << ',' << point << ',' << c.replicate_of(r.index) << ',' << c.seed_of(r.index);
    for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
      out << ',' << ValueCell(c.design().points[point][p]);
    }
    for (double v : r.values) out << ',' << Cell(v);
    out << ',' << (r.ok ? 1 : 0) << ',' << CsvQuote(r.error) << ',' << Cell(r.wall_time_s) << '\n';
  }
  if (!out) throw std::runtime_error("writing '" + path.string() + "' failed");
}

json Stats(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  json s = {{"count", v.size()}};
  if (v.empty()) return s;
  double sum = 0.0;
  for (double x : v) sum += x;
  s["min"] = *std::min_element(v.begin(), v.end());
  s["mean"] = sum / static_cast<double>(v.size());
  s["max"] = *std::max_element(v.begin(), v.end());
  for (const auto& [name, q] : std::vector<std::pair<std::string, double>>{
           {"q05", 0.05}, {"q25", 0.25}, {"median", 0.5}, {"q75", 0.75}, {"q95", 0.95}}) {
    s[name] = Quantile(v, q);
  }
  return s;
}

}  // namespace

namespace {

// The root's view before the runs: the journal, the runs it holds, the runs still to do.
struct JournalState {
  std::unique_ptr<Journal> journal;
  std::map<std::size_t, RunResult> finished;
  std::vector<std::size_t> pending;
};

JournalState OpenJournal(const Campaign& c, const CampaignOptions& options) {
  JournalState s;
  const Journal::Mode mode = options.force    ? Journal::Mode::kOverwrite
                             : options.resume ? Journal::Mode::kResume
                                              : Journal::Mode::kCreate;
  s.journal = std::make_unique<Journal>(options.out / (c.spec().name + ".journal"),
                                        c.JournalHeader(), mode);
  for (const auto& r : s.journal->finished()) {
    if (r.index < c.num_runs()) s.finished.emplace(r.index, r);
  }
  for (std::size_t i = 0; i < c.num_runs() && s.pending.size() < options.limit; ++i) {
    if (s.finished.count(i) == 0) s.pending.push_back(i);
  }
  return s;
}

// The progress lines: one at the start, then every ~5 % of the pending runs or 10 s.
class Progress {
 public:
  Progress(std::ostream* out, std::size_t pending) : out_(out), pending_(pending) {}

  void Start(const std::string& name, const CampaignReport& report, int workers) const {
    if (out_ == nullptr) return;
    *out_ << "dac_campaign: " << name << ": " << pending_ << " of " << report.total
          << " runs to do (" << report.resumed << " in the journal), " << workers << " workers"
          << std::endl;
  }

  void Finished(std::size_t ran) {
    if (out_ == nullptr) return;
    const auto now = std::chrono::steady_clock::now();
    const std::size_t step = std::max<std::size_t>(1, pending_ / 20);
    if (ran - last_count_ < step && now - last_report_ < std::chrono::seconds(10) &&
        ran != pending_) {
      return;
    }
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = elapsed / static_cast<double>(ran) * static_cast<double>(pending_ - ran);
    *out_ << "dac_campaign: " << ran << "/" << pending_ << " runs (" << std::fixed
          << std::setprecision(0)
          << 100.0 * static_cast<double>(ran) / static_cast<double>(pending_) << " %), "
          << std::setprecision(1) << elapsed << " s, ~" << eta << " s left" << std::defaultfloat
          << std::endl;
    last_report_ = now;
    last_count_ = ran;
  }

 private:
  std::ostream* out_;
  std::size_t pending_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_report_ = start_;
  std::size_t last_count_ = 0;
};

std::size_t FailureColumn(const CampaignSpec& spec) {
  return static_cast<std::size_t>(
      std::find(spec.metrics.begin(), spec.metrics.end(), spec.failure.metric) -
      spec.metrics.begin());
}

// Counts, the failure rule and the failure fraction.
json SummaryHead(const Campaign& c, const CampaignReport& report,
                 const std::vector<RunResult>& results) {
  const CampaignSpec& spec = c.spec();
  json summary = json::object();
  summary["name"] = spec.name;
  summary["scenario"] = spec.scenario;
  summary["program"] = c.scenario().program();
  summary["complete"] = report.complete;
  summary["runs"] = {
      {"design_points", c.design().size()}, {"seeds", spec.seeds}, {"total", report.total},
      {"finished", results.size()},         {"ok", report.ok},     {"errors", report.errors},
      {"failures", report.failures}};
  summary["failure"] = {{"metric", spec.failure.metric},
                        {spec.failure.below ? "below" : "above", spec.failure.bound},
                        {"counts", "a run that errored, or whose metric is beyond the bound"}};
  summary["failure_fraction"] =
      results.empty()
          ? json(nullptr)
          : json(static_cast<double>(report.failures) / static_cast<double>(results.size()));
  return summary;
}

// Per metric, over the ok runs: count, min, mean, max, quantiles.
json MetricStats(const CampaignSpec& spec, const std::vector<RunResult>& results) {
  json metrics = json::object();
  for (std::size_t m = 0; m < spec.metrics.size(); ++m) {
    std::vector<double> v;
    for (const auto& r : results) {
      if (r.ok) v.push_back(r.values[m]);
    }
    metrics[spec.metrics[m]] = Stats(v);
  }
  return metrics;
}

// Influence: |Spearman| between each parameter and the failure metric over the ok runs.
json Influence(const Campaign& c, const std::vector<RunResult>& results) {
  const CampaignSpec& spec = c.spec();
  const std::size_t failure_column = FailureColumn(spec);
  json influence = json::object();
  for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
    std::vector<double> x, y;
    for (const auto& r : results) {
      const double v = r.ok ? r.values[failure_column] : std::nan("");
      const double pv = NumericValue(spec.parameters[p], c.design().points[c.point_of(r.index)][p]);
      if (std::isfinite(v) && std::isfinite(pv)) {
        x.push_back(pv);
        y.push_back(v);
      }
    }
    const double rho = Spearman(x, y);
    influence[spec.parameters[p].key] = std::isfinite(rho) ? json(std::fabs(rho)) : json(nullptr);
  }
  return influence;
}

// The worst runs: errors first, then by the failure metric (lowest if `below`).
std::vector<const RunResult*> WorstFirst(const CampaignSpec& spec,
                                         const std::vector<RunResult>& results) {
  const std::size_t failure_column = FailureColumn(spec);
  std::vector<const RunResult*> order;
  for (const auto& r : results) order.push_back(&r);
  auto badness = [&](const RunResult* r) {
    if (!r->ok) return -std::numeric_limits<double>::infinity();
    const double v = r->values[failure_column];
    if (std::isnan(v)) return std::numeric_limits<double>::infinity();
    return spec.failure.below ? v : -v;
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](const RunResult* a, const RunResult* b) { return badness(a) < badness(b); });
  return order;
}

// Writes the `worst` worst runs' configs into DIR/N_worst (emptied first); returns their summary
// entries.
json WriteWorstRuns(const Campaign& c, const std::vector<RunResult>& results, const fs::path& out,
                    CampaignReport* report) {
  const CampaignSpec& spec = c.spec();
  const std::size_t failure_column = FailureColumn(spec);
  const std::vector<const RunResult*> order = WorstFirst(spec, results);
  const fs::path worst_dir = out / (spec.name + "_worst");
  fs::remove_all(worst_dir);
  json worst = json::array();
  const std::size_t n_worst = std::min(order.size(), static_cast<std::size_t>(spec.worst));
  if (n_worst > 0) fs::create_directories(worst_dir);
  for (std::size_t k = 0; k < n_worst; ++k) {
    const RunResult& r = *order[k];
    const fs::path config = worst_dir / ("run_" + std::to_string(r.index) + ".json");
    experiments::WriteJson(c.RunConfig(r.index), config.string());
    report->files.push_back(config);
    json w = {{"run", r.index},
              {"point", c.point_of(r.index)},
              {"replicate", c.replicate_of(r.index)},
              {"seed", c.seed_of(r.index)},
              {"ok", r.ok},
              {"config", config.string()}};
    w[spec.failure.metric] =
        std::isfinite(r.values[failure_column]) ? json(r.values[failure_column]) : json(nullptr);
    if (!r.ok) w["error"] = r.error;
    json params = json::object();
    for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
      params[spec.parameters[p].key] = c.design().points[c.point_of(r.index)][p];
    }
    w["parameters"] = params;
    worst.push_back(w);
  }
  return worst;
}

// N.summary.json (campaign.h), with the worst runs' configs.
fs::path WriteSummary(const Campaign& c, const std::vector<RunResult>& results, const fs::path& out,
                      CampaignReport* report) {
  const CampaignSpec& spec = c.spec();
  json summary = SummaryHead(c, *report, results);
  summary["metrics"] = MetricStats(spec, results);
  summary["influence"] = Influence(c, results);
  summary["influence_definition"] =
      "|Spearman rank correlation| of the parameter with " + spec.failure.metric + " (ok runs)";
  if (!spec.map.empty()) summary["map"] = spec.map;  // the failure map's axes
  summary["worst"] = WriteWorstRuns(c, results, out, report);
  json errors = json::array();
  for (const auto& r : results) {
    if (!r.ok && errors.size() < 50) errors.push_back({{"run", r.index}, {"error", r.error}});
  }
  summary["errors"] = errors;
  summary["identity"] =
      "the table is the same row for row for any engine and worker count, except wall_time_s and "
      "the timing metrics (realtime_factor, wall_time_s)";
  const fs::path path = out / (spec.name + ".summary.json");
  experiments::WriteJson(summary, path.string());
  report->files.push_back(path);
  return path;
}

// The counts over every finished run (by run index) and the outputs: table, summary, plots.
void WriteOutputs(const Campaign& c, const std::map<std::size_t, RunResult>& finished,
                  const CampaignOptions& options, CampaignReport* report) {
  const CampaignSpec& spec = c.spec();
  std::vector<RunResult> results;
  results.reserve(finished.size());
  for (const auto& [index, r] : finished) results.push_back(r);
  report->complete = results.size() == report->total;
  for (const auto& r : results) {
    if (!r.ok && report->errors == 0) {
      report->first_error_run = r.index;
      report->first_error = r.error;
    }
    (r.ok ? report->ok : report->errors) += 1;
    if (IsFailure(spec, r)) ++report->failures;
  }
  const fs::path table = options.out / (spec.name + ".csv");
  WriteTable(c, results, table);
  report->files.push_back(table);
  const fs::path summary = WriteSummary(c, results, options.out, report);
  if (!options.no_plots && !results.empty()) {
    const std::string prefix = (options.out / spec.name).string();
    experiments::RunPlotScript("plot_campaign.py", {"--csv", table.string(), "--summary",
                                                    summary.string(), "--out", prefix});
    report->files.push_back(prefix + "_scatter.png");
    report->files.push_back(prefix + "_failure_map.png");
  }
}

}  // namespace

CampaignReport RunCampaign(const Campaign& c, Engine& engine, const CampaignOptions& options,
                           const RunFunction& run_override) {
  CampaignReport report;
  report.total = c.num_runs();
  const fs::path log_dir = options.keep_logs ? options.out / (c.spec().name + "_logs") : fs::path();
  // The root takes the folder before any process writes into it; if it cannot, every one stops.
  std::unique_ptr<FolderLock> lock;
  JournalState state;
  engine.OnRoot([&] {
    lock = std::make_unique<FolderLock>(options.out);
    state = OpenJournal(c, options);
    report.resumed = state.finished.size();
  });
  if (!log_dir.empty()) fs::create_directories(log_dir);
  const RunFunction run =
      run_override ? run_override
                   : RunFunction([&](std::size_t index) { return c.Run(index, log_dir); });

  Progress progress(engine.is_root() ? options.progress : nullptr, state.pending.size());
  progress.Start(c.spec().name, report, engine.workers());
  engine.Run(state.pending, run, [&](const RunResult& r) {
    state.journal->Append(r);
    state.finished[r.index] = r;
    progress.Finished(++report.ran);
  });
  if (engine.is_root()) WriteOutputs(c, state.finished, options, &report);
  return report;
}

}  // namespace dac::campaign
