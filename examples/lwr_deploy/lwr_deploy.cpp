// dac_lwr_deploy — the LWR phantom experiment on the robot: the deployment diagram
// (diagrams/lwr_phantom_deploy.h: markers over UDP → template surface → metaball field →
// hands-on controller → safety monitor → FriRobot) stepped by the RealtimeExecutor, each tick
// paced by the KRC's FRI measurement (TickSource::kExternal).
//
//   dac_lwr_deploy [--fri-port P] [--krc-address HOST] [--marker-port P] [--marker-sender HOST]
//                  [--duration S] [--out DIR] [--config FILE] [--cycle-ms N]
//                  [--startup-timeout S] [--timeout-cycles N] [--realtime MODE] [--priority N]
//                  [--cpu N] [--stop-after-fault S] [--no-plots] [--inject-nan-torque-at S]
//
// Logging: every tick pushes one row into a LogRing (CsvLogWriter: no allocation, no blocking in
// the tick; a drain thread writes DIR/lwr_deploy.csv). Columns: the experiments' run log (t,
// level_set, clearance, ee_x, ee_y, ee_z, ee_x_des, user_force, engaged, tau_1..tau_7; see
// examples/common/run_log.h) with, on the robot,
//   clearance   NaN: there is no true surface on the robot (only the markers' template)
//   ee_x_des    NaN: no commanded x (the operator's hand is not measured)
//   user_force  ‖force part of the KRC's estExtTcpFT‖ (N; the emulator reports 0)
//   tau_i       what the robot is sent (the safety monitor's output)
// then safety_mode (0 ok, 1 safe hold, 2 fault), cloud_age (s), marker_time (sender timestamp of
// the newest marker frame, NaN before one), fri_fresh, fri_commanding, fri_quality (0..3, -1
// invalid), fri_fault (FriRobotFault code), switch_count, last_switch_t, last_switch_f and
// q_1..q_7. Safety transitions go to DIR/lwr_deploy.safety.csv the same way (t, from, to, cause,
// joint, value; codes of SafetyMode / SafetyCause) and are printed at the end.
//
// Also writes DIR/lwr_deploy.summary.json (examples/common/run_summary.h's figures, plus the
// executor's timing statistics, the FRI link and marker stream counters and the safety
// transitions), DIR/lwr_deploy.config.json, the diagram (DOT, PNG) and the plots
// (examples/plots/plot_experiment.py) unless --no-plots.
//
// End of a run: at --duration, on SIGINT/SIGTERM, or --stop-after-fault s after the safety
// monitor or FriRobot latched a fault. The PC then withdraws its request for command mode and
// runs until the KRC is back in MON (at most 0.5 s). Exit status: 0 a run without a latched
// fault, 3 a run ended by a latched fault (outputs written), 2 bad arguments, 1 any other error.
//
// --inject-nan-torque-at S (fault injection, for tests): from t = S the controller's torque has
// NaN added (an Adder in front of the safety monitor, config.torque_offset_input).
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dac/diagrams/lwr_phantom_deploy.h"
#include "dac/hardware/realtime/csv_log_writer.h"
#include "dac/hardware/realtime/realtime_executor.h"
#include "dac/systems/framework/context.h"
#include "examples/common/config_io.h"
#include "examples/common/experiment_configs.h"
#include "examples/common/output_files.h"
#include "examples/common/run_log.h"
#include "examples/common/run_summary.h"

namespace {

namespace hw = dac::hardware;
namespace ex = dac::examples;
using nlohmann::json;

std::atomic<hw::RealtimeExecutor*> g_executor{nullptr};
extern "C" void OnSignal(int) {
  if (auto* e = g_executor.load()) e->Stop();
}

struct DeployExampleConfig {
  dac::diagrams::LwrPhantomDeployConfig scenario = dac::diagrams::LwrPhantomDeployConfig::Default();
};

template <class V>
void VisitFields(V& v, DeployExampleConfig& c) {
  using ex::Limits;
  auto& s = c.scenario;
  ex::VisitArm(v, s.arm);
  ex::VisitPhantom(v, s.phantom);
  v.Section("markers",
            [&](V& m) { m.Number("hold_period", s.markers.hold_period, Limits::NonNegative()); });
  ex::VisitField(v, s.field);
  auto& o = s.controller;
  v.Section("controller", [&](V& k) {
    k.Number("f_engage", o.engage_level);
    k.Number("f_disengage", o.disengage_level);
    k.Check(o.disengage_level > o.engage_level, "f_disengage", "must be greater than f_engage");
    ex::VisitImplicitFunction(k, o.implicit_function);
    k.Section("posture", [&](V& t) {
      t.Number("kp", o.posture.kp, Limits::NonNegative());
      t.Number("kd", o.posture.kd, Limits::NonNegative());
      t.Vector("target", o.posture_target, ex::kAnyLengthOrEmpty);
    });
    ex::VisitHierarchy(k, o.hierarchy);
  });
  v.Section("safety",
            [&](V& k) { k.Number("max_cloud_age", s.max_cloud_age, Limits::Positive()); });
}

std::vector<std::string> LogColumns() {
  std::vector<std::string> c = ex::RunLogColumns(7);
  for (const char* extra :
       {"safety_mode", "cloud_age", "marker_time", "fri_fresh", "fri_commanding", "fri_quality",
        "fri_fault", "switch_count", "last_switch_t", "last_switch_f"}) {
    c.emplace_back(extra);
  }
  for (int i = 1; i <= 7; ++i) c.push_back("q_" + std::to_string(i));
  return c;
}

double QualityCode(hw::fri::Quality q) {
  return q == hw::fri::Quality::kInvalid ? -1.0 : static_cast<double>(q);
}

json Histogram(const hw::DurationHistogram& h) {
  return json{{"count", h.total()},
              {"mean_us", 1e-3 * h.mean_ns()},
              {"p50_us", 1e-3 * static_cast<double>(h.Percentile(0.5))},
              {"p99_us", 1e-3 * static_cast<double>(h.Percentile(0.99))},
              {"max_us", 1e-3 * static_cast<double>(h.max_ns())}};
}

int Run(int argc, char** argv) {
  CLI::App app{"LWR 4+ hands-on constraint on the phantom, on the robot (FRI) in real time"};
  int fri_port = 49938, marker_port = 49950, cycle_ms = 1, priority = 80, cpu = -1;
  std::string krc_address, marker_sender, config_file, realtime = "best-effort";
  double duration = 30, startup_timeout = 5, timeout_cycles = 3, stop_after_fault = 0.5;
  double nan_at = -1;
  std::filesystem::path out = "out";
  bool no_plots = false;
  app.add_option("--fri-port", fri_port, "the PC's FRI UDP port (KRC FRI.xml)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--krc-address", krc_address, "accept FRI packets only from this address");
  app.add_option("--marker-port", marker_port, "UDP port of the marker stream")
      ->check(CLI::Range(1, 65535));
  app.add_option("--marker-sender", marker_sender, "accept markers only from this address");
  app.add_option("--duration", duration, "run time in s (FRI cycles x cycle)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--out", out, "output folder (created)");
  app.add_option("--config", config_file, "scenario config (JSON or YAML)")
      ->check(CLI::ExistingFile);
  app.add_option("--cycle-ms", cycle_ms, "FRI cycle in ms (friOpen on the KRC)")
      ->check(CLI::Range(1, 100));
  app.add_option("--startup-timeout", startup_timeout, "s to wait for the KRC's first packet")
      ->check(CLI::Range(0.01, 600.0));
  app.add_option("--timeout-cycles", timeout_cycles, "missed cycles before an FRI timeout fault")
      ->check(CLI::Range(1.0, 1e6));
  app.add_option("--realtime", realtime, "real-time setup: enforce, best-effort or ignore")
      ->check(CLI::IsMember({"enforce", "best-effort", "ignore"}));
  app.add_option("--priority", priority, "SCHED_FIFO priority")->check(CLI::Range(1, 99));
  app.add_option("--cpu", cpu, "pin the control thread to this CPU (-1: no)");
  app.add_option("--stop-after-fault", stop_after_fault, "s of safe state after a latched fault")
      ->check(CLI::Range(0.0, 60.0));
  app.add_flag("--no-plots", no_plots, "skip the matplotlib plots");
  app.add_option("--inject-nan-torque-at", nan_at, "fault injection: NaN torque from this t (s)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  DeployExampleConfig config;
  if (!config_file.empty()) {
    const ex::ConfigTree tree = ex::LoadConfigTree(config_file);
    ex::ConfigReader::Read(tree, config,
                           [](ex::ConfigReader& r, DeployExampleConfig& c) { VisitFields(r, c); });
  }
  auto& sc = config.scenario;
  const double cycle = cycle_ms * 1e-3;
  sc.fri.cycle = cycle;
  sc.fri.bind = hw::Endpoint::Any(static_cast<std::uint16_t>(fri_port));
  if (!krc_address.empty()) sc.fri.krc = hw::Endpoint::Parse(krc_address, 0);
  sc.fri.startup_timeout = startup_timeout;
  sc.fri.timeout_cycles = timeout_cycles;
  sc.marker_stream.bind = hw::Endpoint::Any(static_cast<std::uint16_t>(marker_port));
  if (!marker_sender.empty()) sc.marker_stream.sender = hw::Endpoint::Parse(marker_sender, 0);
  sc.torque_offset_input = nan_at >= 0;

  std::filesystem::create_directories(out);
  const std::string name = "lwr_deploy";
  const auto csv_path = out / (name + ".csv");
  const auto safety_path = out / (name + ".safety.csv");
  const std::vector<std::string> columns = LogColumns();
  hw::CsvLogWriter log(csv_path, columns);
  hw::CsvLogWriter safety_log(safety_path, {"t", "from", "to", "cause", "joint", "value"},
                              hw::CsvLogWriterConfig{.capacity = 256});
  sc.on_safety_transition = [&safety_log](const hw::SafetyTransition& t) {
    safety_log.TryPush({t.time, static_cast<double>(t.from), static_cast<double>(t.to),
                        static_cast<double>(t.cause), static_cast<double>(t.joint), t.value});
  };

  dac::diagrams::LwrPhantomDeployDiagram deploy = dac::diagrams::BuildLwrPhantomDeploy(sc);
  const dac::systems::Diagram& diagram = *deploy.diagram;
  std::vector<std::filesystem::path> files;
  {
    const ex::DiagramFiles d = ex::WriteDiagram(diagram, out, name);
    files.push_back(d.dot);
    files.push_back(d.png);
  }
  const json effective = ex::ConfigWriter::Write(
      config, [](ex::ConfigWriter& w, DeployExampleConfig& c) { VisitFields(w, c); });
  ex::WriteJson(effective, (out / (name + ".config.json")).string());
  files.push_back(out / (name + ".config.json"));

  hw::RealtimeExecutorConfig rc;
  rc.tick_source = hw::TickSource::kExternal;
  rc.period = std::chrono::nanoseconds(static_cast<std::int64_t>(cycle_ms) * 1'000'000);
  rc.realtime = realtime == "enforce"  ? hw::RealtimeConfig::kEnforce
                : realtime == "ignore" ? hw::RealtimeConfig::kIgnore
                                       : hw::RealtimeConfig::kBestEffort;
  rc.priority = priority;
  rc.cpu = cpu;
  hw::RealtimeExecutor executor(diagram, nullptr, rc);
  const int offset_input =
      sc.torque_offset_input ? diagram.GetInputPort("torque_offset").get_index() : -1;
  if (offset_input >= 0) {
    executor.get_mutable_context().FixInputVector(offset_input, Eigen::VectorXd::Zero(7));
  }
  executor.Initialize();  // binds the FRI and marker sockets
  std::printf("dac_lwr_deploy: FRI on %s (cycle %d ms), markers on %s, %g s -> %s\n",
              deploy.fri_robot->GetSession(executor.get_context()).local().ToString().c_str(),
              cycle_ms, sc.marker_stream.bind.ToString().c_str(), duration, out.string().c_str());
  std::fflush(stdout);

  // The tick's monitor: one log row, fault watch, fault injection. Allocation-free.
  const auto& p_level = diagram.GetOutputPort("level_set");
  const auto& p_tool = diagram.GetOutputPort("tool_position");
  const auto& p_engaged = diagram.GetOutputPort("engaged");
  const auto& p_torque = diagram.GetOutputPort("torque");
  const auto& p_mode = diagram.GetOutputPort("safety_mode");
  const auto& p_age = diagram.GetOutputPort("cloud_age");
  const auto& p_switch = diagram.GetOutputPort("last_switch");
  const hw::FriRobot& robot = *deploy.fri_robot;
  const hw::MarkerReceiver& receiver = *deploy.receiver;
  std::vector<double> row(columns.size(), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bool fault_seen = false, injected = false, stopping = false;
  double fault_time = 0;
  executor.set_monitor([&](const hw::TickInfo& info, const dac::systems::Context& root) {
    const auto& m = robot.GetMeasurement(root);
    const auto& ms = receiver.GetState(root).status;
    const Eigen::VectorXd& x = p_tool.Eval(root);
    const Eigen::VectorXd& tau = p_torque.Eval(root);
    const Eigen::VectorXd& sw = p_switch.Eval(root);
    const double mode = p_mode.Eval(root)[0];
    const auto& ft = m.packet.data.est_ext_tcp_ft;
    std::size_t k = 0;
    row[k++] = info.time;
    row[k++] = p_level.Eval(root)[0];
    row[k++] = nan;  // clearance: no true surface on the robot
    for (int i = 0; i < 3; ++i) row[k++] = x[i];
    row[k++] = nan;  // ee_x_des: no commanded x
    row[k++] = std::sqrt(double(ft[0]) * ft[0] + double(ft[1]) * ft[1] + double(ft[2]) * ft[2]);
    row[k++] = p_engaged.Eval(root)[0] > 0.5 ? 1.0 : 0.0;
    for (int i = 0; i < 7; ++i) row[k++] = tau[i];
    row[k++] = mode;
    row[k++] = p_age.Eval(root)[0];
    row[k++] = ms.has_frame ? ms.sender_time : nan;
    row[k++] = m.status.fresh ? 1.0 : 0.0;
    row[k++] = m.status.commanding ? 1.0 : 0.0;
    row[k++] = m.valid ? QualityCode(m.packet.intf.quality) : -1.0;
    row[k++] = static_cast<double>(m.status.fault);
    for (int i = 0; i < 3; ++i) row[k++] = sw[i];
    for (int i = 0; i < 7; ++i) row[k++] = m.q[i];
    log.TryPush(row);

    if (stopping) {
      return m.status.krc_state != hw::fri::InterfaceState::kCommand ||
                     m.status.fault != hw::FriRobotFault::kNone
                 ? hw::TickAction::kStop
                 : hw::TickAction::kContinue;
    }
    if (!fault_seen && (mode >= 2.0 || m.status.fault != hw::FriRobotFault::kNone)) {
      fault_seen = true;
      fault_time = info.time;
    }
    if (fault_seen && info.time - fault_time >= stop_after_fault) return hw::TickAction::kStop;
    if (offset_input >= 0 && !injected && info.time >= nan_at) {
      injected = true;  // fault injection only: this fix allocates, once
      executor.get_mutable_context().FixInputVector(offset_input,
                                                    Eigen::VectorXd::Constant(7, nan));
    }
    return hw::TickAction::kContinue;
  });

  g_executor = &executor;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const auto wall_start = std::chrono::steady_clock::now();
  // The first tick waits for the KRC's first measurement (up to --startup-timeout): keep it out
  // of the timing statistics.
  hw::ExecutorStatus status = executor.Run(cycle);
  executor.ResetStatistics();
  if (status == hw::ExecutorStatus::kReachedDuration) status = executor.Run(duration - cycle);
  const double wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  // Withdraw the request for CMD and run until the KRC is back in MON (bounded).
  stopping = true;
  robot.GetSession(executor.get_context()).client().RequestMonitor();
  executor.Run(0.5);
  g_executor = nullptr;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  log.Close();
  safety_log.Close();
  files.push_back(csv_path);
  files.push_back(safety_path);

  // Statistics.
  const dac::systems::Context& root = executor.get_context();
  const hw::RealtimeStatistics& st = executor.statistics();
  const hw::FriRobotMeasurement& m = robot.GetMeasurement(root);
  const hw::FriLinkStats& ls = m.stats;
  const hw::MarkerStreamStats& mk = receiver.GetState(root).status.stats;
  const hw::SafetyMonitorState& safety = deploy.safety->GetState(root);
  std::printf(
      "executor: %lld ticks, compute mean %.1f us p99 %.1f us max %.1f us; period p50 %.1f"
      " us p99 %.1f us max %.1f us; jitter p99 %.1f us; realtime setup: %s\n",
      static_cast<long long>(st.ticks), 1e-3 * st.compute_time.mean_ns(),
      1e-3 * st.compute_time.Percentile(0.99), 1e-3 * st.compute_time.max_ns(),
      1e-3 * st.period.Percentile(0.5), 1e-3 * st.period.Percentile(0.99),
      1e-3 * st.period.max_ns(), 1e-3 * st.wake_latency.Percentile(0.99),
      executor.setup_status().attempted
          ? (executor.setup_status().ok() ? "ok" : executor.setup_status().failures.c_str())
          : "not attempted");
  std::printf(
      "fri: measurements %llu, missed cycles %llu, gaps %llu, superseded %llu, "
      "duplicates %llu, reordered %llu, rejected %llu, commands %llu, clamped %llu, "
      "answer rate %.3f, latency %.1f us, jitter %.1f us, fault: %s\n",
      static_cast<unsigned long long>(ls.measurements),
      static_cast<unsigned long long>(ls.missed_cycles), static_cast<unsigned long long>(ls.gaps),
      static_cast<unsigned long long>(ls.superseded),
      static_cast<unsigned long long>(ls.duplicates), static_cast<unsigned long long>(ls.reordered),
      static_cast<unsigned long long>(ls.rejected_total()),
      static_cast<unsigned long long>(ls.commands_sent),
      static_cast<unsigned long long>(ls.clamped), ls.answer_rate, 1e6 * ls.latency,
      1e6 * ls.jitter, hw::ToString(m.status.fault));
  std::printf("markers: accepted %llu, lost %llu, stale %llu, rejected %llu\n",
              static_cast<unsigned long long>(mk.accepted),
              static_cast<unsigned long long>(mk.frames_lost),
              static_cast<unsigned long long>(mk.stale_frames()),
              static_cast<unsigned long long>(mk.rejected_total()));
  std::printf("log: %llu rows, %llu dropped\n", static_cast<unsigned long long>(log.rows_written()),
              static_cast<unsigned long long>(log.dropped()));
  json transitions = json::array();
  std::printf("safety transitions (%llu):\n", static_cast<unsigned long long>(safety.log.total));
  for (std::size_t i = 0; i < safety.log.size(); ++i) {
    const std::string d = safety.log.at(i).Describe();
    std::printf("  %s\n", d.c_str());
    transitions.push_back(d);
  }

  // Summary (the experiments' figures from the CSV, plus the deployment's own).
  const ex::RunLog run_log = ex::RunLog::ReadCsv(csv_path);
  std::vector<ex::ModeSwitchEvent> switches;
  {
    const auto count = run_log.Column("switch_count");
    const auto ts = run_log.Column("last_switch_t");
    const auto fs = run_log.Column("last_switch_f");
    const auto engaged = run_log.Column("engaged");
    double seen = 0;
    for (std::size_t i = 0; i < count.size(); ++i) {
      if (count[i] > seen) {
        switches.push_back({ts[i], engaged[i] > 0.5, fs[i]});
        seen = count[i];
      }
    }
  }
  ex::SummaryOptions so;
  so.threshold = deploy.threshold;
  so.sim_time_s = root.get_time();
  so.wall_time_s = wall_time;
  json summary = ex::ComputeSummary(run_log, switches, so);
  summary["name"] = "dac_lwr_deploy";
  summary["threshold"] = deploy.threshold;
  summary["f_engage"] = sc.controller.engage_level;
  summary["f_disengage"] = sc.controller.disengage_level;
  const bool faulted = fault_seen || m.status.fault != hw::FriRobotFault::kNone ||
                       safety.status.mode == hw::SafetyMode::kFault;
  summary["end"] = status == hw::ExecutorStatus::kReachedDuration ? "duration"
                   : status == hw::ExecutorStatus::kStopRequested ? "signal"
                                                                  : "fault";
  summary["faulted"] = faulted;
  summary["executor"] = json{{"ticks", st.ticks},
                             {"overruns", st.overruns},
                             {"compute_time", Histogram(st.compute_time)},
                             {"period", Histogram(st.period)},
                             {"jitter", Histogram(st.wake_latency)}};
  summary["fri"] = json{{"measurements", ls.measurements},
                        {"missed_cycles", ls.missed_cycles},
                        {"gaps", ls.gaps},
                        {"superseded", ls.superseded},
                        {"duplicates", ls.duplicates},
                        {"reordered", ls.reordered},
                        {"rejected", ls.rejected_total()},
                        {"commands_sent", ls.commands_sent},
                        {"clamped", ls.clamped},
                        {"answer_rate", ls.answer_rate},
                        {"fault", hw::ToString(m.status.fault)},
                        {"fault_code", static_cast<int>(m.status.fault)}};
  summary["markers"] = json{{"accepted", mk.accepted},
                            {"frames_lost", mk.frames_lost},
                            {"stale", mk.stale_frames()},
                            {"rejected", mk.rejected_total()}};
  summary["safety"] = json{{"final_mode", static_cast<int>(safety.status.mode)},
                           {"final_cause", hw::ToString(safety.status.cause)},
                           {"transitions", transitions},
                           {"hold_updates", safety.status.hold_updates},
                           {"fault_updates", safety.status.fault_updates}};
  summary["log"] = json{{"rows", log.rows_written()}, {"dropped", log.dropped()}};
  const auto summary_path = out / (name + ".summary.json");
  ex::WriteJson(summary, summary_path.string());
  files.push_back(summary_path);

  if (!no_plots) {
    const auto snapshots = out / (name + ".snapshots.json");
    std::ofstream(snapshots) << R"({"name": "lwr_deploy", "kind": "lwr", "snapshots": []})" << '\n';
    const std::string prefix = (out / name).string();
    ex::RunPlotScript(
        "plot_experiment.py",
        {"--csv", csv_path.string(), "--snapshots", snapshots.string(), "--out", prefix, "--kind",
         "lwr", "--title", "LWR 4+ on the phantom (FRI)", "--threshold",
         std::to_string(deploy.threshold), "--f-engage", std::to_string(sc.controller.engage_level),
         "--f-disengage", std::to_string(sc.controller.disengage_level)});
    for (const char* suffix : {"_level_set.png", "_x.png", "_user_force.png"}) {
      files.push_back(prefix + suffix);
    }
  }
  json shown = summary;
  shown.erase("executor");
  std::printf("summary: %s\nfiles:\n", shown.dump(2).c_str());
  for (const auto& f : files) std::printf("  %s\n", f.string().c_str());
  return faulted ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "dac_lwr_deploy: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dac_lwr_deploy: error: %s\n", e.what());
    return 1;
  }
}
