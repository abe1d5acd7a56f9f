/// The drivers from Python: the Simulator and its config (CVODE BDF/Adams, ARKODE RK), and the
/// RealtimeExecutor. AdvanceTo and Run release the GIL: other Python threads run meanwhile, and a
/// block written in Python takes the GIL back for its own calls (leaf_system_py.cpp), as a monitor
/// does (set_monitor: a callable after every step or tick that may stop the run). The driver's
/// Python object keeps its monitor in `_dac_monitor` (C++ holds it borrowed: internal/bindings.h).

#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "dac/hardware/realtime/realtime_executor.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/analysis/simulator_config.h"
#include "internal/bindings.h"

namespace dac::python {

using systems::Context;
using systems::Simulator;
using systems::SimulatorConfig;
using systems::System;

namespace {

/// The context argument of a driver's constructor: none (a default one), or a Context whose
/// Python object gives up its ownership to the driver (internal/bindings.h).
std::unique_ptr<Context> DriverContext(py::handle context, py::handle driver, const System& system,
                                       const std::string& function) {
  if (context.is_none()) return nullptr;
  const Context& c = context.cast<const Context&>();
  if (&c.system() != &system || !c.is_root()) {
    throw std::invalid_argument(
        function + ": the context is not a root context of '" + system.get_name() + "' (it is " +
        (c.is_root() ? "one of '" : "a subcontext of '") + c.system().get_name() + "')");
  }
  return TakeFromPython<Context>(context, driver, function, "the context");
}

/// Keeps `monitor` in `driver`'s __dict__ (None: removes it); returns the borrowed handle.
PyObject* KeepMonitor(py::handle driver, py::object monitor) {
  if (monitor.is_none()) {
    if (py::hasattr(driver, "_dac_monitor")) py::delattr(driver, "_dac_monitor");
    return nullptr;
  }
  if (!PyCallable_Check(monitor.ptr())) {
    throw py::type_error("set_monitor: expected a callable or None, got a " +
                         std::string(py::str(py::type::of(monitor).attr("__name__"))));
  }
  driver.attr("_dac_monitor") = monitor;
  return monitor.ptr();
}

/// Whether the monitor's result `r` asks to stop (`stop`); else kContinue, or a TypeError.
template <class Enum>
bool MonitorStops(py::handle r, Enum stop, Enum go, const char* names) {
  if (r.is_none()) return false;
  if (py::isinstance<Enum>(r)) return r.cast<Enum>() == stop;
  (void)go;
  throw py::type_error(std::string("monitor: returned a ") +
                       std::string(py::str(py::type::of(r).attr("__name__"))) + "; return " +
                       names + " or None (continue)");
}

}  // namespace

void BindAnalysis(py::module_& m) {
  py::register_exception<systems::SimulationError>(m, "SimulationError", PyExc_RuntimeError);
  py::register_exception<hardware::RealtimeExecutorError>(m, "RealtimeExecutorError",
                                                          PyExc_RuntimeError);
  py::register_exception<hardware::RealtimeSetupError>(m, "RealtimeSetupError", PyExc_RuntimeError);

  py::enum_<systems::IntegratorScheme>(m, "IntegratorScheme")
      .value("kCvodeBdf", systems::IntegratorScheme::kCvodeBdf)
      .value("kCvodeAdams", systems::IntegratorScheme::kCvodeAdams)
      .value("kArkodeExplicitRk", systems::IntegratorScheme::kArkodeExplicitRk);
  py::enum_<systems::NonlinearSolverType>(m, "NonlinearSolverType")
      .value("kNewton", systems::NonlinearSolverType::kNewton)
      .value("kFixedPoint", systems::NonlinearSolverType::kFixedPoint);
  py::enum_<systems::MonitorResult>(m, "MonitorResult")
      .value("kContinue", systems::MonitorResult::kContinue)
      .value("kTerminate", systems::MonitorResult::kTerminate);
  py::enum_<systems::SimulatorStatus>(m, "SimulatorStatus")
      .value("kReachedBoundaryTime", systems::SimulatorStatus::kReachedBoundaryTime)
      .value("kReachedTermination", systems::SimulatorStatus::kReachedTermination);

  py::class_<SimulatorConfig>(m, "SimulatorConfig", "How the Simulator integrates.")
      .def(py::init<>())
      .def_readwrite("integrator", &SimulatorConfig::integrator)
      .def_readwrite("nonlinear_solver", &SimulatorConfig::nonlinear_solver)
      .def_readwrite("relative_tolerance", &SimulatorConfig::relative_tolerance)
      .def_readwrite("absolute_tolerance", &SimulatorConfig::absolute_tolerance)
      .def_readwrite("max_step", &SimulatorConfig::max_step)
      .def_readwrite("explicit_rk_order", &SimulatorConfig::explicit_rk_order)
      .def_readwrite("max_steps_between_events", &SimulatorConfig::max_steps_between_events)
      .def_readwrite("reuse_step_size_after_reinit", &SimulatorConfig::reuse_step_size_after_reinit)
      .def_readwrite("target_realtime_rate", &SimulatorConfig::target_realtime_rate)
      .def_readwrite("progress_bar", &SimulatorConfig::progress_bar)
      .def("Validate", &SimulatorConfig::Validate);
  m.def("StiffConfig", &systems::StiffConfig, "CVODE BDF with Newton.");
  m.def("NonStiffConfig", &systems::NonStiffConfig, "The multibody plants' non-stiff path.");

  py::class_<systems::SimulatorStatistics>(m, "SimulatorStatistics")
      .def_readonly("steps", &systems::SimulatorStatistics::steps)
      .def_readonly("rhs_evaluations", &systems::SimulatorStatistics::rhs_evaluations)
      .def_readonly("discrete_updates", &systems::SimulatorStatistics::discrete_updates)
      .def_readonly("unrestricted_updates", &systems::SimulatorStatistics::unrestricted_updates)
      .def_readonly("publishes", &systems::SimulatorStatistics::publishes)
      .def_readonly("root_crossings", &systems::SimulatorStatistics::root_crossings)
      .def_readonly("reinitializations", &systems::SimulatorStatistics::reinitializations)
      .def_readonly("wall_time_s", &systems::SimulatorStatistics::wall_time_s)
      .def("ToString", &systems::SimulatorStatistics::ToString)
      .def("__repr__", &systems::SimulatorStatistics::ToString);

  py::class_<Simulator>(m, "Simulator", py::dynamic_attr(),
                        "Simulates a system (analysis/simulator.h); keeps it alive. A context "
                        "given to it becomes the simulator's (its Python object keeps the "
                        "simulator alive).")
      .def(py::init(
               [](const System& system, py::object context, std::optional<SimulatorConfig> config) {
                 auto owned = DriverContext(context, py::none(), system, "Simulator");
                 return std::make_unique<Simulator>(system, std::move(owned),
                                                    config.value_or(SimulatorConfig{}));
               }),
           py::arg("system"), py::arg("context") = py::none(), py::arg("config") = py::none(),
           py::keep_alive<1, 2>(), py::keep_alive<3, 1>())
      .def("Initialize", &Simulator::Initialize, py::call_guard<py::gil_scoped_release>())
      .def(
          "AdvanceTo",
          [](Simulator& simulator, double t) {
            if (!std::isfinite(t)) {
              throw std::invalid_argument("Simulator::AdvanceTo: boundary time is not finite");
            }
            py::gil_scoped_release release;
            return simulator.AdvanceTo(t);
          },
          py::arg("boundary_time"), "Advances to boundary_time; releases the GIL meanwhile.")
      .def(
          "set_monitor",
          [](py::object self, py::object monitor) {
            PyObject* held = KeepMonitor(self, std::move(monitor));
            if (held == nullptr) {
              self.cast<Simulator&>().set_monitor(nullptr);
              return;
            }
            self.cast<Simulator&>().set_monitor([held](const Context& context) {
              py::gil_scoped_acquire gil;
              py::object r =
                  py::handle(held)(py::cast(context, py::return_value_policy::reference));
              return MonitorStops(r, systems::MonitorResult::kTerminate,
                                  systems::MonitorResult::kContinue, "a dac.MonitorResult")
                         ? systems::MonitorResult::kTerminate
                         : systems::MonitorResult::kContinue;
            });
          },
          py::arg("monitor"),
          "monitor(root_context) after every step: MonitorResult.kTerminate stops AdvanceTo (it "
          "returns SimulatorStatus.kReachedTermination); None or kContinue go on; an exception "
          "propagates out of AdvanceTo. None removes the monitor.")
      .def("get_context", &Simulator::get_mutable_context,
           py::return_value_policy::reference_internal)
      .def("get_mutable_context", &Simulator::get_mutable_context,
           py::return_value_policy::reference_internal)
      .def("get_system", &Simulator::get_system, py::return_value_policy::reference)
      .def("get_config", &Simulator::get_config)
      .def("set_config", &Simulator::set_config, py::arg("config"))
      .def("get_statistics", &Simulator::get_statistics)
      .def("is_initialized", &Simulator::is_initialized);

  using hardware::RealtimeExecutor;
  using hardware::RealtimeExecutorConfig;
  py::enum_<hardware::RealtimeConfig>(m, "RealtimeConfig")
      .value("kEnforce", hardware::RealtimeConfig::kEnforce)
      .value("kBestEffort", hardware::RealtimeConfig::kBestEffort)
      .value("kIgnore", hardware::RealtimeConfig::kIgnore);
  py::enum_<hardware::TickSource>(m, "TickSource")
      .value("kClock", hardware::TickSource::kClock)
      .value("kExternal", hardware::TickSource::kExternal);
  py::enum_<hardware::ExecutorStatus>(m, "ExecutorStatus")
      .value("kReachedDuration", hardware::ExecutorStatus::kReachedDuration)
      .value("kStopRequested", hardware::ExecutorStatus::kStopRequested)
      .value("kMonitorStopped", hardware::ExecutorStatus::kMonitorStopped);
  py::class_<RealtimeExecutorConfig>(
      m, "RealtimeExecutorConfig",
      "tick_source kExternal with nothing blocking runs the ticks back to back (free run).")
      .def(py::init<>())
      .def_readwrite("tick_source", &RealtimeExecutorConfig::tick_source)
      .def_property(
          "period_s",
          [](const RealtimeExecutorConfig& c) {
            return std::chrono::duration<double>(c.period).count();
          },
          [](RealtimeExecutorConfig& c, double s) {
            if (!std::isfinite(s) || s <= 0) {
              throw std::invalid_argument("RealtimeExecutorConfig.period_s: must be > 0, got " +
                                          std::to_string(s));
            }
            c.period = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(s * 1e9)));
          })
      .def_readwrite("realtime", &RealtimeExecutorConfig::realtime)
      .def_readwrite("priority", &RealtimeExecutorConfig::priority)
      .def_readwrite("cpu", &RealtimeExecutorConfig::cpu)
      .def_readwrite("lock_memory", &RealtimeExecutorConfig::lock_memory)
      .def("Validate", &RealtimeExecutorConfig::Validate);
  py::class_<hardware::RealtimeStatistics>(m, "RealtimeStatistics")
      .def_readonly("ticks", &hardware::RealtimeStatistics::ticks)
      .def_readonly("overruns", &hardware::RealtimeStatistics::overruns)
      .def_readonly("skipped_deadlines", &hardware::RealtimeStatistics::skipped_deadlines)
      .def_property_readonly("compute_time_mean_ns", [](const hardware::RealtimeStatistics& s) {
        return s.compute_time.mean_ns();
      });
  py::enum_<hardware::TickAction>(m, "TickAction")
      .value("kContinue", hardware::TickAction::kContinue)
      .value("kStop", hardware::TickAction::kStop);
  py::class_<hardware::TickInfo>(m, "TickInfo", "What the executor's monitor gets after a tick.")
      .def_readonly("tick", &hardware::TickInfo::tick)
      .def_readonly("time", &hardware::TickInfo::time)
      .def_readonly("wake_latency_ns", &hardware::TickInfo::wake_latency_ns)
      .def_readonly("compute_ns", &hardware::TickInfo::compute_ns)
      .def_readonly("overrun", &hardware::TickInfo::overrun);
  py::class_<RealtimeExecutor>(m, "RealtimeExecutor", py::dynamic_attr(),
                               "Runs a diagram tick by tick (hardware/realtime); keeps it alive.")
      .def(py::init([](const System& system, py::object context,
                       std::optional<RealtimeExecutorConfig> config) {
             auto owned = DriverContext(context, py::none(), system, "RealtimeExecutor");
             return std::make_unique<RealtimeExecutor>(system, std::move(owned),
                                                       config.value_or(RealtimeExecutorConfig{}));
           }),
           py::arg("system"), py::arg("context") = py::none(), py::arg("config") = py::none(),
           py::keep_alive<1, 2>(), py::keep_alive<3, 1>())
      .def("Initialize", &RealtimeExecutor::Initialize, py::call_guard<py::gil_scoped_release>())
      .def("Run", &RealtimeExecutor::Run, py::arg("duration"),
           py::call_guard<py::gil_scoped_release>(),
           "Runs ticks for `duration` seconds of deadlines; releases the GIL meanwhile.")
      .def(
          "set_monitor",
          [](py::object self, py::object monitor) {
            PyObject* held = KeepMonitor(self, std::move(monitor));
            if (held == nullptr) {
              self.cast<RealtimeExecutor&>().set_monitor(nullptr);
              return;
            }
            self.cast<RealtimeExecutor&>().set_monitor(
                [held](const hardware::TickInfo& info, const Context& context) {
                  py::gil_scoped_acquire gil;
                  py::object r =
                      py::handle(held)(info, py::cast(context, py::return_value_policy::reference));
                  return MonitorStops(r, hardware::TickAction::kStop,
                                      hardware::TickAction::kContinue, "a dac.TickAction")
                             ? hardware::TickAction::kStop
                             : hardware::TickAction::kContinue;
                });
          },
          py::arg("monitor"),
          "monitor(tick_info, root_context) after every tick: TickAction.kStop ends Run (it "
          "returns ExecutorStatus.kMonitorStopped); None or kContinue go on; an exception is "
          "a RealtimeExecutorError naming the tick, the Python one nested. None removes it.")
      .def("Stop", &RealtimeExecutor::Stop)
      .def("statistics", &RealtimeExecutor::statistics, py::return_value_policy::reference_internal)
      .def("get_context", &RealtimeExecutor::get_mutable_context,
           py::return_value_policy::reference_internal)
      .def("next_tick", &RealtimeExecutor::next_tick);
}

}  // namespace dac::python
