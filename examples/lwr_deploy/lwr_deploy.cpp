// dac_lwr_deploy — the LWR phantom experiment on the robot: the deployment diagram
// (diagrams/lwr_phantom_deploy.h: markers over UDP → template surface → metaball field →
// hands-on controller → safety monitor → FriRobot) stepped by the RealtimeExecutor, each tick
// paced by the KRC's FRI measurement (TickSource::kExternal).
//
//   dac_lwr_deploy (--marker-key FILE | --marker-accept-unauthenticated)
//                  [--fri-bind ADDR] [--fri-port P] [--krc-address HOST] [--fri-accept-any-sender]
//                  [--marker-bind ADDR] [--marker-port P] [--marker-sender HOST] [--duration S]
//                  [--out DIR] [--config FILE] [--cycle-ms N]
//                  [--startup-timeout S] [--timeout-cycles N] [--realtime MODE] [--priority N]
//                  [--cpu N] [--stop-after-fault S] [--no-plots] [--inject-nan-torque-at S]
//                  [--viewer [PORT]] [--viewer-host ADDR] [--viewer-keep S]
//
// Exposure (secure by default; printed at the start, "exposure: ..." lines, and in the summary):
//   FRI       bound on --fri-bind (default 0.0.0.0, every interface) port --fri-port. It answers
//             ONE KRC: --krc-address's (the first port from it that sends a valid measurement),
//             or without it the first sender whose datagram passes the codec's checks; locked
//             from then on, every other address or port dropped before decoding and counted
//             (summary fri.foreign). --fri-accept-any-sender decodes every sender (never locks).
//   markers   bound on --marker-bind (default 0.0.0.0) port --marker-port. With --marker-key
//             FILE (32 bytes, mode 600: `head -c 32 /dev/urandom > marker.key && chmod 600
//             marker.key`, the same file as dac_marker_sender --key) only authenticated frames
//             (version 2, a crypto_auth tag) move the constraint; forged, altered, truncated,
//             other-key and version 1 datagrams are dropped and counted by reason, and old frames
//             replayed are ignored (frame numbers). --marker-accept-unauthenticated takes version
//             1 (no tag: anyone who reaches the port moves the forbidden region); one of the two
//             is required. --marker-sender HOST also filters the sender's address.
//   viewer    see --viewer below; loopback by default, a token beyond it.
//
// --viewer [PORT] (alone: 7000; 0: a free port): the browser viewer, live, on
// http://127.0.0.1:PORT/ (--viewer-host opens another address, closed by a random token that the
// printed URL carries: requests without it get 403 and are counted): a Visualizer in the real-time
// diagram copies the robot, the field and the tool out of each 30 Hz tick (no allocation, no
// lock), and a ViewerFeed thread outside the loop serves them; the run's replay is written to
// DIR/lwr_deploy.html.
//
// Logging: every tick pushes one row into a LogRing (CsvLogWriter: no allocation, no blocking in
// the tick; a drain thread writes DIR/lwr_deploy.csv). Columns: the experiments' run log (t,
// level_set, clearance, ee_x, ee_y, ee_z, ee_x_des, user_force, engaged, tau_1..tau_7; see
// dac/diagrams/experiments/run_log.h) with, on the robot,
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
// Also writes DIR/lwr_deploy.summary.json (dac/diagrams/experiments/run_summary.h's figures, plus
// the executor's timing statistics, the FRI link and marker stream counters — exact at the end of
// the run, rejected datagrams by reason, foreign ones, the peer FRI was locked to and whether the
// markers were authenticated — and the safety transitions), DIR/lwr_deploy.config.json, the diagram
// (DOT, PNG) and the plots (diagrams/experiments/plots/plot_experiment.py) unless --no-plots.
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
#include <functional>
#include <iterator>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dac/diagrams/experiments/config_io.h"
#include "dac/diagrams/experiments/experiment_configs.h"
#include "dac/diagrams/experiments/output_files.h"
#include "dac/diagrams/experiments/run_log.h"
#include "dac/diagrams/experiments/run_summary.h"
#include "dac/diagrams/lwr_phantom_deploy.h"
#include "dac/hardware/markers/marker_key.h"
#include "dac/hardware/realtime/csv_log_writer.h"
#include "dac/hardware/realtime/realtime_executor.h"
#include "dac/systems/framework/context.h"
#if DAC_LWR_DEPLOY_WITH_VIEWER
#include "dac/diagrams/experiments/viewer_attachment.h"
#include "dac/systems/visualization/visualizer.h"
#endif

namespace {

namespace hw = dac::hardware;
namespace xp = dac::experiments;
using nlohmann::json;

std::atomic<hw::RealtimeExecutor*> g_executor{nullptr};
extern "C" void OnSignal(int) {
  if (auto* e = g_executor.load()) e->Stop();
}

struct DeployExampleConfig {
  dac::diagrams::LwrPhantomDeployConfig scenario = dac::diagrams::LwrPhantomDeployConfig::Default();
};

// The deploy's keys: the sections of lwr_phantom's that a deployment has (each its struct's
// VisitFields), and the safety monitor's cloud age. The controller's mode is updated every FRI
// cycle without witnesses (the builder's wiring), so those two keys are not among its own; the
// levels' rule (f_disengage > f_engage) is the controller's, checked when it is built.
template <class V>
void VisitFields(V& v, DeployExampleConfig& c) {
  using xp::Limits;
  auto& s = c.scenario;
  xp::VisitSection(v, "arm", s.arm);
  xp::VisitSection(v, "phantom", s.phantom);
  xp::VisitSection(v, "markers", s.markers);
  xp::VisitSection(v, "field", s.field);
  xp::VisitSection(v, "compensation", s.compensation);
  auto& o = s.controller;
  v.Section("controller", [&](V& k) {
    k.Number("f_engage", o.engage_level);
    k.Number("f_disengage", o.disengage_level);
    xp::VisitSection(k, "implicit_function", o.implicit_function);
    k.Section("posture", [&](V& t) {
      VisitFields(t, o.posture);
      t.Vector("target", o.posture_target, xp::kAnyLengthOrEmpty);
    });
    xp::VisitSection(k, "hierarchy", o.hierarchy);
  });
  v.Section("safety",
            [&](V& k) { k.Number("max_cloud_age", s.max_cloud_age, Limits::Positive()); });
}

std::vector<std::string> LogColumns() {
  std::vector<std::string> c = xp::RunLogColumns(7);
  for (const char* extra :
       {"safety_mode", "cloud_age", "compensated_age", "marker_time", "fri_fresh", "fri_commanding",
        "fri_quality", "fri_fault", "switch_count", "last_switch_t", "last_switch_f"}) {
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

/// The command line (defaults: the real KRC's FRI port and a 1 ms cycle).
struct DeployOptions {
  int fri_port = 49938;
  int marker_port = 49950;
  int cycle_ms = 1;
  int priority = 80;
  int cpu = -1;
  std::string krc_address;
  std::string marker_sender;
  std::string fri_bind = "0.0.0.0";
  std::string marker_bind = "0.0.0.0";
  std::string marker_key;  ///< --marker-key FILE
  bool marker_accept_unauthenticated = false;
  bool fri_accept_any_sender = false;
  double marker_latency = 0.0;           ///< --marker-latency S (receive-time stamps)
  std::string marker_clock = "receive";  ///< --marker-clock receive|synchronised
  std::string compensation;              ///< --compensation (empty: the config's, auto)
  std::string config_file;
  std::string realtime = "best-effort";
  double duration = 30;
  double startup_timeout = 5;
  double timeout_cycles = 3;
  double stop_after_fault = 0.5;
  double nan_at = -1;  ///< --inject-nan-torque-at; negative: no fault injection
  std::filesystem::path out = "out";
  bool no_plots = false;
  int viewer_port = -1;  ///< --viewer: -1 without, 0 a free port
  std::string viewer_host = "127.0.0.1";
  double viewer_keep = 0;

  double cycle() const { return cycle_ms * 1e-3; }  ///< s
};

/// Parses the command line into `options`. Returns the exit code if the program ends here
/// (--help: 0, a bad argument: 2), nothing if it runs.
std::optional<int> ParseCommandLine(int argc, char** argv, DeployOptions* options) {
  DeployOptions& o = *options;
  CLI::App app{"LWR 4+ hands-on constraint on the phantom, on the robot (FRI) in real time"};
  app.add_option("--fri-port", o.fri_port, "the PC's FRI UDP port (KRC FRI.xml)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--krc-address", o.krc_address, "accept FRI packets only from this address");
  app.add_option("--marker-port", o.marker_port, "UDP port of the marker stream")
      ->check(CLI::Range(1, 65535));
  app.add_option("--marker-sender", o.marker_sender, "accept markers only from this address");
  app.add_option("--fri-bind", o.fri_bind, "address the FRI port binds (default 0.0.0.0)");
  app.add_option("--marker-bind", o.marker_bind, "address the marker port binds (default 0.0.0.0)");
  app.add_flag("--fri-accept-any-sender", o.fri_accept_any_sender,
               "decode FRI datagrams from any sender (never lock to one KRC)");
  auto* key_opt = app.add_option("--marker-key", o.marker_key,
                                 "32-byte key file (mode 600) of the authenticated marker stream");
  auto* unauth_opt =
      app.add_flag("--marker-accept-unauthenticated", o.marker_accept_unauthenticated,
                   "take version 1 marker frames, which carry no authentication");
  key_opt->excludes(unauth_opt);
  app.add_option("--marker-clock", o.marker_clock,
                 "receive: a frame was captured at its arrival less --marker-latency; "
                 "synchronised: at its timestamp, the sender's CLOCK_REALTIME (chrony/PTP on both "
                 "hosts; dac_marker_sender --clock realtime)")
      ->check(CLI::IsMember({"receive", "synchronised"}));
  app.add_option("--marker-latency", o.marker_latency,
                 "s from the tracker's capture to the frame's arrival (with --marker-clock "
                 "receive), compensated by the surface predictor")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--compensation", o.compensation,
                 "latency compensation of the markers: auto (when their latency is known), off, "
                 "constant_acceleration, quasi_periodic")
      ->check(CLI::IsMember({"auto", "off", "constant_acceleration", "quasi_periodic"}));
  app.add_option("--duration", o.duration, "run time in s (FRI cycles x cycle)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--out", o.out, "output folder (created)");
  app.add_option("--config", o.config_file, "scenario config (JSON or YAML)")
      ->check(CLI::ExistingFile);
  app.add_option("--cycle-ms", o.cycle_ms, "FRI cycle in ms (friOpen on the KRC)")
      ->check(CLI::Range(1, 100));
  app.add_option("--startup-timeout", o.startup_timeout, "s to wait for the KRC's first packet")
      ->check(CLI::Range(0.01, 600.0));
  app.add_option("--timeout-cycles", o.timeout_cycles, "missed cycles before an FRI timeout fault")
      ->check(CLI::Range(1.0, 1e6));
  app.add_option("--realtime", o.realtime, "real-time setup: enforce, best-effort or ignore")
      ->check(CLI::IsMember({"enforce", "best-effort", "ignore"}));
  app.add_option("--priority", o.priority, "SCHED_FIFO priority")->check(CLI::Range(1, 99));
  app.add_option("--cpu", o.cpu, "pin the control thread to this CPU (-1: no)");
  app.add_option("--stop-after-fault", o.stop_after_fault, "s of safe state after a latched fault")
      ->check(CLI::Range(0.0, 60.0));
  app.add_flag("--no-plots", o.no_plots, "skip the matplotlib plots");
  app.add_option("--inject-nan-torque-at", o.nan_at, "fault injection: NaN torque from this t (s)");
  app.add_option("--viewer", "serve the live browser viewer on this port (alone: 7000; 0: any)")
      ->expected(0, 1)
      ->check(CLI::Range(0, 65535));
  app.add_option("--viewer-host", o.viewer_host, "address the viewer binds (default 127.0.0.1)");
  app.add_option("--viewer-keep", o.viewer_keep, "with --viewer: keep serving S s after the run")
      ->check(CLI::Range(0.0, 86400.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (o.marker_key.empty() && !o.marker_accept_unauthenticated) {
    std::fprintf(stderr,
                 "dac_lwr_deploy: error: the marker stream moves the forbidden region: give "
                 "--marker-key FILE (authenticated frames; the sender's --key) or, on purpose, "
                 "--marker-accept-unauthenticated\n");
    return 2;
  }
  if (app.count("--viewer") > 0) {
    const auto values = app.get_option("--viewer")->results();
    o.viewer_port = values.empty() || values[0].empty() ? 7000 : std::stoi(values[0]);
  }
  return std::nullopt;
}

/// An address option ("localhost" or a dotted quad) with `port`; a bad one is an
/// std::invalid_argument naming the option (exit status 2).
hw::Endpoint ParseAddress(const std::string& text, const char* option, int port) {
  try {
    return hw::Endpoint::Parse(text == "localhost" ? "127.0.0.1" : text,
                               static_cast<std::uint16_t>(port));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(option) + ": " + e.what());
  }
}

/// The default scenario, then the --config file (if any), then what the command line sets: the
/// FRI and marker endpoints, the FRI cycle and timeouts, the fault-injection input.
DeployExampleConfig LoadConfig(const DeployOptions& options) {
  DeployExampleConfig config;
  if (!options.config_file.empty()) {
    const xp::ConfigTree tree = xp::LoadConfigTree(options.config_file);
    xp::ConfigReader::Read(tree, config,
                           [](xp::ConfigReader& r, DeployExampleConfig& c) { VisitFields(r, c); });
  }
  auto& sc = config.scenario;
  sc.fri.cycle = options.cycle();
  sc.fri.bind = ParseAddress(options.fri_bind, "--fri-bind", options.fri_port);
  if (!options.krc_address.empty()) {
    sc.fri.krc = ParseAddress(options.krc_address, "--krc-address", 0);
  }
  sc.fri.accept_any_sender = options.fri_accept_any_sender;
  sc.fri.startup_timeout = options.startup_timeout;
  sc.fri.timeout_cycles = options.timeout_cycles;
  sc.marker_stream.bind = ParseAddress(options.marker_bind, "--marker-bind", options.marker_port);
  if (!options.marker_sender.empty()) {
    sc.marker_stream.sender = ParseAddress(options.marker_sender, "--marker-sender", 0);
  }
  // The key file is checked here (mode, size): a bad one ends the run before any port is bound.
  if (!options.marker_key.empty())
    sc.marker_stream.key = hw::MarkerKey::FromFile(options.marker_key);
  sc.marker_stream.accept_unauthenticated = options.marker_accept_unauthenticated;
  sc.marker_stream.timestamp = options.marker_clock == "synchronised"
                                   ? hw::MarkerTimestamp::kSynchronisedClock
                                   : hw::MarkerTimestamp::kReceiveTime;
  sc.marker_stream.assumed_latency = options.marker_latency;
  if (!options.compensation.empty()) {
    dac::diagrams::SetCompensationModel(options.compensation, &sc.compensation);
  }
  sc.torque_offset_input = options.nan_at >= 0;
  return config;
}

/// The run's two CSV logs in DIR (DIR must exist), each drained by its own thread so that the
/// tick never blocks on a file.
struct DeployLogs {
  explicit DeployLogs(const std::filesystem::path& out)
      : csv_path(out / (std::string(kName) + ".csv")),
        safety_path(out / (std::string(kName) + ".safety.csv")),
        columns(LogColumns()),
        log(csv_path, columns),
        safety_log(safety_path, {"t", "from", "to", "cause", "joint", "value"},
                   hw::CsvLogWriterConfig{.capacity = 256}) {}

  /// The safety monitor's transition callback: one row of the safety log per transition.
  std::function<void(const hw::SafetyTransition&)> SafetyTransitionRecorder() {
    return [this](const hw::SafetyTransition& t) {
      safety_log.TryPush({t.time, static_cast<double>(t.from), static_cast<double>(t.to),
                          static_cast<double>(t.cause), static_cast<double>(t.joint), t.value});
    };
  }

  /// Flushes and closes both logs; returns their paths.
  std::vector<std::filesystem::path> Close() {
    log.Close();
    safety_log.Close();
    return {csv_path, safety_path};
  }

  static constexpr const char* kName = "lwr_deploy";
  const std::filesystem::path csv_path;
  const std::filesystem::path safety_path;
  const std::vector<std::string> columns;
  hw::CsvLogWriter log;
  hw::CsvLogWriter safety_log;
};

/// Writes the diagram (DOT, PNG) and the effective config (JSON) into DIR; returns the files.
std::vector<std::filesystem::path> WriteDiagramAndConfig(const dac::systems::Diagram& diagram,
                                                         DeployExampleConfig config,
                                                         const std::filesystem::path& out) {
  const std::string name = DeployLogs::kName;
  const xp::DiagramFiles d = xp::WriteDiagram(diagram, out, name);
  const json effective = xp::ConfigWriter::Write(
      config, [](xp::ConfigWriter& w, DeployExampleConfig& c) { VisitFields(w, c); });
  const std::filesystem::path config_path = out / (name + ".config.json");
  xp::WriteJson(effective, config_path.string());
  return {d.dot, d.png, config_path};
}

/// Every tick is paced by the KRC's FRI measurement (TickSource::kExternal) at the FRI cycle,
/// with the real-time setup of --realtime, --priority and --cpu.
hw::RealtimeExecutorConfig ExecutorConfig(const DeployOptions& options) {
  hw::RealtimeExecutorConfig rc;
  rc.tick_source = hw::TickSource::kExternal;
  rc.period = std::chrono::nanoseconds(static_cast<std::int64_t>(options.cycle_ms) * 1'000'000);
  rc.realtime = options.realtime == "enforce"  ? hw::RealtimeConfig::kEnforce
                : options.realtime == "ignore" ? hw::RealtimeConfig::kIgnore
                                               : hw::RealtimeConfig::kBestEffort;
  rc.priority = options.priority;
  rc.cpu = options.cpu;
  return rc;
}

/// Fixes the fault-injection input (if exported) to zero and initializes the executor, which
/// binds the FRI and marker sockets; prints where it listens. Returns the index of the diagram's
/// "torque_offset" input, -1 without one.
int InitializeExecutor(hw::RealtimeExecutor* executor,
                       const dac::diagrams::LwrPhantomDeployDiagram& deploy,
                       const dac::diagrams::LwrPhantomDeployConfig& sc,
                       const DeployOptions& options) {
  const int offset_input =
      sc.torque_offset_input ? deploy.diagram->GetInputPort("torque_offset").get_index() : -1;
  if (offset_input >= 0) {
    executor->get_mutable_context().FixInputVector(offset_input, Eigen::VectorXd::Zero(7));
  }
  executor->Initialize();
  std::printf("dac_lwr_deploy: FRI on %s (cycle %d ms), markers on %s, %g s -> %s\n",
              deploy.fri_robot->GetSession(executor->get_context()).local().ToString().c_str(),
              options.cycle_ms, sc.marker_stream.bind.ToString().c_str(), options.duration,
              options.out.string().c_str());
  std::fflush(stdout);
  return offset_input;
}

/// Who can reach the arm and the forbidden region, and how (issue: secure by default).
struct Exposure {
  std::string fri, markers, viewer;
};

#if DAC_LWR_DEPLOY_WITH_VIEWER
/// The browser viewer (--viewer), attached from outside the deploy diagram: its Visualizer
/// publishes from the tick (30 Hz in whole FRI cycles), its feed thread reads the channel outside
/// it; the replay page DIR/lwr_deploy.html at the end.
class DeployViewer {
 public:
  DeployViewer(const DeployOptions& options, const dac::diagrams::LwrPhantomDeployConfig& sc) {
    if (options.viewer_port < 0) return;
    attachment_.emplace(sc.arm.urdf, xp::ViewerAttachmentOptions{
                                         .port = options.viewer_port,
                                         .host = options.viewer_host,
                                         .keep_s = options.viewer_keep,
                                         .publish_period = dac::visualization::PublishPeriodForTick(
                                             1.0 / 30.0, sc.fri.cycle)});
  }
  /// The hook that adds it to the deploy diagram (empty without --viewer).
  dac::diagrams::DeployExtension Extension() {
    if (!attachment_) return {};
    return [this](dac::systems::DiagramBuilder& b, const dac::multibody::RobotModel& model) {
      attachment_->Attach(b, dac::visualization::VisualizerSources::ExportedBy(b), model);
    };
  }
  /// Where a browser reaches it, for the exposure lines: "off", or the URL without its token.
  std::string Exposure() const {
    if (!attachment_ || attachment_->server() == nullptr) return "off";
    const std::string url = attachment_->server()->url();
    return url.substr(0, url.find('?')) +  // the token only in the "viewer:" line
           (attachment_->server()->requires_token()
                ? " (beyond loopback: every request needs the token of the viewer: URL)"
                : " (loopback only)");
  }
  std::optional<std::filesystem::path> Finish(const std::filesystem::path& out) {
    if (!attachment_) return std::nullopt;
    return attachment_->Finish(out, "lwr_deploy", "LWR 4+ on the phantom (FRI)");
  }

 private:
  std::optional<xp::ViewerAttachment> attachment_;
};
#else
/// A build without the viewer (DAC_WITH_VIEWER=OFF): --viewer is refused.
class DeployViewer {
 public:
  DeployViewer(const DeployOptions& options, const dac::diagrams::LwrPhantomDeployConfig&) {
    if (options.viewer_port >= 0) {
      throw std::invalid_argument(
          "--viewer: this build of dac has no browser viewer (configured with "
          "DAC_WITH_VIEWER=OFF)");
    }
  }
  dac::diagrams::DeployExtension Extension() { return {}; }
  std::string Exposure() const { return "off (built without the viewer)"; }
  std::optional<std::filesystem::path> Finish(const std::filesystem::path&) { return std::nullopt; }
};
#endif

Exposure DescribeExposure(const hw::RealtimeExecutor& executor,
                          const dac::diagrams::LwrPhantomDeployDiagram& deploy,
                          const dac::diagrams::LwrPhantomDeployConfig& sc,
                          const DeployOptions& options, const DeployViewer& viewer) {
  const dac::systems::Context& root = executor.get_context();
  const hw::Endpoint fri = deploy.fri_robot->GetSession(root).local();
  const hw::Endpoint markers = deploy.receiver->GetSocket(root).local();
  const auto everywhere = [](const hw::Endpoint& e) {
    return e.address == 0 ? " (every interface)" : "";
  };
  Exposure x;
  x.fri = "listens on " + fri.ToString() + everywhere(fri) + "; ";
  if (sc.fri.accept_any_sender) {
    x.fri += "decodes ANY sender (--fri-accept-any-sender)";
  } else if (sc.fri.krc) {
    const std::string krc = sc.fri.krc->ToString();  // "a.b.c.d:0"
    x.fri += "answers one KRC: " + krc.substr(0, krc.rfind(':')) +
             " (--krc-address), locked to the port of its first valid measurement";
  } else {
    x.fri += "answers one KRC: the first sender whose datagram decodes, locked from then on";
  }
  x.markers = "listen on " + markers.ToString() + everywhere(markers) + "; ";
  if (sc.marker_stream.key) {
    x.markers += "authenticated (version 2, crypto_auth, key " + options.marker_key + ")";
    if (sc.marker_stream.accept_unauthenticated) x.markers += " and ";
  }
  if (sc.marker_stream.accept_unauthenticated) {
    x.markers += "UNAUTHENTICATED version 1 accepted (--marker-accept-unauthenticated)";
  }
  if (sc.marker_stream.sender) {
    x.markers += "; only from " + sc.marker_stream.sender->ToString();
  }
  x.viewer = viewer.Exposure();
  return x;
}

void PrintExposure(const Exposure& x) {
  std::printf("dac_lwr_deploy: exposure: FRI %s\n", x.fri.c_str());
  std::printf("dac_lwr_deploy: exposure: markers %s\n", x.markers.c_str());
  std::printf("dac_lwr_deploy: exposure: viewer %s\n", x.viewer.c_str());
  std::fflush(stdout);
}

/// The tick's monitor: one log row per tick, the fault watch (stop --stop-after-fault s after a
/// latched fault), the fault injection, and, after BeginShutdown, the wait for the KRC to leave
/// command mode. Allocation-free, except the fault injection's one input fix.
class TickMonitor {
 public:
  TickMonitor(const dac::diagrams::LwrPhantomDeployDiagram& deploy, hw::RealtimeExecutor* executor,
              DeployLogs* logs, int offset_input, const DeployOptions& options)
      : p_level_(deploy.diagram->GetOutputPort("level_set")),
        p_tool_(deploy.diagram->GetOutputPort("tool_position")),
        p_engaged_(deploy.diagram->GetOutputPort("engaged")),
        p_torque_(deploy.diagram->GetOutputPort("torque")),
        p_mode_(deploy.diagram->GetOutputPort("safety_mode")),
        p_age_(deploy.diagram->GetOutputPort("cloud_age")),
        p_switch_(deploy.diagram->GetOutputPort("last_switch")),
        robot_(*deploy.fri_robot),
        receiver_(*deploy.receiver),
        p_compensation_(deploy.predictor != nullptr
                            ? &deploy.diagram->GetOutputPort("compensation_status")
                            : nullptr),
        executor_(executor),
        log_(&logs->log),
        row_(logs->columns.size(), 0.0),
        offset_input_(offset_input),
        nan_at_(options.nan_at),
        stop_after_fault_(options.stop_after_fault) {}

  hw::TickAction OnTick(const hw::TickInfo& info, const dac::systems::Context& root) {
    const auto& m = robot_.GetMeasurement(root);
    const double mode = LogRow(info, root, m);
    if (stopping_) {
      return m.status.krc_state != hw::fri::InterfaceState::kCommand ||
                     m.status.fault != hw::FriRobotFault::kNone
                 ? hw::TickAction::kStop
                 : hw::TickAction::kContinue;
    }
    if (!fault_seen_ && (mode >= 2.0 || m.status.fault != hw::FriRobotFault::kNone)) {
      fault_seen_ = true;
      fault_time_ = info.time;
    }
    if (fault_seen_ && info.time - fault_time_ >= stop_after_fault_) return hw::TickAction::kStop;
    if (offset_input_ >= 0 && !injected_ && info.time >= nan_at_) {
      injected_ = true;  // fault injection only: this fix allocates, once
      executor_->get_mutable_context().FixInputVector(offset_input_,
                                                      Eigen::VectorXd::Constant(7, kNan));
    }
    return hw::TickAction::kContinue;
  }

  /// From the next tick on, the monitor only waits for the KRC to leave command mode.
  void BeginShutdown() { stopping_ = true; }
  /// Whether the safety monitor or FriRobot latched a fault during the run.
  /// The compensated age's mean and maximum over the ticks that had one (s; NaN without).
  std::pair<double, double> CompensatedAge() const {
    if (age_count_ == 0) return {kNan, kNan};
    return {age_sum_ / static_cast<double>(age_count_), age_max_};
  }
  bool fault_seen() const { return fault_seen_; }

 private:
  static constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

  /// Pushes the tick's row (LogColumns' order); returns the safety mode.
  double LogRow(const hw::TickInfo& info, const dac::systems::Context& root,
                const hw::FriRobotMeasurement& m) {
    const auto& ms = receiver_.GetState(root).status;
    const Eigen::VectorXd& x = p_tool_.Eval(root);
    const Eigen::VectorXd& tau = p_torque_.Eval(root);
    const Eigen::VectorXd& sw = p_switch_.Eval(root);
    const double mode = p_mode_.Eval(root)[0];
    const auto& ft = m.packet.data.est_ext_tcp_ft;
    std::size_t k = 0;
    row_[k++] = info.time;
    row_[k++] = p_level_.Eval(root)[0];
    row_[k++] = kNan;  // clearance: no true surface on the robot
    for (int i = 0; i < 3; ++i) row_[k++] = x[i];
    row_[k++] = kNan;  // ee_x_des: no commanded x
    row_[k++] = std::sqrt(double(ft[0]) * ft[0] + double(ft[1]) * ft[1] + double(ft[2]) * ft[2]);
    row_[k++] = p_engaged_.Eval(root)[0] > 0.5 ? 1.0 : 0.0;
    for (int i = 0; i < 7; ++i) row_[k++] = tau[i];
    row_[k++] = mode;
    row_[k++] = p_age_.Eval(root)[0];
    // The age the predictor compensates: now − the newest accepted frame's capture time.
    const double compensated_age =
        p_compensation_ != nullptr
            ? p_compensation_->Eval(root)[dac::constraints::SurfaceMotionPredictor::kAge]
            : kNan;
    row_[k++] = compensated_age;
    if (std::isfinite(compensated_age)) {
      age_max_ = std::max(age_max_, compensated_age);
      age_sum_ += compensated_age;
      ++age_count_;
    }
    row_[k++] = ms.has_frame ? ms.sender_time : kNan;
    row_[k++] = m.status.fresh ? 1.0 : 0.0;
    row_[k++] = m.status.commanding ? 1.0 : 0.0;
    row_[k++] = m.valid ? QualityCode(m.packet.intf.quality) : -1.0;
    row_[k++] = static_cast<double>(m.status.fault);
    for (int i = 0; i < 3; ++i) row_[k++] = sw[i];
    for (int i = 0; i < 7; ++i) row_[k++] = m.q[i];
    log_->TryPush(row_);
    return mode;
  }

  const dac::systems::OutputPort& p_level_;
  const dac::systems::OutputPort& p_tool_;
  const dac::systems::OutputPort& p_engaged_;
  const dac::systems::OutputPort& p_torque_;
  const dac::systems::OutputPort& p_mode_;
  const dac::systems::OutputPort& p_age_;
  const dac::systems::OutputPort& p_switch_;
  const hw::FriRobot& robot_;
  const hw::MarkerReceiver& receiver_;
  const dac::systems::OutputPort* p_compensation_;  // null without compensation
  double age_max_ = 0.0, age_sum_ = 0.0;  // of the compensated age, over the ticks with one
  std::int64_t age_count_ = 0;
  hw::RealtimeExecutor* executor_;
  hw::CsvLogWriter* log_;
  std::vector<double> row_;
  const int offset_input_;
  const double nan_at_;
  const double stop_after_fault_;
  bool fault_seen_ = false;
  bool injected_ = false;
  bool stopping_ = false;
  double fault_time_ = 0;
};

/// SIGINT and SIGTERM stop the executor while this object lives.
class StopOnSignal {
 public:
  explicit StopOnSignal(hw::RealtimeExecutor* executor) {
    g_executor = executor;
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
  }
  ~StopOnSignal() {
    g_executor = nullptr;
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
};

struct RunOutcome {
  hw::ExecutorStatus status = hw::ExecutorStatus::kReachedDuration;
  double wall_time = 0.0;  ///< s, of the run itself (without the return to monitor mode)
};

/// Runs --duration s of FRI cycles, or until a signal or a latched fault stops the executor.
/// The first tick waits for the KRC's first measurement (up to --startup-timeout): it is kept
/// out of the timing statistics. After it, prints the KRC the FRI session locked to.
RunOutcome RunForDuration(hw::RealtimeExecutor* executor, const hw::FriRobot& robot,
                          const DeployOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  hw::ExecutorStatus status = executor->Run(options.cycle());
  executor->ResetStatistics();
  const auto& locked = robot.GetSession(executor->get_context()).locked_peer();
  if (locked) {
    std::printf("dac_lwr_deploy: exposure: FRI locked to the KRC at %s\n",
                locked->ToString().c_str());
  } else {
    std::printf("dac_lwr_deploy: exposure: FRI not locked to a KRC after the first cycle%s\n",
                options.fri_accept_any_sender ? " (--fri-accept-any-sender)" : "");
  }
  std::fflush(stdout);
  if (status == hw::ExecutorStatus::kReachedDuration) {
    status = executor->Run(options.duration - options.cycle());
  }
  const double wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return {status, wall_time};
}

/// Withdraws the request for command mode and runs until the KRC is back in MON (at most
/// 0.5 s), so the robot is never left commanded.
void ReturnKrcToMonitorMode(hw::RealtimeExecutor* executor, const hw::FriRobot& robot,
                            TickMonitor* monitor) {
  monitor->BeginShutdown();
  robot.GetSession(executor->get_context()).client().RequestMonitor();
  executor->Run(0.5);
}

/// Prints the executor's timing, the FRI link's and the marker stream's counters, the log's rows
/// and the safety transitions.
void PrintStatistics(const hw::RealtimeExecutor& executor,
                     const dac::diagrams::LwrPhantomDeployDiagram& deploy, const DeployLogs& logs) {
  const dac::systems::Context& root = executor.get_context();
  const hw::RealtimeStatistics& st = executor.statistics();
  const hw::FriRobotMeasurement& m = deploy.fri_robot->GetMeasurement(root);
  const hw::FriLinkStats ls = deploy.fri_robot->CurrentLinkStats(root);  // with the last answer
  const hw::MarkerStreamStats& mk = deploy.receiver->GetState(root).status.stats;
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
      "duplicates %llu, reordered %llu, rejected %llu, foreign %llu, commands %llu, clamped %llu, "
      "answer rate %.3f, latency %.1f us, jitter %.1f us, fault: %s\n",
      static_cast<unsigned long long>(ls.measurements),
      static_cast<unsigned long long>(ls.missed_cycles), static_cast<unsigned long long>(ls.gaps),
      static_cast<unsigned long long>(ls.superseded),
      static_cast<unsigned long long>(ls.duplicates), static_cast<unsigned long long>(ls.reordered),
      static_cast<unsigned long long>(ls.rejected_total()),
      static_cast<unsigned long long>(ls.foreign),
      static_cast<unsigned long long>(ls.commands_sent),
      static_cast<unsigned long long>(ls.clamped), ls.answer_rate, 1e6 * ls.latency,
      1e6 * ls.jitter, hw::ToString(m.status.fault));
  std::printf(
      "markers: accepted %llu (authenticated %llu, unauthenticated %llu), lost %llu, stale %llu, "
      "rejected %llu (bad tag %llu), foreign %llu\n",
      static_cast<unsigned long long>(mk.accepted),
      static_cast<unsigned long long>(mk.accepted_authenticated),
      static_cast<unsigned long long>(mk.accepted_unauthenticated),
      static_cast<unsigned long long>(mk.frames_lost),
      static_cast<unsigned long long>(mk.stale_frames()),
      static_cast<unsigned long long>(mk.rejected_total()),
      static_cast<unsigned long long>(mk.rejected_of(hw::MarkerDecodeErrorCode::kBadTag)),
      static_cast<unsigned long long>(mk.foreign));
  std::printf("log: %llu rows, %llu dropped\n",
              static_cast<unsigned long long>(logs.log.rows_written()),
              static_cast<unsigned long long>(logs.log.dropped()));
  std::printf("safety transitions (%llu):\n", static_cast<unsigned long long>(safety.log.total));
  for (std::size_t i = 0; i < safety.log.size(); ++i) {
    std::printf("  %s\n", safety.log.at(i).Describe().c_str());
  }
}

/// The mode switches of the run, from the log's switch_count, last_switch_t and last_switch_f
/// columns: one event each time the count grows.
std::vector<xp::ModeSwitchEvent> ModeSwitches(const xp::RunLog& run_log) {
  std::vector<xp::ModeSwitchEvent> switches;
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
  return switches;
}

/// FRI datagrams rejected, by fri::DecodeErrorCode.
json FriRejectedByReason(const hw::FriLinkStats& ls) {
  static constexpr const char* kKeys[] = {"wrong_size", "wrong_datagram_id", "packet_size_mismatch",
                                          "non_finite_float", "invalid_enum_value"};
  static_assert(std::size(kKeys) == sizeof(ls.rejected) / sizeof(ls.rejected[0]));
  json j = json::object();
  for (std::size_t c = 0; c < std::size(kKeys); ++c) j[kKeys[c]] = ls.rejected[c];
  return j;
}

/// Marker datagrams rejected, by hw::MarkerDecodeErrorCode.
json MarkerRejectedByReason(const hw::MarkerStreamStats& mk) {
  static constexpr const char* kKeys[] = {
      "too_short",     "bad_magic", "unsupported_version", "unauthenticated",   "too_many_markers",
      "size_mismatch", "bad_tag",   "non_finite",          "visibility_padding"};
  static_assert(std::size(kKeys) == hw::kNumMarkerDecodeErrorCodes);
  json j = json::object();
  for (std::size_t c = 0; c < std::size(kKeys); ++c) j[kKeys[c]] = mk.rejected[c];
  return j;
}

/// The summary: the experiments' figures from the CSV log (dac/diagrams/experiments/run_summary.h),
/// plus the deployment's own (how the run ended, whether it faulted, the executor's timing, the FRI
/// link and marker stream counters, the safety monitor's transitions, the log's counts).
/// What the latency compensation did: its model, how capture times were known, the frames the
/// predictor took and refused, the age it compensated (mean, max) and its last σ.
json CompensationSummary(const dac::diagrams::LwrPhantomDeployDiagram& deploy,
                         const dac::diagrams::LwrPhantomDeployConfig& sc,
                         const dac::systems::Context& root, std::pair<double, double> age) {
  namespace cst = dac::constraints;
  // On (auto or forced), the predictor runs the filter's model.
  json j{{"model", deploy.predictor != nullptr
                       ? std::string(cst::ToString(sc.compensation.predictor.filter.model))
                       : std::string("off")},
         {"capture_times",
          sc.marker_stream.timestamp == hw::MarkerTimestamp::kSynchronisedClock
              ? "synchronised sender clock"
              : "arrival - " + std::to_string(sc.marker_stream.assumed_latency) + " s"}};
  if (deploy.predictor == nullptr) return j;
  const auto& s = deploy.predictor->GetState(deploy.predictor->GetMyContextFromRoot(root));
  j["frames"] = json{{"accepted", s.frames.accepted},
                     {"invalid", s.frames.invalid},
                     {"out_of_order", s.frames.out_of_order},
                     {"future", s.frames.future},
                     {"restarts", s.frames.restarts}};
  j["age_mean_s"] = age.first;
  j["age_max_s"] = age.second;
  return j;
}

json Summarize(const hw::RealtimeExecutor& executor,
               const dac::diagrams::LwrPhantomDeployDiagram& deploy,
               const dac::diagrams::LwrPhantomDeployConfig& sc, const DeployLogs& logs,
               const RunOutcome& outcome, bool fault_seen, const Exposure& exposure,
               std::pair<double, double> compensated_age) {
  const dac::systems::Context& root = executor.get_context();
  const hw::RealtimeStatistics& st = executor.statistics();
  const hw::FriRobotMeasurement& m = deploy.fri_robot->GetMeasurement(root);
  // Read from the session now: the state's snapshot lacks the last cycle's answer.
  const hw::FriLinkStats ls = deploy.fri_robot->CurrentLinkStats(root);
  const hw::MarkerStreamStats& mk = deploy.receiver->GetState(root).status.stats;
  const hw::SafetyMonitorState& safety = deploy.safety->GetState(root);

  const xp::RunLog run_log = xp::RunLog::ReadCsv(logs.csv_path);
  xp::SummaryOptions so;
  so.threshold = deploy.threshold;
  so.sim_time_s = root.get_time();
  so.wall_time_s = outcome.wall_time;
  json summary = xp::ComputeSummary(run_log, ModeSwitches(run_log), so);
  summary["name"] = "dac_lwr_deploy";
  summary["threshold"] = deploy.threshold;
  summary["f_engage"] = sc.controller.engage_level;
  summary["f_disengage"] = sc.controller.disengage_level;
  summary["end"] = outcome.status == hw::ExecutorStatus::kReachedDuration ? "duration"
                   : outcome.status == hw::ExecutorStatus::kStopRequested ? "signal"
                                                                          : "fault";
  summary["faulted"] = fault_seen || m.status.fault != hw::FriRobotFault::kNone ||
                       safety.status.mode == hw::SafetyMode::kFault;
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
                        {"rejected_by_reason", FriRejectedByReason(ls)},
                        {"foreign", ls.foreign},
                        {"locked_to", ls.locked ? json(ls.peer.ToString()) : json(nullptr)},
                        {"accept_any_sender", sc.fri.accept_any_sender},
                        {"commands_sent", ls.commands_sent},
                        {"send_failures", ls.send_failures},
                        {"clamped", ls.clamped},
                        {"answer_rate", ls.answer_rate},
                        {"fault", hw::ToString(m.status.fault)},
                        {"fault_code", static_cast<int>(m.status.fault)}};
  summary["markers"] =
      json{{"authentication",
            sc.marker_stream.key
                ? (sc.marker_stream.accept_unauthenticated ? "version 2 and 1" : "version 2")
                : "none (version 1)"},
           {"accepted", mk.accepted},
           {"accepted_authenticated", mk.accepted_authenticated},
           {"accepted_unauthenticated", mk.accepted_unauthenticated},
           {"frames_lost", mk.frames_lost},
           {"stale", mk.stale_frames()},
           {"duplicates", mk.duplicates},
           {"out_of_order", mk.out_of_order},
           {"rejected", mk.rejected_total()},
           {"rejected_by_reason", MarkerRejectedByReason(mk)},
           {"foreign", mk.foreign}};
  summary["exposure"] =
      json{{"fri", exposure.fri}, {"markers", exposure.markers}, {"viewer", exposure.viewer}};
  summary["compensation"] = CompensationSummary(deploy, sc, root, compensated_age);
  json transitions = json::array();
  for (std::size_t i = 0; i < safety.log.size(); ++i) {
    transitions.push_back(safety.log.at(i).Describe());
  }
  summary["safety"] = json{{"final_mode", static_cast<int>(safety.status.mode)},
                           {"final_cause", hw::ToString(safety.status.cause)},
                           {"transitions", transitions},
                           {"hold_updates", safety.status.hold_updates},
                           {"fault_updates", safety.status.fault_updates}};
  summary["log"] = json{{"rows", logs.log.rows_written()}, {"dropped", logs.log.dropped()}};
  return summary;
}

/// Writes DIR/lwr_deploy.summary.json; returns its path.
std::filesystem::path WriteSummary(const json& summary, const std::filesystem::path& out) {
  const auto summary_path = out / (std::string(DeployLogs::kName) + ".summary.json");
  xp::WriteJson(summary, summary_path.string());
  return summary_path;
}

/// The paper's plots of the run (diagrams/experiments/plots/plot_experiment.py; the robot has no
/// snapshots, so their file lists none). Returns the plot files.
std::vector<std::filesystem::path> PlotRun(const std::filesystem::path& out,
                                           const std::filesystem::path& csv_path,
                                           const dac::diagrams::LwrPhantomDeployDiagram& deploy,
                                           const dac::diagrams::LwrPhantomDeployConfig& sc) {
  const std::string name = DeployLogs::kName;
  const auto snapshots = out / (name + ".snapshots.json");
  std::ofstream(snapshots) << R"({"name": "lwr_deploy", "kind": "lwr", "snapshots": []})" << '\n';
  const std::string prefix = (out / name).string();
  xp::RunPlotScript(
      "plot_experiment.py",
      {"--csv", csv_path.string(), "--snapshots", snapshots.string(), "--out", prefix, "--kind",
       "lwr", "--title", "LWR 4+ on the phantom (FRI)", "--threshold",
       std::to_string(deploy.threshold), "--f-engage", std::to_string(sc.controller.engage_level),
       "--f-disengage", std::to_string(sc.controller.disengage_level)});
  std::vector<std::filesystem::path> files;
  for (const char* suffix : {"_level_set.png", "_x.png", "_user_force.png"}) {
    files.push_back(prefix + suffix);
  }
  return files;
}

/// Prints the summary (without the executor's histograms, shown above) and the files written.
void PrintSummaryAndFiles(const json& summary, const std::vector<std::filesystem::path>& files) {
  json shown = summary;
  shown.erase("executor");
  std::printf("summary: %s\nfiles:\n", shown.dump(2).c_str());
  for (const auto& f : files) std::printf("  %s\n", f.string().c_str());
}

/// Appends `more` to `files` (the list printed at the end).
void Append(std::vector<std::filesystem::path>* files, std::vector<std::filesystem::path> more) {
  files->insert(files->end(), more.begin(), more.end());
}

/// The deploy command, step by step; returns the exit status (see the top of this file).
int Run(int argc, char** argv) {
  DeployOptions options;
  if (const std::optional<int> exit_code = ParseCommandLine(argc, argv, &options)) {
    return *exit_code;
  }
  DeployExampleConfig config = LoadConfig(options);
  dac::diagrams::LwrPhantomDeployConfig& sc = config.scenario;

  std::filesystem::create_directories(options.out);
  DeployLogs logs(options.out);
  sc.on_safety_transition = logs.SafetyTransitionRecorder();
  DeployViewer viewer(options, sc);
  const dac::diagrams::LwrPhantomDeployDiagram deploy =
      dac::diagrams::BuildLwrPhantomDeploy(sc, nullptr, nullptr, viewer.Extension());
  std::vector<std::filesystem::path> files =
      WriteDiagramAndConfig(*deploy.diagram, config, options.out);

  hw::RealtimeExecutor executor(*deploy.diagram, nullptr, ExecutorConfig(options));
  const int offset_input = InitializeExecutor(&executor, deploy, sc, options);
  const Exposure exposure = DescribeExposure(executor, deploy, sc, options, viewer);
  PrintExposure(exposure);
  TickMonitor monitor(deploy, &executor, &logs, offset_input, options);
  executor.set_monitor([&monitor](const hw::TickInfo& info, const dac::systems::Context& root) {
    return monitor.OnTick(info, root);
  });

  RunOutcome outcome;
  {
    const StopOnSignal stop_on_signal(&executor);
    outcome = RunForDuration(&executor, *deploy.fri_robot, options);
    ReturnKrcToMonitorMode(&executor, *deploy.fri_robot, &monitor);
  }
  Append(&files, logs.Close());
  if (const auto page = viewer.Finish(options.out)) files.push_back(*page);

  PrintStatistics(executor, deploy, logs);
  const json summary = Summarize(executor, deploy, sc, logs, outcome, monitor.fault_seen(),
                                 exposure, monitor.CompensatedAge());
  files.push_back(WriteSummary(summary, options.out));
  if (!options.no_plots) Append(&files, PlotRun(options.out, logs.csv_path, deploy, sc));
  PrintSummaryAndFiles(summary, files);
  return summary["faulted"].get<bool>() ? 3 : 0;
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
