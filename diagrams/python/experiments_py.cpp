/// The paper's scenarios and studies from Python: run_experiment(scenario, config) with the
/// config a dict of the same keys as a --config file (read by the same ConfigReader, so unknown
/// keys and bad values raise ValueError with the same messages), returning the summary and the
/// run's log as a numpy array (the run's own buffer, no copy); write_experiment (the program's
/// files, the live browser view); default_config(scenario); run_campaign(spec) with the spec a dict
/// or a file, returning its table. And the run's instrument for a diagram built in Python:
/// RunRecorder (the log SimulateExperiment writes) and run_simulator_config (the Simulator's
/// settings of a run section), so that a scenario assembled block by block is run and logged as
/// the example program runs its own (examples/python/flagship_blocks.py).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dac/diagrams/campaign/campaign.h"
#include "dac/diagrams/campaign/spec.h"
#include "dac/diagrams/experiments/config_io.h"
#include "dac/diagrams/experiments/experiment_configs.h"
#include "dac/diagrams/experiments/experiment_runner.h"
#include "dac/diagrams/experiments/experiment_runs.h"
#include "dac/diagrams/experiments/run_recorder.h"
#include "dac/systems/analysis/campaign/engine.h"
#include "internal/bindings.h"

namespace dac::python {

namespace xp = experiments;

namespace {

const char* const kScenarios = "lwr_phantom, planar_known, planar_unknown";

/// A dict (or None) as the ConfigTree a --config file would give; `source` names it in errors.
xp::ConfigTree TreeOf(py::handle dict, const std::string& source) {
  xp::ConfigTree tree;
  tree.source = source;
  if (dict.is_none()) return tree;
  if (!py::isinstance<py::dict>(dict)) {
    throw py::type_error(source + ": expected a dict, got " +
                         std::string(py::str(py::type::of(dict).attr("__name__"))));
  }
  const std::string text = py::str(py::module_::import("json").attr("dumps")(dict));
  return xp::ParseConfigText(text, "json", source);
}

py::object ToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

template <class Config>
Config Read(const xp::ConfigTree& tree) {
  Config config = Config::Default();
  xp::ConfigReader::Read(tree, config, [](xp::ConfigReader& r, Config& c) { VisitFields(r, c); });
  return config;
}

xp::ExperimentRun MakeRun(const std::string& scenario, py::handle config) {
  const xp::ConfigTree tree = TreeOf(config, "config of " + scenario);
  if (scenario == "lwr_phantom")
    return xp::MakeExperimentRun(Read<xp::LwrPhantomExampleConfig>(tree));
  if (scenario == "planar_known")
    return xp::MakeExperimentRun(Read<xp::PlanarKnownExampleConfig>(tree));
  if (scenario == "planar_unknown") {
    return xp::MakeExperimentRun(Read<xp::PlanarUnknownExampleConfig>(tree));
  }
  throw std::invalid_argument("run_experiment: unknown scenario '" + scenario + "' (" + kScenarios +
                              ")");
}

/// The log as a rows × columns numpy array without a copy: the RunLog moves into a capsule that
/// the array keeps alive (nothing else holds the log, so nothing can change or move its values).
py::array_t<double> LogArray(xp::RunLog&& log) {
  auto* owned = new xp::RunLog(std::move(log));
  py::capsule base(owned, [](void* p) { delete static_cast<xp::RunLog*>(p); });
  const auto rows = static_cast<py::ssize_t>(owned->num_rows());
  const auto cols = static_cast<py::ssize_t>(owned->num_columns());
  const auto row_stride = static_cast<py::ssize_t>(sizeof(double)) * cols;
  return py::array_t<double>({rows, cols}, {row_stride, static_cast<py::ssize_t>(sizeof(double))},
                             owned->values().data(), base);
}

/// The scenario's diagram (the experiment's, as SimulateExperiment simulates it, without the
/// run's recorder), its robot, T and the true surface's normal: to put into a diagram of one's
/// own, attach a viewer to, simulate.
py::dict BuildScenarioPy(const std::string& scenario, py::handle config) {
  xp::ExperimentRun run = MakeRun(scenario, config);
  py::dict out;
  out["diagram"] = py::cast(std::move(run.experiment.diagram));
  out["model"] = py::cast(run.experiment.model);
  out["threshold"] = run.experiment.threshold;
  out["surface_normal"] = Eigen::Vector3d(run.experiment.surface_normal);
  out["config"] = ToPython(run.config);
  return out;
}

py::dict RunExperimentPy(const std::string& scenario, py::handle config) {
  xp::ExperimentRun run = MakeRun(scenario, config);
  xp::SimulationResult result;
  {
    py::gil_scoped_release release;
    xp::SimulateOptions options;
    options.snapshots = false;
    result = xp::SimulateExperiment(std::move(run), options);
  }
  py::dict out;
  out["summary"] = ToPython(result.summary);
  out["columns"] = py::cast(result.log.names());
  out["log"] = LogArray(std::move(result.log));
  py::list switches;
  for (const auto& s : result.switches) {
    switches.append(py::make_tuple(s.time, s.engaged, s.level_set));
  }
  out["switches"] = switches;
  return out;
}

py::dict WriteExperimentPy(const std::string& scenario, py::handle config, const std::string& out,
                           bool plots, int viewer_port, double viewer_wait, double viewer_keep) {
  xp::ExperimentRun run = MakeRun(scenario, config);
  xp::ExperimentOptions options;
  options.out = out;
  options.no_plots = !plots;
  options.viewer_port = viewer_port;
  options.viewer_wait = viewer_wait;
  options.viewer_keep = viewer_keep;
  xp::ExperimentResult result;
  {
    py::gil_scoped_release release;
    result = xp::RunExperiment(std::move(run), options);
  }
  py::dict d;
  d["summary"] = ToPython(result.summary);
  py::list files;
  for (const auto& f : result.files) files.append(f.string());
  d["files"] = files;
  return d;
}

py::dict DefaultConfig(const std::string& scenario) {
  if (scenario == "lwr_phantom")
    return ToPython(xp::DumpConfig(xp::LwrPhantomExampleConfig::Default()));
  if (scenario == "planar_known")
    return ToPython(xp::DumpConfig(xp::PlanarKnownExampleConfig::Default()));
  if (scenario == "planar_unknown") {
    return ToPython(xp::DumpConfig(xp::PlanarUnknownExampleConfig::Default()));
  }
  throw std::invalid_argument("default_config: unknown scenario '" + scenario + "' (" + kScenarios +
                              ")");
}

py::dict RunCampaignPy(py::handle spec, const std::string& out, int workers, py::object limit) {
  campaign::CampaignSpec parsed = py::isinstance<py::dict>(spec)
                                      ? campaign::ParseSpec(TreeOf(spec, "campaign spec"))
                                      : campaign::LoadSpec(py::str(spec).cast<std::string>());
  campaign::CampaignReport report;
  {
    py::gil_scoped_release release;
    const campaign::Campaign c(std::move(parsed));
    auto engine = campaign::MakeLocalEngine(workers);
    campaign::CampaignOptions options;
    options.out = out;
    options.force = true;
    options.no_plots = true;
    if (!limit.is_none()) options.limit = limit.cast<std::size_t>();
    report = campaign::RunCampaign(c, *engine, options);
  }
  py::dict result;
  result["total"] = report.total;
  result["ran"] = report.ran;
  result["ok"] = report.ok;
  result["errors"] = report.errors;
  result["failures"] = report.failures;
  result["complete"] = report.complete;
  result["first_error"] = report.first_error;
  py::list files;
  for (const auto& f : report.files) files.append(f.string());
  result["files"] = files;
  return result;
}

systems::SimulatorConfig RunSimulatorConfig(py::handle run) {
  xp::ConfigTree tree = TreeOf(py::dict(py::arg("run") = run), "run section");
  xp::RunConfig config;
  xp::ConfigReader::Read(tree, config,
                         [](xp::ConfigReader& r, xp::RunConfig& c) { VisitRun(r, c); });
  return xp::SimulatorConfigFor(config.integrator, config.relative_tolerance);
}

void BindRunRecorder(py::module_& m) {
  using xp::RunRecorder;
  const auto ref = py::return_value_policy::reference_internal;
  py::class_<RunRecorder, systems::LeafSystem> recorder(
      m, "RunRecorder",
      "The experiments' instrument (diagrams/experiments/run_recorder.h): the exported outputs "
      "of an experiment diagram → one log row every log_period, and the mode switches.");
  recorder
      .def(py::init<int, double, bool, const Eigen::Vector3d&>(), py::arg("num_joints"),
           py::arg("log_period"), py::arg("with_switch_record"),
           py::arg("surface_normal") = Eigen::Vector3d::Zero())
      .def(
          "GetLog",
          [](const RunRecorder& r, const systems::Context& root) {
            const xp::RunLog& log = r.GetLog(root);
            py::array_t<double> out({static_cast<py::ssize_t>(log.num_rows()),
                                     static_cast<py::ssize_t>(log.num_columns())});
            if (!log.values().empty()) {
              std::copy(log.values().begin(), log.values().end(), out.mutable_data());
            }
            return out;
          },
          py::arg("root_context"),
          "The log so far, rows × columns (a copy: the log grows as the simulator advances).")
      .def(
          "GetLogColumns",
          [](const RunRecorder& r, const systems::Context& root) { return r.GetLog(root).names(); },
          py::arg("root_context"))
      .def(
          "GetSwitches",
          [](const RunRecorder& r, const systems::Context& root) {
            py::list switches;
            for (const auto& s : r.GetSwitches(root)) {
              switches.append(py::make_tuple(s.time, s.engaged, s.level_set));
            }
            return switches;
          },
          py::arg("root_context"), "(time, engaged, level_set) of each mode switch.");
  const auto port = [](const char* name) {
    return
        [name](const RunRecorder& r) -> const systems::InputPort& { return r.GetInputPort(name); };
  };
  recorder.def("get_tool_position_input_port", port("tool_position"), ref)
      .def("get_target_position_input_port", port("target_position"), ref)
      .def("get_user_force_input_port", port("user_force"), ref)
      .def("get_engaged_input_port", port("engaged"), ref)
      .def("get_level_set_input_port", port("level_set"), ref)
      .def("get_torque_input_port", port("torque"), ref)
      .def("get_true_field_input_port", port("true_field"), ref)
      .def("get_robot_state_input_port", port("robot_state"), ref)
      .def("get_last_switch_input_port", port("last_switch"), ref);
}

}  // namespace

void BindExperiments(py::module_& m) {
  BindRunRecorder(m);
  m.def("run_simulator_config", &RunSimulatorConfig, py::arg("run") = py::dict(),
        "The Simulator's settings of a run section (integrator, relative_tolerance; the other "
        "keys are checked and ignored): what run_experiment simulates with.");
  m.def("run_experiment", &RunExperimentPy, py::arg("scenario"), py::arg("config") = py::none(),
        "Simulates one of the paper's scenarios (lwr_phantom, planar_known, planar_unknown) with "
        "`config`, a dict of the keys of its --config file (None: the defaults). Returns a dict: "
        "summary (dict), columns (list), log (rows × columns numpy array), switches. Releases "
        "the GIL while it simulates.");
  m.def("write_experiment", &WriteExperimentPy, py::arg("scenario"), py::arg("config") = py::none(),
        py::arg("out") = "out", py::arg("plots") = false, py::arg("viewer_port") = -1,
        py::arg("viewer_wait") = 0.0, py::arg("viewer_keep") = 0.0,
        "What the example program writes (RunExperiment): the log, summary, effective config, "
        "diagram, replay page, and with plots=True the figures, into `out`; with viewer_port >= "
        "0 (0: a free one) the live browser view of the run is served meanwhile (viewer_wait: "
        "wait up to that long for a first browser; viewer_keep: serve that long after). "
        "Returns summary and files.");
  m.def("build_scenario", &BuildScenarioPy, py::arg("scenario"), py::arg("config") = py::none(),
        "The scenario's diagram built from a config dict (the keys of --config): a dict of "
        "'diagram' (a Diagram to add to a builder of one's own or simulate), 'model' (the "
        "robot's RobotModel), 'threshold' (T), 'surface_normal' and 'config' (the effective "
        "config).");
  m.def("default_config", &DefaultConfig, py::arg("scenario"),
        "The scenario's default config, every key, as a dict.");
  m.def("_run_campaign", &RunCampaignPy, py::arg("spec"), py::arg("out"), py::arg("workers"),
        py::arg("limit"));
}

}  // namespace dac::python
