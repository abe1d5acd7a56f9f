// dac_lwr_deploy against real processes on loopback: the emulated KRC (dac_krc_emulator), the
// phantom's marker stream (dac_marker_sender) and the deploy executable, each a process talking
// real UDP. The emulator has no operator, so the scenario lets the phantom surface rise 6 cm
// into the resting tool (dac_marker_sender --rise): the constraint engages and the tool rides on
// the moving surface (1 cm at 0.45 Hz).
//
//   HardwareInTheLoopMatchesSimulation  10 s run; the same diagram with the simulated plant and
//                                       the same marker motion (PhantomMarkerMotion, shifted by
//                                       the measured marker latency) under the Simulator; the
//                                       level-set figures agree within the margins stated there.
//   fault tests (the emulator's and sender's fault-injection flags; the NaN torque through
//   dac_lwr_deploy --inject-nan-torque-at, a test hook):
//     MarkerStreamStopsSafeHold, DroppedKrcPacketsAreCountedAndHandledAsDocumented,
//     KrcFallsToMonitorLatchesAFault, NanTorqueNeverReachesTheRobot
//   secure by default (every run binds 127.0.0.1 and authenticates the markers with a key file):
//     AnIntruderChangesNothingAndEveryInjectedDatagramIsCounted  a second sender on other ports
//       injects valid FRI measurements and marker datagrams (another key, forged, truncated,
//       version 1, an authentic old frame) while a deploy runs against the emulator in lockstep
//       (--answer-wait-ms) on a still phantom; the torques and the level set are bitwise those of
//       the same run without it, and the counts are what it injected. The summary's
//       commands_sent is what the emulator received.
//     BadSecuritySettingsAreRefusedWithExitStatus2
//
// The FRI cycle of these runs is DAC_HIL_CYCLE_MS (default 5 ms; the deploy's own default, and
// the robot's, is 1 ms). This CI host is a 2-core VM without real time: it stalls a process for
// up to 16 ms a few times in 10 s (measured: the executor's longest period 10-16 ms, the
// hypervisor's steal time). At 1 ms such a stall is 16 missed answers, which the KRC's quality
// counter (+1 per answer, −5 per miss) cannot absorb: the run ends in a quality fault that
// says nothing about the code. At 5 ms it is 3. On a real-time host, DAC_HIL_CYCLE_MS=1
// ctest -L hil runs them at the robot's rate.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dac/diagrams/experiments/run_log.h"
#include "dac/diagrams/experiments/run_summary.h"
#include "dac/diagrams/lwr_phantom_deploy.h"
#include "dac/hardware/fri/fri_packet.h"
#include "dac/hardware/markers/marker_key.h"
#include "dac/hardware/markers/marker_packet.h"
#include "dac/hardware/markers/phantom_marker_motion.h"
#include "dac/hardware/net/udp_socket.h"
#include "dac/hardware/realtime/realtime_executor.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/analysis/simulator_config.h"
#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/constraints/marker_template_source.h"
#include "dac/systems/primitives/trajectory_source.h"

extern char** environ;

namespace dac::experiments {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The scenario (diagrams/lwr_phantom.cpp's tool and phantom, run_on_one_machine.sh's motion).
constexpr double kX0 = -0.5640705413095696;
constexpr const char* kQ0 = "0,0.5,0,-1.4,0,1.2,0";
constexpr double kRise = 0.06, kRiseStart = 1.0, kRiseTime = 3.0;

/// The FRI cycle of the runs, ms (DAC_HIL_CYCLE_MS, default 5; see the top of the file).
int HilCycleMs() {
  const char* env = std::getenv("DAC_HIL_CYCLE_MS");
  if (env == nullptr || *env == '\0') return 5;
  const int ms = std::atoi(env);
  if (ms < 1 || ms > 100 || 10 % ms != 0) {
    throw std::invalid_argument(std::string("DAC_HIL_CYCLE_MS=") + env +
                                ": expected 1, 2, 5 or 10 (a divisor of the markers' 10 ms)");
  }
  return ms;
}
const int kCycleMs = HilCycleMs();
const double kCycle = 1e-3 * kCycleMs;

std::string Exe(const std::string& name) { return std::string(DAC_BINARY_DIR) + "/bin/" + name; }

fs::path OutDir(const std::string& test) {
  const fs::path dir = fs::path(DAC_BINARY_DIR) / "test_outputs" / "lwr_deploy" / test;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

pid_t Spawn(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0].c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

/// Waits up to `timeout` s; kills the process after that. The exit code, -1 if killed.
int Wait(pid_t pid, double timeout) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (std::chrono::steady_clock::now() > end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The intruder of a run: called in a thread after the deploy's first cycle (once its FRI session
/// is locked to the emulator: the deploy prints it), with the deploy's ports and the run's key.
using Intruder = std::function<void(int fri_port, int marker_port, const fs::path& key)>;

struct Scenario {
  int fri_port = 0, marker_port = 0;
  double duration = 10;
  std::vector<std::string> emulator_extra, sender_extra, deploy_extra;
  double emulator_delay = 0;   ///< s between the sender's start and the emulator's
  bool still_phantom = false;  ///< the sender's plate neither rises nor moves
  Intruder intruder;
};

/// A fresh 32-byte key, mode 600, in `dir` (as the README's `head -c 32 /dev/urandom`).
fs::path MakeKey(const fs::path& dir) {
  const fs::path key = dir / "marker.key";
  std::ifstream random("/dev/urandom", std::ios::binary);
  char bytes[32];
  random.read(bytes, sizeof bytes);
  std::ofstream(key, std::ios::binary).write(bytes, sizeof bytes);
  fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  return key;
}

struct DeployRun {
  int exit_code = -1;
  RunLog log;
  json summary;
  std::string output;  ///< dac_lwr_deploy's stdout and stderr
  std::string emulator_output;
};

DeployRun RunDeploy(const std::string& test, const Scenario& s) {
  const fs::path out = OutDir(test);
  const fs::path key = MakeKey(out);
  const std::string tail = std::to_string(static_cast<int>(s.duration) + 3);
  std::vector<std::string> deploy = {Exe("dac_lwr_deploy"),
                                     "--fri-bind",
                                     "127.0.0.1",
                                     "--marker-bind",
                                     "127.0.0.1",
                                     "--marker-key",
                                     key.string(),
                                     "--fri-port",
                                     std::to_string(s.fri_port),
                                     "--krc-address",
                                     "127.0.0.1",
                                     "--marker-port",
                                     std::to_string(s.marker_port),
                                     "--duration",
                                     std::to_string(s.duration),
                                     "--cycle-ms",
                                     std::to_string(kCycleMs),
                                     "--out",
                                     out.string(),
                                     "--startup-timeout",
                                     "10",
                                     "--timeout-cycles",  // a VM stall is not a KRC timeout
                                     "200",
                                     "--realtime",
                                     "ignore",
                                     "--no-plots"};
  deploy.insert(deploy.end(), s.deploy_extra.begin(), s.deploy_extra.end());
  std::vector<std::string> sender = {Exe("dac_marker_sender"),
                                     "--key",
                                     key.string(),
                                     "--remote",
                                     "127.0.0.1:" + std::to_string(s.marker_port),
                                     "--bind",
                                     "127.0.0.1:0",
                                     "--rate",
                                     "100",
                                     "--duration",
                                     tail,
                                     "--centre",
                                     std::to_string(kX0) + ",0,0.39"};
  const std::vector<std::string> motion =
      s.still_phantom ? std::vector<std::string>{"--amplitude", "0"}
                      : std::vector<std::string>{"--rise",       std::to_string(kRise),
                                                 "--rise-start", std::to_string(kRiseStart),
                                                 "--rise-time",  std::to_string(kRiseTime)};
  sender.insert(sender.end(), motion.begin(), motion.end());
  sender.insert(sender.end(), s.sender_extra.begin(), s.sender_extra.end());
  // --armature-estimate: the same model as the deploy's controller and the simulated comparison
  // (LwrPhantomConfig's arm). Without the rotor inertia the emulated wrist is ~500x lighter than
  // the controller believes, and it oscillates (and the safety hold's damping destabilises it).
  std::vector<std::string> emulator = {Exe("dac_krc_emulator"),
                                       "--remote",
                                       "127.0.0.1:" + std::to_string(s.fri_port),
                                       "--bind",
                                       "127.0.0.1:0",
                                       "--cycle-ms",
                                       std::to_string(kCycleMs),
                                       "--duration",
                                       tail,
                                       "--q0",
                                       kQ0,
                                       "--armature-estimate"};
  emulator.insert(emulator.end(), s.emulator_extra.begin(), s.emulator_extra.end());

  DeployRun r;
  const pid_t d = Spawn(deploy, out / "lwr_deploy.log");
  EXPECT_GT(d, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // it binds its ports
  const pid_t m = Spawn(sender, out / "marker_sender.log");
  if (s.emulator_delay > 0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(s.emulator_delay));
  }
  const pid_t k = Spawn(emulator, out / "krc_emulator.log");
  EXPECT_GT(m, 0);
  EXPECT_GT(k, 0);
  std::thread intruder;
  if (s.intruder) {
    intruder = std::thread([&] {
      // After the deploy's first cycle: its FRI session is then locked to the emulator (or, with
      // --fri-accept-any-sender, says it is not). Bounded: 20 s.
      for (int i = 0; i < 2000; ++i) {
        const std::string log = Slurp(out / "lwr_deploy.log");
        if (log.find("exposure: FRI locked to") != std::string::npos ||
            log.find("exposure: FRI not locked") != std::string::npos) {
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      s.intruder(s.fri_port, s.marker_port, key);
    });
  }
  r.exit_code = Wait(d, s.duration + 20);
  if (intruder.joinable()) intruder.join();
  if (m > 0) {
    kill(m, SIGTERM);
    Wait(m, 5);
  }
  if (k > 0) {
    kill(k, SIGTERM);
    Wait(k, 5);
  }
  r.output = Slurp(out / "lwr_deploy.log");
  r.emulator_output = Slurp(out / "krc_emulator.log");
  if (fs::exists(out / "lwr_deploy.csv")) r.log = RunLog::ReadCsv(out / "lwr_deploy.csv");
  if (fs::exists(out / "lwr_deploy.summary.json")) {
    r.summary = ReadJson((out / "lwr_deploy.summary.json").string());
  }
  return r;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// The simulated twin: the deploy diagram with the simulated plant (at the emulator's q0) and
/// the sender's marker motion replayed as a trajectory for `duration` s, shifted by `latency` s,
/// every block at the runs' FRI cycle.
diagrams::LwrPhantomDeployDiagram MakeTwin(double duration, double latency) {
  diagrams::LwrPhantomDeployConfig c = diagrams::LwrPhantomDeployConfig::Default();
  c.fri.cycle = kCycle;
  c.arm.initial_positions.resize(7);
  c.arm.initial_positions << 0.0, 0.5, 0.0, -1.4, 0.0, 1.2, 0.0;
  hardware::PhantomMarkerMotion motion;
  const constraints::PhantomDynamics rest_phantom([] {
    constraints::PhantomOptions o;  // what dac_marker_sender --centre builds
    o.centre = Eigen::Vector3d(kX0, 0.0, 0.39);
    return o;
  }());
  motion.rest.resize(3, 2);
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d& uv = c.phantom.marker_offsets[static_cast<std::size_t>(k)];
    motion.rest.col(k) = rest_phantom.RestPoint(uv.x(), uv.y());
  }
  motion.rise = kRise;
  motion.rise_start = kRiseStart;
  motion.rise_time = kRiseTime;
  motion.Validate();
  std::vector<double> times;
  Eigen::MatrixXd values(6, static_cast<Eigen::Index>(duration * 1000) + 2);
  for (Eigen::Index i = 0; i < values.cols(); ++i) {
    const double t = 1e-3 * static_cast<double>(i);
    times.push_back(t);
    // The sender's 100 Hz sample and hold, then the measured latency.
    const double ts = std::floor(std::max(0.0, t - latency) * 100.0) / 100.0;
    values.col(i) = motion.Positions(ts);
  }
  auto markers = std::make_unique<systems::TrajectorySource>(
      times, values, systems::TrajectoryInterpolation::kPiecewiseLinear);
  // The plant: the config's model, as the emulator's (dac_krc_emulator --armature-estimate).
  const diagrams::RobotChoice plant = diagrams::RobotChoice::SimulatedPlant();
  return diagrams::BuildLwrPhantomDeploy(c, &plant, std::move(markers));
}

/// The twin simulated, logged every 1 ms into the run log's columns t, level_set, ee_z, engaged.
RunLog Simulate(double duration, double latency, std::vector<ModeSwitchEvent>* switches) {
  const diagrams::LwrPhantomDeployDiagram d = MakeTwin(duration, latency);
  systems::Simulator sim(*d.diagram, nullptr, systems::NonStiffConfig());
  RunLog log({"t", "level_set", "ee_z", "engaged"});
  const auto& level = d.diagram->GetOutputPort("level_set");
  const auto& tool = d.diagram->GetOutputPort("tool_position");
  const auto& engaged = d.diagram->GetOutputPort("engaged");
  const auto& last = d.diagram->GetOutputPort("last_switch");
  double next = 0, count = 0;
  sim.set_monitor([&](const systems::Context& ctx) {
    if (ctx.get_time() + 1e-9 >= next) {
      log.Append({ctx.get_time(), level.Eval(ctx)[0], tool.Eval(ctx)[2], engaged.Eval(ctx)[0]});
      next += 1e-3;
      const Eigen::VectorXd& s = last.Eval(ctx);
      if (s[0] > count) {
        switches->push_back({s[1], engaged.Eval(ctx)[0] > 0.5, s[2]});
        count = s[0];
      }
    }
    return systems::MonitorResult::kContinue;
  });
  sim.Initialize();
  sim.AdvanceTo(duration);
  return log;
}

/// RMS of a − b over the rows of `a` with t in [t0, t1], b interpolated (both sorted by t).
double RmsDifference(const std::vector<double>& ta, const std::vector<double>& a,
                     const std::vector<double>& tb, const std::vector<double>& b, double t0,
                     double t1) {
  double sum = 0;
  int n = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < ta.size(); ++i) {
    if (ta[i] < t0 || ta[i] > t1) continue;
    while (j + 1 < tb.size() && tb[j + 1] < ta[i]) ++j;
    if (j + 1 >= tb.size()) break;
    const double w = (ta[i] - tb[j]) / (tb[j + 1] - tb[j]);
    const double bi = b[j] + w * (b[j + 1] - b[j]);
    sum += (a[i] - bi) * (a[i] - bi);
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : std::nan("");
}

TEST(LwrDeploy, TheDeployDiagramHasNoContinuousStateSoTheExecutorTakesIt) {
  diagrams::LwrPhantomDeployConfig c = diagrams::LwrPhantomDeployConfig::Default();
  c.fri.bind = hardware::Endpoint::Loopback(0);
  c.marker_stream.bind = hardware::Endpoint::Loopback(0);
  c.marker_stream.accept_unauthenticated = true;  // (no stream here)
  const diagrams::LwrPhantomDeployDiagram d = diagrams::BuildLwrPhantomDeploy(c);
  EXPECT_EQ(d.diagram->num_continuous_states(), 0);
  ASSERT_NE(d.fri_robot, nullptr);
  ASSERT_NE(d.receiver, nullptr);
  hardware::RealtimeExecutorConfig rc;
  rc.tick_source = hardware::TickSource::kExternal;
  rc.realtime = hardware::RealtimeConfig::kIgnore;
  EXPECT_NO_THROW(hardware::RealtimeExecutor(*d.diagram, nullptr, rc));
  EXPECT_FALSE(d.diagram->HasOutputPort("true_field"));  // no true surface on the robot
}

// The controller's field is the template's, moved by the markers' fit (a frame motion): it must
// equal the field of the moved cloud at every time, with its index never rebuilt as they move.
TEST(LwrDeploy, TheFieldFollowsTheMarkersWithoutReindexing) {
  const double duration = kRiseStart + 0.5 * kRiseTime;  // the markers rise from kRiseStart
  const diagrams::LwrPhantomDeployDiagram d = MakeTwin(duration, 0.0);
  systems::Simulator sim(*d.diagram, nullptr, systems::NonStiffConfig());
  const auto& surface = static_cast<const constraints::MarkerTemplateSource&>(
      d.diagram->GetSubsystemByName("surface"));
  const auto& field_port = d.diagram->GetOutputPort("field");
  const constraints::ImplicitFieldOptions options =
      diagrams::LwrPhantomDeployConfig::Default().field;
  Eigen::Matrix3Xd first_cloud;
  std::int64_t builds = -1;
  sim.Initialize();
  for (const double t : {0.5, kRiseStart + 0.25 * kRiseTime, duration}) {
    sim.AdvanceTo(t);
    const systems::Context& root = sim.get_context();
    const auto& field = field_port.Eval<constraints::ImplicitField>(root);
    const auto& cloud = surface.get_cloud_output_port().Eval(surface.GetMyContextFromRoot(root));
    if (first_cloud.size() == 0) first_cloud = cloud.positions();
    const constraints::ImplicitField moved(cloud, options);
    // Probes on, inside and outside the surface: each point, offset along a fixed direction.
    for (Eigen::Index i = 0; i < cloud.positions().cols(); i += 7) {
      for (const double offset : {0.0, 0.3, -0.6}) {
        const Eigen::Vector3d x =
            cloud.positions().col(i) + offset * options.radius * Eigen::Vector3d(0.3, -0.2, 0.93);
        const constraints::FieldSample a = field.Evaluate(x), b = moved.Evaluate(x);
        ASSERT_NEAR(a.f, b.f, 1e-9 * (1.0 + std::abs(b.f))) << "t " << t;
        ASSERT_LT((a.gradient - b.gradient).norm(), 1e-9 * (1.0 + b.gradient.norm())) << "t " << t;
      }
    }
    if (builds < 0) builds = field.num_index_builds();  // the template's build(s), before motion
    EXPECT_EQ(field.num_index_builds(), builds) << "t " << t;
  }
  const auto& last =
      surface.get_cloud_output_port().Eval(surface.GetMyContextFromRoot(sim.get_context()));
  EXPECT_GT((last.positions() - first_cloud).colwise().norm().maxCoeff(), 0.01);  // it moved
}

TEST(LwrDeploy, WithTheSimulatedPlantTheExecutorRefusesIt) {
  diagrams::LwrPhantomDeployConfig c = diagrams::LwrPhantomDeployConfig::Default();
  c.marker_stream.bind = hardware::Endpoint::Loopback(0);
  c.marker_stream.accept_unauthenticated = true;  // (no stream here)
  const diagrams::RobotChoice plant = diagrams::RobotChoice::SimulatedPlant();
  const diagrams::LwrPhantomDeployDiagram d = diagrams::BuildLwrPhantomDeploy(c, &plant);
  EXPECT_EQ(d.fri_robot, nullptr);
  EXPECT_GT(d.diagram->num_continuous_states(), 0);
  hardware::RealtimeExecutorConfig rc;
  rc.realtime = hardware::RealtimeConfig::kIgnore;
  try {
    hardware::RealtimeExecutor executor(*d.diagram, nullptr, rc);
    ADD_FAILURE() << "the executor took a diagram with continuous state";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("robot"), std::string::npos) << e.what();
  }
}

TEST(LwrDeploy, HardwareInTheLoopMatchesSimulation) {
  Scenario s;
  s.fri_port = 49711;
  s.marker_port = 49712;
  s.duration = 10;
  const DeployRun hil = RunDeploy("hil", s);
  ASSERT_EQ(hil.exit_code, 0) << hil.output << hil.emulator_output;
  ASSERT_GT(hil.log.num_rows(), 0.9 * s.duration / kCycle) << hil.output;
  const json& sum = hil.summary;
  EXPECT_EQ(sum["log"]["dropped"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(sum["fri"]["fault_code"].get<int>(), 0) << hil.output;
  ASSERT_GE(sum["engage_times_s"].size(), 1u) << hil.output;

  // The marker latency as the deploy saw it (deploy time − sender time of the newest frame).
  const auto t = hil.log.Column("t"), mt = hil.log.Column("marker_time");
  std::vector<double> lag;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (std::isfinite(mt[i])) lag.push_back(t[i] - mt[i]);
  }
  const double latency = Median(lag);
  ASSERT_TRUE(std::isfinite(latency));

  std::vector<ModeSwitchEvent> sim_switches;
  const RunLog sim = Simulate(s.duration, latency, &sim_switches);
  SummaryOptions so;
  RunLog sim_full(RunLogColumns(7));
  // The simulated figures, from the same summary code (the other columns do not enter them).
  {
    std::vector<double> row(static_cast<std::size_t>(sim_full.num_columns()), 0.0);
    for (int i = 0; i < sim.num_rows(); ++i) {
      row[0] = sim.At(i, 0);
      row[1] = sim.At(i, 1);
      row[2] = std::nan("");
      row[5] = sim.At(i, 2);
      row[8] = sim.At(i, 3);
      sim_full.Append(row);
    }
  }
  const json sim_sum = ComputeSummary(sim_full, sim_switches, so);
  ASSERT_GE(sim_sum["engage_times_s"].size(), 1u);

  const double t_hil = sum["engage_times_s"][0].get<double>();
  const double t_sim = sim_sum["engage_times_s"][0].get<double>();
  const double rms_hil = sum["level_set_rms_engaged"].get<double>();
  const double rms_sim = sim_sum["level_set_rms_engaged"].get<double>();
  const double min_hil = sum["level_set_min_engaged"].get<double>();
  const double min_sim = sim_sum["level_set_min_engaged"].get<double>();
  const double T = sum["threshold"].get<double>();
  const double z_rms = RmsDifference(t, hil.log.Column("ee_z"), sim.Column("t"), sim.Column("ee_z"),
                                     t_hil, s.duration);
  std::printf(
      "HIL vs simulation: latency %.1f ms; engage %.3f s vs %.3f s; level set while engaged: rms "
      "%.4g vs %.4g (T = %.4g), min %.4g vs %.4g; tool z rms difference %.3f mm; switches %zu vs "
      "%zu\n",
      1e3 * latency, t_hil, t_sim, rms_hil, rms_sim, T, min_hil, min_sim, 1e3 * z_rms,
      sum["engage_times_s"].size(), sim_sum["engage_times_s"].size());
  // Margins (what the loopback runs here show, with room for a loaded VM): the engagement within
  // 50 ms; the level-set RMS while engaged within 15 % of the simulation's and its minimum within
  // 35 % (f is steep inside the zero set: f = −1 is about 2 mm in, so these are sub-millimetre
  // differences); the tool's height within 5 mm RMS (it also covers the free phases, where a
  // switch a few ms earlier or later moves the tool apart). Seen: 4.137 vs 4.122 s and 4.142 vs
  // 4.138 s, RMS 0.842 / 0.815 vs 0.800, min −1.82 / −1.75 vs −1.50, z 1.2 / 3.5 mm.
  EXPECT_NEAR(t_hil, t_sim, 0.05);
  EXPECT_NEAR(rms_hil, rms_sim, 0.15 * std::abs(rms_sim));
  EXPECT_NEAR(min_hil, min_sim, 0.35 * std::abs(min_sim));
  EXPECT_LT(z_rms, 5e-3);
  EXPECT_GT(T, 0.0);
  // The same mode history: eq. (17) lags the receding surface enough to cross f_disengage at
  // its lowest points in both.
  EXPECT_EQ(sum["engage_times_s"].size(), sim_sum["engage_times_s"].size());
}

TEST(LwrDeploy, MarkerStreamStopsSafeHold) {
  Scenario s;
  s.fri_port = 49721;
  s.marker_port = 49722;
  s.duration = 6;
  s.sender_extra = {"--drop-after", "4"};
  const DeployRun r = RunDeploy("marker_stop", s);
  ASSERT_EQ(r.exit_code, 0) << r.output;  // a safe hold is not a latched fault
  const auto t = r.log.Column("t"), mode = r.log.Column("safety_mode"),
             age = r.log.Column("cloud_age"), fault = r.log.Column("fri_fault");
  // Before the stream stops the monitor is ok; ≤ 0.1 s (+ the start-up offset) after, on hold.
  int ok_before = 0, hold_after = 0, after = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] > 2.0 && t[i] < 3.5 && mode[i] == 0.0) ++ok_before;
    if (t[i] > 4.8) {
      ++after;
      if (mode[i] == 1.0 && age[i] > 0.1) ++hold_after;
    }
    EXPECT_EQ(fault[i], 0.0);
  }
  EXPECT_GT(ok_before, 1.0 / kCycle);  // of 1.5 s
  EXPECT_GT(after, 0.4 / kCycle);      // of 1.2 s
  EXPECT_EQ(hold_after, after);
  EXPECT_EQ(r.summary["safety"]["final_mode"].get<int>(), 1);
  EXPECT_NE(r.output.find("ok -> safe hold (stale cloud"), std::string::npos) << r.output;
}

TEST(LwrDeploy, DroppedKrcPacketsAreCountedAndHandledAsDocumented) {
  Scenario s;
  s.fri_port = 49731;
  s.marker_port = 49732;
  s.duration = 6;
  s.emulator_extra = {"--drop-rate", "0.02", "--faults-from", "1", "--seed", "7"};
  const DeployRun r = RunDeploy("krc_drops", s);
  // The lost packets are counted (2 % of the cycles from t = 1 s). Whether the run goes on is
  // the KRC's call: its quality counter (+1 per timely answer, −5 per miss) stays above OK at
  // 2 % random loss, but on a loaded machine late answers add misses; a quality below OK is a
  // latched safety fault, and below BAD the KRC itself drops to MON (FriRobot's unrequested-MON
  // fault). Each outcome is documented and passes; anything else fails.
  const int fri_fault = r.summary["fri"]["fault_code"].get<int>();
  const auto gaps = r.summary["fri"]["gaps"].get<std::uint64_t>();
  if (r.exit_code == 0) {
    EXPECT_EQ(fri_fault, 0) << r.output;
    const double expected = 0.02 * (s.duration - 1.0) / kCycle;
    EXPECT_GT(static_cast<double>(gaps), 0.4 * expected) << r.output;
    EXPECT_LT(static_cast<double>(gaps), 3.0 * expected) << r.output;
    EXPECT_GE(r.summary["engage_times_s"].size(), 1u);  // the constraint still engaged
  } else {
    ASSERT_EQ(r.exit_code, 3) << r.output << r.emulator_output;
    EXPECT_NE(r.output.find("-> fault (FRI quality too low"), std::string::npos) << r.output;
    EXPECT_TRUE(fri_fault == 0 ||
                fri_fault == static_cast<int>(hardware::FriRobotFault::kUnrequestedMonitor))
        << r.output;
    EXPECT_GT(gaps, 0u) << r.output;
    std::printf(
        "the KRC's quality fell below OK (a loaded machine): latched fault, as documented\n");
  }
}

TEST(LwrDeploy, KrcFallsToMonitorLatchesAFault) {
  Scenario s;
  s.fri_port = 49741;
  s.marker_port = 49742;
  s.duration = 8;
  s.emulator_extra = {"--force-mon-at", "3"};
  const DeployRun r = RunDeploy("krc_mon", s);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_EQ(r.summary["end"].get<std::string>(), "fault");
  EXPECT_EQ(r.summary["fri"]["fault_code"].get<int>(),
            static_cast<int>(hardware::FriRobotFault::kUnrequestedMonitor));
  EXPECT_EQ(r.summary["safety"]["final_mode"].get<int>(), 2);
  EXPECT_NE(r.output.find("-> fault (FRI"), std::string::npos) << r.output;
  // It stopped about --stop-after-fault (0.5 s) after the drop, well before the duration.
  const auto t = r.log.Column("t");
  EXPECT_LT(t.back(), 6.0);
}

TEST(LwrDeploy, NanTorqueNeverReachesTheRobot) {
  Scenario s;
  s.fri_port = 49751;
  s.marker_port = 49752;
  s.duration = 6;
  s.deploy_extra = {"--inject-nan-torque-at", "3"};
  const DeployRun r = RunDeploy("nan_torque", s);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_EQ(r.summary["safety"]["final_mode"].get<int>(), 2);
  EXPECT_EQ(r.summary["safety"]["final_cause"].get<std::string>(),
            std::string(hardware::ToString(hardware::SafetyCause::kNonFiniteCommand)));
  EXPECT_EQ(r.summary["fri"]["fault_code"].get<int>(), 0);  // FriRobot never saw a NaN
  for (int j = 1; j <= 7; ++j) {
    for (double v : r.log.Column("tau_" + std::to_string(j))) ASSERT_TRUE(std::isfinite(v));
  }
}

// ---- secure by default ----

/// What the intruder sent.
struct Injected {
  int fri = 0;               ///< valid FRI measurements, from its own port
  int marker_wrong_key = 0;  ///< version 2 signed with another key
  int marker_forged = 0;     ///< version 2 with the run's key, one tag bit flipped
  int marker_truncated = 0;  ///< version 2 with the run's key, the tag cut short
  int marker_v1 = 0;         ///< version 1 (no tag)
  int marker_replayed = 0;   ///< authentic (the run's key), but an old frame number
};

/// Sends, for about 2 s at 100 Hz, one valid FRI measurement and one marker datagram of each kind
/// per round, every datagram with positions far from the phantom's (had one been taken, the arm
/// or the constraint would have moved).
Intruder MakeIntruder(Injected* sent) {
  return [sent](int fri_port, int marker_port, const fs::path& key_file) {
    hardware::UdpSocket socket(hardware::Endpoint::Loopback(0));
    const hardware::Endpoint fri =
        hardware::Endpoint::Loopback(static_cast<std::uint16_t>(fri_port));
    const hardware::Endpoint markers =
        hardware::Endpoint::Loopback(static_cast<std::uint16_t>(marker_port));
    const hardware::MarkerKey key = hardware::MarkerKey::FromFile(key_file);
    std::array<std::uint8_t, hardware::MarkerKey::kSize> other_bytes{};
    other_bytes.fill(0x42);
    const hardware::MarkerKey other = hardware::MarkerKey::FromBytes(other_bytes);
    hardware::fri::MeasurementPacket m;
    m.intf.state = hardware::fri::InterfaceState::kCommand;
    m.intf.quality = hardware::fri::Quality::kPerfect;
    m.intf.desired_msr_sample_time = static_cast<float>(kCycle);
    for (auto& q : m.data.msr_jnt_pos) q = 0.9f;
    hardware::MarkerPacket p;
    p.Add(0.1f, 0.2f, 0.1f);
    p.Add(0.2f, 0.2f, 0.1f);
    for (int k = 0; k < 200; ++k) {
      // Ahead of the emulator's count (< 1000 in this run) by less than half the 16-bit range:
      // newer measurements, which a session that took them would answer instead of the KRC's.
      m.header.send_seq_count = static_cast<std::uint16_t>(20000 + 10 * k);
      sent->fri += socket.Send(hardware::fri::Encode(m), fri) ? 1 : 0;
      p.frame = 0xFFFFFFFF00000000ull + static_cast<std::uint64_t>(k);  // far ahead
      sent->marker_wrong_key += socket.Send(hardware::Encode(p, other), markers) ? 1 : 0;
      auto forged = hardware::Encode(p, key);
      forged[forged.size() - 3] ^= 0x04;
      sent->marker_forged += socket.Send(forged, markers) ? 1 : 0;
      auto truncated = hardware::Encode(p, key);
      truncated.resize(truncated.size() - 16);
      sent->marker_truncated += socket.Send(truncated, markers) ? 1 : 0;
      sent->marker_v1 += socket.Send(hardware::Encode(p), markers) ? 1 : 0;
      hardware::MarkerPacket old = p;
      old.frame = static_cast<std::uint64_t>(k);  // below the sender's (the wall clock in µs)
      sent->marker_replayed += socket.Send(hardware::Encode(old, key), markers) ? 1 : 0;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
}

/// The emulator's "stats ..." line: the value of `key=`.
std::uint64_t EmulatorStat(const std::string& output, const std::string& key) {
  const auto at = output.find(" " + key + "=");
  if (at == std::string::npos) return ~0ull;
  return std::stoull(output.substr(at + key.size() + 2));
}

TEST(LwrDeploy, AnIntruderChangesNothingAndEveryInjectedDatagramIsCounted) {
  // A still phantom (no rise, no motion: every frame the same), the emulator in lockstep (an
  // answer is never late, so the run does not depend on this host's timing) and a loose marker
  // age limit (a stalled sender is not a safety hold): two runs are then the same, tick for tick.
  // The posture target is 0.15 rad from the start on joint 1, so the arm is driven (non-zero
  // torques, a moving tool and level set) once the KRC is in command mode.
  const fs::path cfg_dir = OutDir("intruder_config");
  const fs::path config = cfg_dir / "intruder.json";
  std::ofstream(config) << R"({"safety": {"max_cloud_age": 2.0},
    "controller": {"posture": {"kp": 30, "target": [0.15, 0.5, 0, -1.4, 0, 1.2, 0]}}})"
                        << '\n';
  const auto scenario = [&](int fri_port, int marker_port) {
    Scenario s;
    s.fri_port = fri_port;
    s.marker_port = marker_port;
    s.duration = 4;
    s.emulator_delay = 0.5;  // the markers are there at the first tick
    s.emulator_extra = {"--answer-wait-ms", "2000"};
    s.still_phantom = true;
    s.deploy_extra = {"--config", config.string()};
    return s;
  };
  const DeployRun quiet = RunDeploy("intruder_none", scenario(49761, 49762));
  Injected sent;
  Scenario attacked = scenario(49771, 49772);
  attacked.intruder = MakeIntruder(&sent);
  const DeployRun run = RunDeploy("intruder", attacked);
  ASSERT_EQ(quiet.exit_code, 0) << quiet.output;
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ASSERT_EQ(sent.fri, 200);
  ASSERT_EQ(sent.marker_replayed, 200);

  // The exposure, stated at the start.
  EXPECT_NE(run.output.find("exposure: FRI listens on 127.0.0.1:49771; answers one KRC: 127.0.0.1"),
            std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("exposure: markers listen on 127.0.0.1:49772; authenticated"),
            std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("exposure: viewer off"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("exposure: FRI locked to the KRC at 127.0.0.1:"), std::string::npos);

  // Every injected datagram counted, by reason.
  const json& fri = run.summary["fri"];
  const json& mk = run.summary["markers"];
  EXPECT_EQ(fri["foreign"].get<int>(), sent.fri);
  EXPECT_EQ(fri["rejected"].get<int>(), 0);
  EXPECT_EQ(quiet.summary["fri"]["foreign"].get<int>(), 0);
  EXPECT_EQ(mk["authentication"].get<std::string>(), "version 2");
  EXPECT_EQ(mk["rejected_by_reason"]["bad_tag"].get<int>(),
            sent.marker_wrong_key + sent.marker_forged);
  EXPECT_EQ(mk["rejected_by_reason"]["size_mismatch"].get<int>(), sent.marker_truncated);
  EXPECT_EQ(mk["rejected_by_reason"]["unauthenticated"].get<int>(), sent.marker_v1);
  EXPECT_EQ(mk["rejected"].get<int>(),
            sent.marker_wrong_key + sent.marker_forged + sent.marker_truncated + sent.marker_v1);
  EXPECT_EQ(mk["out_of_order"].get<int>(), sent.marker_replayed);
  EXPECT_EQ(mk["accepted_unauthenticated"].get<int>(), 0);
  EXPECT_GT(mk["accepted_authenticated"].get<int>(), 300);
  EXPECT_EQ(quiet.summary["markers"]["rejected"].get<int>(), 0);

  // The KRC received exactly the commands the summary counts (it was one short).
  for (const DeployRun* r : {&quiet, &run}) {
    const std::uint64_t received = EmulatorStat(r->emulator_output, "timely") +
                                   EmulatorStat(r->emulator_output, "late") +
                                   EmulatorStat(r->emulator_output, "duplicate_cmds") +
                                   EmulatorStat(r->emulator_output, "rejected_cmds");
    EXPECT_EQ(r->summary["fri"]["commands_sent"].get<std::uint64_t>(), received)
        << r->emulator_output;
  }

  // The arm's torques and the constraint: bitwise those of the run without the intruder.
  const auto t0 = quiet.log.Column("t"), t1 = run.log.Column("t");
  std::vector<std::string> columns = {"level_set", "engaged", "safety_mode",
                                      "ee_x",      "ee_y",    "ee_z"};
  for (int j = 1; j <= 7; ++j) {
    columns.push_back("tau_" + std::to_string(j));
    columns.push_back("q_" + std::to_string(j));
  }
  std::size_t rows = 0;
  for (std::size_t i = 0; i < std::min(t0.size(), t1.size()) && t0[i] <= attacked.duration; ++i) {
    ASSERT_EQ(t0[i], t1[i]) << "row " << i;
    ++rows;
  }
  ASSERT_GT(rows, static_cast<std::size_t>(0.9 * attacked.duration / kCycle));
  for (const auto& c : columns) {
    const auto a = quiet.log.Column(c), b = run.log.Column(c);
    for (std::size_t i = 0; i < rows; ++i) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(a[i]), std::bit_cast<std::uint64_t>(b[i]))
          << c << " at t = " << t0[i] << ": " << a[i] << " vs " << b[i];
    }
  }
  // The arm was driven during the compared rows: torques, and the tool moved (the level set, far
  // from the phantom, stays at the field's outside value).
  double largest = 0;
  for (int j = 1; j <= 7; ++j) {
    for (double v : run.log.Column("tau_" + std::to_string(j)))
      largest = std::max(largest, std::abs(v));
  }
  EXPECT_GT(largest, 0.1);
  const auto ee_y = run.log.Column("ee_y");
  EXPECT_GT(std::abs(ee_y[rows - 1] - ee_y.front()), 1e-3);
}

TEST(LwrDeploy, CompensatesTheMarkerLatencyItMeasuresFromASynchronisedSender) {
  // One machine, one CLOCK_REALTIME: the sender stamps each frame's capture time and sends it
  // 50 ms later (a tracker's lag); the deploy turns the stamps into capture times and its
  // predictor compensates that age (auto: on, since the latency is known frame by frame).
  Scenario s;
  s.fri_port = 49741;
  s.marker_port = 49742;
  s.duration = 6;
  s.sender_extra = {"--clock", "realtime", "--delay", "0.05"};
  s.deploy_extra = {"--marker-clock", "synchronised"};
  const DeployRun run = RunDeploy("compensated", s);
  ASSERT_EQ(run.exit_code, 0) << run.output << run.emulator_output;
  const json& c = run.summary["compensation"];
  EXPECT_EQ(c["model"].get<std::string>(), "constant_acceleration") << c.dump();
  EXPECT_EQ(c["capture_times"].get<std::string>(), "synchronised sender clock");
  // 100 frames/s for ~5 s: every frame through the filter, none refused.
  EXPECT_GT(c["frames"]["accepted"].get<double>(), 400) << c.dump();
  EXPECT_EQ(c["frames"]["invalid"].get<double>(), 0);
  EXPECT_EQ(c["frames"]["future"].get<double>(), 0);
  // The compensated age: the 50 ms delay, the up to 10 ms between frames, the loopback's and the
  // cycle's few ms.
  EXPECT_GT(c["age_mean_s"].get<double>(), 0.05) << c.dump();
  EXPECT_LT(c["age_mean_s"].get<double>(), 0.075) << c.dump();
  EXPECT_LT(c["age_max_s"].get<double>(), 0.2) << c.dump();
  const auto age = run.log.Column("compensated_age");
  ASSERT_FALSE(age.empty());
  EXPECT_TRUE(std::isfinite(age.back()));
  ASSERT_GE(run.summary["engage_times_s"].size(), 1u) << run.output;  // the rising plate engages
  EXPECT_FALSE(run.summary["faulted"].get<bool>()) << run.output;
}

TEST(LwrDeploy, BadSecuritySettingsAreRefusedWithExitStatus2) {
  const fs::path out = OutDir("bad_security");
  const fs::path readable = out / "readable.key";
  std::ofstream(readable, std::ios::binary) << std::string(32, 'k');
  fs::permissions(readable, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read,
                  fs::perm_options::replace);
  const fs::path short_key = out / "short.key";
  std::ofstream(short_key, std::ios::binary) << std::string(20, 'k');
  fs::permissions(short_key, fs::perms::owner_read | fs::perms::owner_write,
                  fs::perm_options::replace);
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{}, "--marker-key FILE"},
      {{"--marker-key", readable.string()}, "chmod 600"},
      {{"--marker-key", short_key.string()}, "20 bytes, a key is exactly 32"},
      {{"--marker-key", (out / "absent.key").string()}, "absent.key"},
      {{"--marker-accept-unauthenticated", "--fri-bind", "300.1.2.3"}, "--fri-bind"},
      {{"--marker-accept-unauthenticated", "--marker-bind", "eth0"}, "--marker-bind"},
      {{"--marker-accept-unauthenticated", "--krc-address", "1.2.3"}, "--krc-address"},
      {{"--marker-accept-unauthenticated", "--marker-latency", "-0.1"}, "--marker-latency"},
      {{"--marker-accept-unauthenticated", "--marker-latency", "5"}, "--marker-latency"},
      {{"--marker-accept-unauthenticated", "--marker-clock", "gps"}, "--marker-clock"},
      {{"--marker-accept-unauthenticated", "--compensation", "kalman"}, "--compensation"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {Exe("dac_lwr_deploy"), "--out",      (out / "run").string(),
                                     "--no-plots",          "--duration", "0.1"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const pid_t pid = Spawn(args, out / "deploy.log");
    ASSERT_GT(pid, 0);
    EXPECT_EQ(Wait(pid, 30), 2) << c.says;
    EXPECT_NE(Slurp(out / "deploy.log").find(c.says), std::string::npos)
        << c.says << ": " << Slurp(out / "deploy.log");
  }
}

}  // namespace
}  // namespace dac::experiments
