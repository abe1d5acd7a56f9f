#include "dac/diagrams/experiments/experiment_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "dac/diagrams/experiments/output_files.h"
#include "dac/diagrams/experiments/run_recorder.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/analysis/simulator_config.h"
#include "dac/systems/constraints/field_grid.h"
#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/robot_state.h"
#include "dac/systems/primitives/constant_vector_source.h"
#include "dac/systems/visualization/replay_codec.h"
#if DAC_EXPERIMENTS_WITH_VIEWER
#include "dac/diagrams/experiments/viewer_attachment.h"
#include "dac/systems/visualization/visualizer.h"
#endif

namespace dac::experiments {

namespace {

using nlohmann::json;

json Point(const Eigen::Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }

// Rounded for a compact file (the plots need no more).
double Round(double x, double scale) { return std::round(x * scale) / scale; }

json Points(const Eigen::Matrix3Xd& points, Eigen::Index max_points) {
  json a = json::array();
  const Eigen::Index stride =
      std::max<Eigen::Index>(1, (points.cols() + max_points - 1) / max_points);
  for (Eigen::Index i = 0; i < points.cols(); i += stride) {
    a.push_back(json::array(
        {Round(points(0, i), 1e6), Round(points(1, i), 1e6), Round(points(2, i), 1e6)}));
  }
  return a;
}

// The grid's values as the snapshot file holds them ("f_zlib"): q = round(f · 1e5), each written
// as its difference from the one before (int32, little-endian), zlib, base64; a non-finite value
// (or one past ±10^4) is listed by index in "null_at" (its q repeats the one before). A 49 × 49 ×
// 71 grid is ~0.1 MB so instead of 1.6 MB of JSON numbers.
json GridValues(const std::vector<double>& f, double scale) {
  std::string bytes(4 * f.size(), '\0');
  json null_at = json::array();
  std::int64_t last = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double r = std::round(f[i] * scale);
    std::int64_t q = last;
    if (std::isfinite(r) && std::abs(r) < 1073741824.0) {  // 2^30: a difference fits an int32
      q = static_cast<std::int64_t>(r);
    } else {
      null_at.push_back(i);
    }
    const auto d = static_cast<std::uint32_t>(static_cast<std::int32_t>(q - last));
    for (int b = 0; b < 4; ++b) bytes[4 * i + b] = static_cast<char>((d >> (8 * b)) & 0xffu);
    last = q;
  }
  return {{"scale", scale},
          {"null_at", std::move(null_at)},
          {"data", visualization::Base64Encode(visualization::Deflate(bytes))}};
}

// The grid's values of `field` (GridValues), x fastest, then y, then z.
json GridOfValues(const constraints::ImplicitField& field, const Eigen::Vector3d& lo,
                  const Eigen::Vector3d& hi, const Eigen::Vector3d& counts) {
  const auto axis = [&](int a) {
    const int count = static_cast<int>(counts[a]);
    std::vector<double> c(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) {
      c[static_cast<std::size_t>(i)] =
          count == 1 ? lo[a] : lo[a] + (hi[a] - lo[a]) * static_cast<double>(i) / (count - 1);
    }
    return c;
  };
  json grid = json::object();
  grid["lower"] = Point(lo);
  grid["upper"] = Point(hi);
  grid["counts"] = json::array(
      {static_cast<int>(counts.x()), static_cast<int>(counts.y()), static_cast<int>(counts.z())});
  grid["f_zlib"] =
      GridValues(constraints::SampleFieldOnGrid(field, axis(0), axis(1), axis(2)), 1e5);
  return grid;
}

// The snapshot of the run at the context's time (the robot's links and tool, the sensed and true
// clouds, the sensed field on the run's grid), for plot_experiment.py. What depends on the
// context is read now; the grid (the costly part: the flagship's 49 × 49 × 71 points are ~0.1 s)
// is evaluated on a copy of the field by the returned future, on a thread of its own while the
// run goes on. Its get() rethrows what went wrong.
std::future<json> StartSnapshot(const ExperimentRun& run, const systems::System& experiment,
                                const systems::Context& context) {
  const auto& state = experiment.GetOutputPort("robot_state").Eval<multibody::RobotState>(context);
  const auto& field = experiment.GetOutputPort("field").Eval<constraints::ImplicitField>(context);
  const auto& truth =
      experiment.GetOutputPort("true_field").Eval<constraints::ImplicitField>(context);
  const multibody::RobotModel& model = run.experiment.model;
  multibody::RobotWorkspace ws = model.MakeWorkspace();
  json links = json::array();
  for (std::size_t i = 0; i < model.link_names().size(); ++i) {
    links.push_back(Point(model.LinkPose(ws, state.q, static_cast<int>(i)).translation()));
  }
  const Eigen::Vector3d tool = model.StationPosition(ws, state.q, model.tool());
  links.push_back(Point(tool));

  json s = json::object();
  s["t"] = context.get_time();
  s["links"] = links;
  s["tool"] = Point(tool);
  s["points"] = Points(field.WorldPositions(), 4000);
  s["true_points"] = Points(truth.WorldPositions(), 2000);
  return std::async(std::launch::async,
                    [s = std::move(s), field = field, lo = run.run.grid_lower,
                     hi = run.run.grid_upper, counts = run.run.grid_counts]() mutable {
                      s["grid"] = GridOfValues(field, lo, hi, counts);
                      return std::move(s);
                    });
}

// The wall time of a run's phases, each from the end of the one before.
class PhaseTimer {
 public:
  void Lap(const char* phase) {
    const auto now = std::chrono::steady_clock::now();
    phases_[phase] = std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }
  const nlohmann::ordered_json& phases() const { return phases_; }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  nlohmann::ordered_json phases_ = nlohmann::ordered_json::object();
};

std::string Fmt(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

}  // namespace

SimulationResult SimulateExperiment(ExperimentRun run, const SimulateOptions& options) {
  const int n = run.experiment.model.num_joints();

  // The experiment and its measuring instrument.
  systems::DiagramBuilder builder;
  std::unique_ptr<systems::Diagram> experiment_owned = std::move(run.experiment.diagram);
  const systems::Diagram& experiment = *experiment_owned;
  builder.AddSystem(std::move(experiment_owned));
  const bool with_switch_record = experiment.HasOutputPort("last_switch");
  auto* recorder = builder.AddNamedSystem<RunRecorder>(
      "recorder", n, run.run.log_period, with_switch_record, run.experiment.surface_normal);
  // The diagram's exported outputs (diagrams::kExperimentOutputs, by name) to the recorder.
  builder.Connect(experiment.GetOutputPort("tool_position"),
                  recorder->get_tool_position_input_port());
  builder.Connect(experiment.GetOutputPort("target_position"),
                  recorder->get_target_position_input_port());
  builder.Connect(experiment.GetOutputPort("user_force"), recorder->get_user_force_input_port());
  builder.Connect(experiment.GetOutputPort("engaged"), recorder->get_engaged_input_port());
  builder.Connect(experiment.GetOutputPort("level_set"), recorder->get_level_set_input_port());
  builder.Connect(experiment.GetOutputPort("torque"), recorder->get_torque_input_port());
  builder.Connect(experiment.GetOutputPort("true_field"), recorder->get_true_field_input_port());
  builder.Connect(experiment.GetOutputPort("robot_state"), recorder->get_robot_state_input_port());
  if (with_switch_record) {  // a HandsOnController's switch record
    builder.Connect(experiment.GetOutputPort("last_switch"),
                    recorder->get_last_switch_input_port());
  } else {
    auto* none = builder.AddNamedSystem<systems::ConstantVectorSource>(  // count 0: none
        "no_switch_record", Eigen::Vector3d::Zero());
    builder.Connect(none->get_output_port(), recorder->get_last_switch_input_port());
  }
  if (options.extend) options.extend(builder, experiment);
  SimulationResult result;
  result.diagram = builder.Build("dac_" + run.name);
  const systems::Diagram& diagram = *result.diagram;
  if (options.built) options.built(diagram);

  const systems::SimulatorConfig sim_config =
      SimulatorConfigFor(run.run.integrator, run.run.relative_tolerance);
  systems::Simulator simulator(diagram, nullptr, sim_config);
  const auto& root = simulator.get_context();
  recorder->GetLog(root);  // sized at construction
  simulator.Initialize();

  std::vector<double> snapshot_times;
  for (Eigen::Index i = 0; i < run.run.snapshot_times.size(); ++i) {
    if (run.run.snapshot_times[i] <= run.run.duration) {
      snapshot_times.push_back(run.run.snapshot_times[i]);
    }
  }
  std::sort(snapshot_times.begin(), snapshot_times.end());
  std::vector<std::future<json>> snapshots;
  for (double t : snapshot_times) {
    if (t > root.get_time()) simulator.AdvanceTo(t);
    if (options.snapshots) {
      snapshots.push_back(
          StartSnapshot(run, experiment, diagram.GetSubsystemContext(experiment, root)));
    }
  }
  if (run.run.duration > root.get_time()) simulator.AdvanceTo(run.run.duration);
  const double wall = simulator.get_statistics().wall_time_s;
  result.snapshots = json::array();
  for (auto& snapshot : snapshots) result.snapshots.push_back(snapshot.get());

  result.log = recorder->GetLog(root);
  result.switches = recorder->GetSwitches(root);
  SummaryOptions summary_options;
  summary_options.threshold = run.experiment.threshold;
  summary_options.has_tracking = run.has_tracking;
  summary_options.has_settling = run.has_settling;
  summary_options.sim_time_s = root.get_time();
  summary_options.wall_time_s = wall;
  result.summary = ComputeSummary(result.log, result.switches, summary_options);
  result.summary["name"] = "dac_" + run.name;
  result.summary["threshold"] = run.experiment.threshold;
  result.summary["simulator"] = simulator.get_statistics().ToString();
  return result;
}

namespace {

#if DAC_EXPERIMENTS_WITH_VIEWER
// The browser viewer of a run: the replay page always, the live server with --viewer. Its frames
// fall on rows of the log (30 Hz rounded to whole log periods, 33 Hz at 10 ms) when those are
// whole controller ticks, else on ticks: its publishes then add no integrator stop (the run's
// figures are those of the run without a viewer), and at a log row the clearance it shows reuses
// the true field the recorder evaluated (the fine true surface is re-indexed as it moves).
class RunViewer {
 public:
  RunViewer(const ExperimentRun& run, const ExperimentOptions& options)
      : model_(run.experiment.model),
        attachment_(UrdfFromConfig(run.config), Options(run, options)) {}

  void AttachThrough(SimulateOptions* simulate) {
    simulate->extend = [this](systems::DiagramBuilder& b, const systems::Diagram& e) {
      attachment_.Attach(b, visualization::VisualizerSources::Of(e), model_);
    };
  }
  std::optional<std::filesystem::path> Finish(const std::filesystem::path& out,
                                              const std::string& name, const std::string& title) {
    return attachment_.Finish(out, name, title);
  }

 private:
  static ViewerAttachmentOptions Options(const ExperimentRun& run,
                                         const ExperimentOptions& options) {
    ViewerAttachmentOptions o = ViewerOptionsFrom(options);
    o.surface_normal = run.experiment.surface_normal;
    const auto tick = run.config.find("controller_period");
    if (tick == run.config.end() || !tick->is_number()) return o;
    const double controller_period = tick->get<double>();
    const double on_log_rows =
        visualization::PublishPeriodForTick(o.publish_period, run.run.log_period);
    const double ticks = on_log_rows / controller_period;
    o.publish_period =
        std::abs(ticks - std::round(ticks)) < 1e-9 * ticks
            ? on_log_rows
            : visualization::PublishPeriodForTick(o.publish_period, controller_period);
    return o;
  }

  multibody::RobotModel model_;  // a copy: the run is moved into SimulateExperiment
  ViewerAttachment attachment_;
};
#else
// A build without the viewer (DAC_WITH_VIEWER=OFF): no replay page, and --viewer is refused.
class RunViewer {
 public:
  RunViewer(const ExperimentRun&, const ExperimentOptions& options) {
    if (options.viewer_port >= 0) {
      throw std::invalid_argument(
          "--viewer: this build of dac has no browser viewer (configured with "
          "DAC_WITH_VIEWER=OFF)");
    }
  }
  void AttachThrough(SimulateOptions*) {}
  std::optional<std::filesystem::path> Finish(const std::filesystem::path&, const std::string&,
                                              const std::string&) {
    return std::nullopt;
  }
};
#endif

// DIR/<name>.snapshots.json, the field's snapshots that plot_experiment.py draws; returns its
// path.
std::filesystem::path WriteSnapshots(const std::filesystem::path& out, const std::string& name,
                                     const std::string& kind, double threshold,
                                     const json& snapshots) {
  json file = json::object();
  file["name"] = name;
  file["kind"] = kind;
  file["threshold"] = threshold;
  file["snapshots"] = snapshots;
  const std::filesystem::path path = out / (name + ".snapshots.json");
  std::ofstream f(path);
  f << file.dump() << '\n';
  if (!f) throw std::runtime_error("cannot write '" + path.string() + "'");
  return path;
}

struct PlotInputs {
  std::filesystem::path csv, snapshots;
  std::string prefix, kind, title;
  double threshold = 0.0, f_engage = 0.0, f_disengage = 0.0;
  bool has_snapshots = false;  ///< a snapshot instant fell within the run
};

// The run's plots (plot_experiment.py); returns the pictures it draws.
std::vector<std::filesystem::path> PlotRun(const PlotInputs& p) {
  std::vector<std::string> args = {
      "--csv",   p.csv.string(), "--snapshots", p.snapshots.string(),
      "--out",   p.prefix,       "--kind",      p.kind,
      "--title", p.title,        "--threshold", std::to_string(p.threshold)};
  if (std::isfinite(p.f_engage)) {
    args.insert(args.end(), {"--f-engage", std::to_string(p.f_engage), "--f-disengage",
                             std::to_string(p.f_disengage)});
  }
  RunPlotScript("plot_experiment.py", args);
  std::vector<std::filesystem::path> pictures = {p.prefix + "_level_set.png", p.prefix + "_x.png"};
  if (p.has_snapshots) pictures.emplace_back(p.prefix + "_snapshots.png");
  if (p.kind == "lwr") pictures.emplace_back(p.prefix + "_user_force.png");
  return pictures;
}

}  // namespace

ExperimentResult RunExperiment(ExperimentRun run, const ExperimentOptions& options) {
  namespace fs = std::filesystem;
  const fs::path out = options.out;
  fs::create_directories(out);
  const std::string name = run.name, kind = run.kind, title = run.title;
  const double threshold = run.experiment.threshold;
  const double f_engage = run.f_engage, f_disengage = run.f_disengage;
  const json config = run.config;

  PhaseTimer timer;
  RunViewer viewer(run, options);
  SimulateOptions simulate_options;
  viewer.AttachThrough(&simulate_options);
  // The diagram's picture (graphviz) is rendered while the run simulates: `dot` is a process of
  // its own (0.2 s of a 30 s flagship's 2 s), waited for after the other files are written.
  std::future<DiagramFiles> diagram_files;
  simulate_options.built = [&](const systems::Diagram& diagram) {
    diagram_files = WriteDiagramInBackground(diagram, out, name);
  };
  const SimulationResult sim = SimulateExperiment(std::move(run), simulate_options);
  timer.Lap("build_and_simulate_s");
  const std::optional<fs::path> replay_page = viewer.Finish(out, name, title);
  timer.Lap("replay_s");

  ExperimentResult result;

  // Files.
  const fs::path csv = out / (name + ".csv");
  sim.log.WriteCsv(csv);
  result.files.push_back(csv);

  result.summary = sim.summary;

  const fs::path snapshot_path = WriteSnapshots(out, name, kind, threshold, sim.snapshots);
  result.files.push_back(snapshot_path);
  const fs::path config_path = out / (name + ".config.json");
  WriteJson(config, config_path.string());
  result.files.push_back(config_path);
  if (replay_page) result.files.push_back(*replay_page);
  timer.Lap("log_and_summary_s");
  const DiagramFiles drawn = diagram_files.get();  // rethrows graphviz's error
  result.files.push_back(drawn.dot);
  result.files.push_back(drawn.png);
  timer.Lap("diagram_wait_s");
  // Where the process's time went, up to here (the plots come after the summary is written).
  json& phases = result.summary["process_phases_s"] = json::object();
  for (const auto& [phase, seconds] : timer.phases().items()) phases[phase] = seconds;
  const fs::path summary = out / (name + ".summary.json");
  WriteJson(result.summary, summary.string());
  result.files.push_back(summary);

  if (!options.no_plots) {
    const PlotInputs plot{.csv = csv,
                          .snapshots = snapshot_path,
                          .prefix = (out / name).string(),
                          .kind = kind,
                          .title = title,
                          .threshold = threshold,
                          .f_engage = f_engage,
                          .f_disengage = f_disengage,
                          .has_snapshots = !sim.snapshots.empty()};
    for (auto& picture : PlotRun(plot)) result.files.push_back(std::move(picture));
    timer.Lap("plots_s");
  }
  result.phases = timer.phases();
  return result;
}

void PrintResult(const std::string& program, const ExperimentResult& result) {
  const json& s = result.summary;
  std::cout << program << ": simulated " << Fmt(s["sim_time_s"].get<double>()) << " s in "
            << Fmt(s["wall_time_s"].get<double>()) << " s wall time ("
            << (s["realtime_factor"].is_null() ? std::string("-")
                                               : Fmt(s["realtime_factor"].get<double>()))
            << "x real time)\n";
  json shown = s;
  shown.erase("simulator");
  std::cout << "summary:\n" << shown.dump(2) << "\n";
  std::cout << "process phases (s):";
  double total = 0.0;
  for (const auto& [phase, seconds] : result.phases.items()) {
    std::cout << " " << phase.substr(0, phase.size() - 2) << " " << Fmt(seconds.get<double>());
    total += seconds.get<double>();
  }
  std::cout << ", total " << Fmt(total) << "\n";
  std::cout << "files:\n";
  for (const auto& f : result.files) std::cout << "  " << f.string() << "\n";
}

}  // namespace dac::experiments
