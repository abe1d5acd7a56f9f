// FriRobot on real loopback UDP: the diagram [FriRobot → joint PD → FriRobot.torque] run by the
// Simulator against a KrcEmulator in a thread (and once against the dac_krc_emulator process).
//
// The session's lifecycle (a resource of the context): opened by the drivers' Initialize, never
// by a getter; a clone opens its own or fails naming the block and the port; closing or
// destroying the context frees the port; a port in use fails Initialize before any cycle.
//
// Reference for the trajectory comparison: MultibodyPlant is not on main yet, so the simulated
// side is the same sampled PD controller (1 kHz, torque held per cycle, Γ = PD + g(q_k)) applied
// to RobotModel::ForwardDynamics integrated with RK4 (10 substeps per cycle) in this test. When
// MultibodyPlant lands, that reference becomes the same diagram with the plant.
//
// Timing: the VM is a loaded 2-core machine. The tests never assert speed; links are made
// tolerant (TolerantLink, long PC timeouts) wherever a host stall must not count as a fault, and
// fault tests assert only what the injected fault guarantees.
#include "dac/hardware/fri/fri_robot.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <system_error>

#include "dac/hardware/realtime/realtime_executor.h"
#include "loopback_harness.h"

extern char** environ;

namespace dac::hardware {
namespace {

using fri::InterfaceState;
using ::testing::HasSubstr;
using testing::LoadLwr;
using testing::RunLoopback;
using testing::TolerantLink;
using testing::Vec7;

#if defined(__SANITIZE_ADDRESS__)
constexpr double kCycle = 0.004;  // ASan slows the dynamics ~5×: keep the cycle feasible
#else
constexpr double kCycle = 0.001;  // the paper's 1 kHz
#endif

const Eigen::VectorXd kQ0 = Vec7({0.0, 0.5, 0.0, -1.0, 0.0, 0.6, 0.0});
const Eigen::VectorXd kQDes = Vec7({0.3, 0.3, 0.3, -0.7, -0.3, 0.9, 0.3});

KrcEmulatorConfig EmulatorConfig(double duration) {
  KrcEmulatorConfig c;
  c.bind = Endpoint::Loopback(0);
  c.cycle = kCycle;
  c.duration = duration;
  c.initial_positions = kQ0;
  c.link = TolerantLink();
  return c;
}

class FriRobotTest : public ::testing::Test {
 protected:
  multibody::RobotModel model_ = LoadLwr();
  testing::PdLaw law_ = testing::MakeLaw(model_, kQ0, kQDes, 1.5);
};

TEST_F(FriRobotTest, ConstructorRejectsBadConfigNamingTheField) {
  FriRobotConfig c;
  c.cycle = 0.5;
  EXPECT_THAT([&] { FriRobot r(model_, c); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("cycle")));
  c = FriRobotConfig{};
  c.velocity_filter = 0;
  EXPECT_THAT([&] { FriRobot r(model_, c); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                                  ::testing::HasSubstr("velocity_filter")));
  c = FriRobotConfig{};
  c.torque_limit = Eigen::VectorXd::Ones(6);
  EXPECT_THAT([&] { FriRobot r(model_, c); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                                  ::testing::HasSubstr("torque_limit")));
  auto planar = multibody::RobotModel::FromUrdfFile(std::string(DAC_SOURCE_DIR) +
                                                    "/systems/multibody/models/planar3.urdf");
  EXPECT_THAT([&] { FriRobot r(planar, FriRobotConfig{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("7")));
}

TEST_F(FriRobotTest, HasThePlantsPortsAndNoFeedthrough) {
  FriRobot robot(model_, testing::LoopbackRobotConfig(kCycle));
  const char* names[] = {"state", "q", "v", "tool_position", "robot_state", "dynamics"};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(robot.get_output_port(i).get_name(), names[i]);
  EXPECT_EQ(robot.get_input_port(0).get_name(), "torque");
  EXPECT_EQ(robot.get_input_port(1).get_name(), "tool_force");
  EXPECT_EQ(robot.get_link_stats_output_port().get_name(), "link_stats");
  EXPECT_EQ(robot.num_continuous_states(), 0);
  for (int i = 0; i < robot.num_input_ports(); ++i) {
    for (int o = 0; o < robot.num_output_ports(); ++o)
      EXPECT_FALSE(robot.HasDirectFeedthrough(i, o));
  }
  // One FRI cycle: "receive" (unrestricted update) and "send" (publish), both periodic at the
  // cycle; no initialization event (the session is a resource the driver opens).
  ASSERT_EQ(robot.events().size(), 2u);
  for (const auto& e : robot.events()) {
    EXPECT_EQ(e.trigger, systems::EventTrigger::kPeriodic);
    EXPECT_EQ(e.period, kCycle);
    EXPECT_EQ(e.offset, 0.0);
  }
  EXPECT_EQ(robot.events()[0].action(), systems::EventAction::kUnrestrictedUpdate);
  EXPECT_EQ(robot.events()[1].action(), systems::EventAction::kPublish);
  ASSERT_EQ(robot.num_resources(), 1);
  EXPECT_EQ(robot.resource_name(0), "fri_session");
}

// ---- the session's lifecycle ----

/// [FriRobot "robot"] alone, its inputs fixed: the session is the diagram's only resource.
struct Alone {
  std::unique_ptr<systems::Diagram> diagram;
  const FriRobot* robot = nullptr;
};

Alone BuildAlone(const multibody::RobotModel& model, const FriRobotConfig& cfg) {
  systems::DiagramBuilder b;
  auto* robot = b.AddNamedSystem<FriRobot>("robot", model, cfg);
  b.FixInput(robot->get_torque_input_port(), Eigen::VectorXd(Eigen::VectorXd::Zero(7)));
  b.FixInput(robot->get_tool_force_input_port(), Eigen::VectorXd(Eigen::Vector3d::Zero()));
  Alone a;
  a.robot = robot;
  a.diagram = b.Build("alone");
  return a;
}

/// A loopback port that was free a moment ago (bound to port 0, then released).
std::uint16_t FreeLoopbackPort() { return UdpSocket(Endpoint::Loopback(0)).local().port; }

bool CanBind(std::uint16_t port) {
  try {
    UdpSocket probe(Endpoint::Loopback(port));
    return true;
  } catch (const std::system_error&) {
    return false;
  }
}

/// The message of `e` and of every exception nested in it.
std::string AllMessages(const std::exception& e) {
  std::string out = e.what();
  try {
    std::rethrow_if_nested(e);
  } catch (const std::exception& inner) {
    out += " <- " + AllMessages(inner);
  } catch (...) {
  }
  return out;
}

/// `open` must throw systems::ResourceError naming the block, the resource and the address with
/// its port, with the bind's std::system_error (EADDRINUSE) nested.
template <class Open>
void ExpectPortInUse(Open open, std::uint16_t port) {
  try {
    open();
    ADD_FAILURE() << "opened a session on port " << port << ", which is in use";
  } catch (const systems::ResourceError& e) {
    std::printf("[ port in use ] %s\n", e.what());
    EXPECT_THAT(e.what(), HasSubstr("FriRobot 'robot'"));
    EXPECT_THAT(e.what(), HasSubstr("fri_session"));
    EXPECT_THAT(e.what(), HasSubstr("127.0.0.1:" + std::to_string(port)));
    try {
      std::rethrow_if_nested(e);
      ADD_FAILURE() << "no nested cause in: " << e.what();
    } catch (const std::system_error& cause) {
      EXPECT_EQ(cause.code().value(), EADDRINUSE) << cause.what();
    }
  }
}

void ExpectNotOpen(const FriRobot& robot, const systems::Context& root) {
  EXPECT_THAT([&] { robot.GetSession(root); },
              ::testing::ThrowsMessage<std::logic_error>(::testing::AllOf(
                  HasSubstr("FriRobot 'robot'"), HasSubstr("fri_session"), HasSubstr("not open"))));
}

TEST_F(FriRobotTest, GetSessionBeforeAnyDriverOpenedItThrowsNamingTheBlock) {
  const Alone a = BuildAlone(model_, testing::LoopbackRobotConfig(kCycle));
  const auto context = a.diagram->CreateDefaultContext();
  ExpectNotOpen(*a.robot, *context);
  ExpectNotOpen(*a.robot, *context);  // the getter did not open it either
  systems::Simulator sim(*a.diagram);
  ExpectNotOpen(*a.robot, sim.get_context());  // made, not initialized
}

TEST_F(FriRobotTest, SimulatorInitializeOpensTheSessionAndACloneOpensItsOwn) {
  const Alone a = BuildAlone(model_, testing::LoopbackRobotConfig(kCycle));
  systems::Simulator sim(*a.diagram);
  sim.Initialize();
  const FriPcSession& session = a.robot->GetSession(sim.get_context());
  const std::uint16_t port = session.local().port;
  EXPECT_NE(port, 0);
  EXPECT_EQ(&a.robot->GetSession(sim.get_context()), &session);  // the same session each time

  const auto clone = sim.get_context().Clone();
  ExpectNotOpen(*a.robot, *clone);  // a clone starts closed
  a.diagram->OpenResources(clone.get());
  const FriPcSession& own = a.robot->GetSession(*clone);
  EXPECT_NE(&own, &session);
  EXPECT_NE(own.local().port, 0);
  EXPECT_NE(own.local().port, port);                                     // a socket of its own
  EXPECT_EQ(a.robot->GetSession(sim.get_context()).local().port, port);  // the original's kept
  a.diagram->CloseResources(clone.get());
  ExpectNotOpen(*a.robot, *clone);
  EXPECT_EQ(a.robot->GetSession(sim.get_context()).local().port, port);
}

TEST_F(FriRobotTest, RealtimeExecutorInitializeOpensTheSession) {
  const Alone a = BuildAlone(model_, testing::LoopbackRobotConfig(kCycle));
  RealtimeExecutorConfig config;
  config.tick_source = TickSource::kExternal;
  config.period = std::chrono::nanoseconds(static_cast<std::int64_t>(kCycle * 1e9));
  config.realtime = RealtimeConfig::kIgnore;
  RealtimeExecutor executor(*a.diagram, nullptr, config);
  ExpectNotOpen(*a.robot, executor.get_context());
  executor.Initialize();
  EXPECT_NE(a.robot->GetSession(executor.get_context()).local().port, 0);
}

TEST_F(FriRobotTest, AFixedPortTheOriginalHoldsMakesOpeningACloneFailNamingTheBlockAndThePort) {
  auto cfg = testing::LoopbackRobotConfig(kCycle);
  cfg.bind = Endpoint::Loopback(FreeLoopbackPort());
  const Alone a = BuildAlone(model_, cfg);
  systems::Simulator sim(*a.diagram);
  sim.Initialize();
  ASSERT_EQ(a.robot->GetSession(sim.get_context()).local().port, cfg.bind.port);
  const auto clone = sim.get_context().Clone();
  ExpectPortInUse([&] { a.diagram->OpenResources(clone.get()); }, cfg.bind.port);
  ExpectNotOpen(*a.robot, *clone);  // the failed open left nothing behind
  EXPECT_EQ(a.robot->GetSession(sim.get_context()).local().port, cfg.bind.port);
}

TEST_F(FriRobotTest, ClosingOrDestroyingTheContextFreesTheFixedPort) {
  auto cfg = testing::LoopbackRobotConfig(kCycle);
  cfg.bind = Endpoint::Loopback(FreeLoopbackPort());
  const Alone a = BuildAlone(model_, cfg);
  auto sim = std::make_unique<systems::Simulator>(*a.diagram);
  sim->Initialize();
  EXPECT_FALSE(CanBind(cfg.bind.port));  // the session holds it
  a.diagram->CloseResources(&sim->get_mutable_context());
  ExpectNotOpen(*a.robot, sim->get_context());
  EXPECT_TRUE(CanBind(cfg.bind.port));  // free right after closing
  // The cycle does not reopen it behind the caller's back: it fails, naming the block.
  try {
    sim->AdvanceTo(kCycle);
    ADD_FAILURE() << "a cycle ran on a closed session";
  } catch (const std::exception& e) {
    EXPECT_THAT(AllMessages(e), HasSubstr("FriRobot 'robot'"));
    EXPECT_THAT(AllMessages(e), HasSubstr("not open"));
  }
  EXPECT_TRUE(CanBind(cfg.bind.port));
  a.diagram->OpenResources(&sim->get_mutable_context());  // and it opens again
  EXPECT_EQ(a.robot->GetSession(sim->get_context()).local().port, cfg.bind.port);
  EXPECT_FALSE(CanBind(cfg.bind.port));
  sim.reset();  // destroys the simulator's context
  EXPECT_TRUE(CanBind(cfg.bind.port));
}

TEST_F(FriRobotTest, APortInUseFailsTheDriversInitializeNamingTheBlockAndThePortBeforeAnyCycle) {
  const UdpSocket holder(Endpoint::Loopback(0));  // someone else has the port
  auto cfg = testing::LoopbackRobotConfig(kCycle);
  cfg.bind = holder.local();
  const Alone a = BuildAlone(model_, cfg);
  {
    SCOPED_TRACE("Simulator");
    systems::Simulator sim(*a.diagram);
    int monitored = 0;
    sim.set_monitor([&](const systems::Context&) {
      ++monitored;
      return systems::MonitorResult::kContinue;
    });
    ExpectPortInUse([&] { sim.Initialize(); }, cfg.bind.port);
    EXPECT_EQ(monitored, 0);
    EXPECT_FALSE(sim.is_initialized());
    const FriRobotMeasurement& m = a.robot->GetMeasurement(sim.get_context());
    EXPECT_FALSE(m.valid);
    EXPECT_EQ(m.stats.missed_cycles, 0u);  // no cycle ran
    ExpectNotOpen(*a.robot, sim.get_context());
  }
  {
    SCOPED_TRACE("RealtimeExecutor");
    RealtimeExecutorConfig config;
    config.tick_source = TickSource::kExternal;
    config.period = std::chrono::nanoseconds(static_cast<std::int64_t>(kCycle * 1e9));
    config.realtime = RealtimeConfig::kIgnore;
    RealtimeExecutor executor(*a.diagram, nullptr, config);
    int monitored = 0;
    executor.set_monitor([&](const TickInfo&, const systems::Context&) {
      ++monitored;
      return TickAction::kContinue;
    });
    ExpectPortInUse([&] { executor.Initialize(); }, cfg.bind.port);
    ExpectPortInUse([&] { executor.Run(10 * kCycle); }, cfg.bind.port);  // Run initializes
    EXPECT_EQ(monitored, 0);
    EXPECT_EQ(executor.statistics().ticks, 0);
    EXPECT_FALSE(executor.is_initialized());
    EXPECT_EQ(a.robot->GetMeasurement(executor.get_context()).stats.missed_cycles, 0u);
  }
}

// The loopback diagram follows the reference trajectory of the same sampled controller.
TEST_F(FriRobotTest, LoopbackFollowsTheSimulatedTrajectory) {
  const double motion = 1.0;  // s of CMD
  auto res =
      RunLoopback(model_, testing::LoopbackRobotConfig(kCycle), EmulatorConfig(motion + 0.4), law_);
  // The first cycle the emulator's physics applied a PC command starts the comparison.
  std::size_t s0 = 0;
  while (s0 < res.trajectory.size() && !res.trajectory[s0].commanded) ++s0;
  ASSERT_LT(s0, res.trajectory.size()) << "the emulator never applied a command";
  std::size_t s1 = s0;
  while (s1 < res.trajectory.size() && res.trajectory[s1].state == InterfaceState::kCommand) ++s1;
  const int steps = static_cast<int>(s1 - s0) - 1;
  ASSERT_GT(steps, static_cast<int>(0.5 / kCycle)) << "CMD lasted only " << steps << " cycles";
  Eigen::VectorXd q_start(7);
  for (int i = 0; i < 7; ++i) q_start[i] = res.trajectory[s0].q[static_cast<std::size_t>(i)];
  EXPECT_LT((q_start - kQ0).cwiseAbs().maxCoeff(), 1e-12) << "MON must hold the robot still";
  const auto ref = testing::ReferenceTrajectory(model_, law_, q_start, kCycle, steps, 10);
  double max_err = 0;
  for (int k = 0; k <= steps; ++k) {
    const auto& s = res.trajectory[s0 + static_cast<std::size_t>(k)];
    for (int i = 0; i < 7; ++i) {
      max_err = std::max(max_err, std::abs(s.q[static_cast<std::size_t>(i)] -
                                           ref[static_cast<std::size_t>(k)][i]));
    }
  }
  // The motion itself is large compared with the tolerance.
  double travelled = 0;
  for (int i = 0; i < 7; ++i) {
    travelled = std::max(travelled, std::abs(ref.back()[i] - q_start[i]));
  }
  // Also: the PC saw the emulator's q (float32 on the wire) at the same KRC times.
  double wire_err = 0;
  for (const auto& p : res.pc) {
    const auto k = static_cast<std::size_t>(std::llround(p.krc_time / kCycle));
    if (k >= res.trajectory.size()) continue;
    for (int i = 0; i < 7; ++i) {
      wire_err =
          std::max(wire_err, std::abs(p.q[i] - res.trajectory[k].q[static_cast<std::size_t>(i)]));
    }
  }
  const double kTolerance = 5e-3;  // rad; see the report line below for the measured value
  std::printf(
      "[ loopback ] cycle %.0f ms, %d CMD cycles compared, max |q - q_ref| = %.3g rad "
      "(tolerance %.0e), travel %.3f rad, extrapolated (missed) cycles %llu, overruns %llu, "
      "wire error %.2g rad, KRC answer rate %.3f\n",
      kCycle * 1e3, steps, max_err, kTolerance, travelled,
      static_cast<unsigned long long>(res.krc.extrapolated_cycles),
      static_cast<unsigned long long>(res.krc.overruns), wire_err,
      res.krc.interface_stats.answer_rate);
  RecordProperty("max_joint_error_urad", static_cast<int>(1e6 * max_err));
  EXPECT_GT(travelled, 0.2);
  EXPECT_LT(max_err, kTolerance);
  EXPECT_LT(wire_err, 1e-6);
  EXPECT_EQ(res.krc.cmd_entries, 1u);
  EXPECT_EQ(res.last.status.fault, FriRobotFault::kNone);
  EXPECT_EQ(res.krc.mirror_violations, 0u);
}

TEST_F(FriRobotTest, OutputsMatchTheModelAndTheKrcAndGravityIsLeftToTheKrc) {
  auto res = RunLoopback(model_, testing::LoopbackRobotConfig(kCycle), EmulatorConfig(0.3), law_);
  const FriRobotMeasurement& m = res.last;
  ASSERT_TRUE(m.valid);
  auto ws = model_.MakeWorkspace();
  multibody::RobotDynamics dyn(7);
  model_.ComputeDynamics(ws, m.q, m.v, dyn);
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(m.packet.data.gravity[static_cast<std::size_t>(i)], dyn.gravity[i],
                1e-4 * (1 + std::abs(dyn.gravity[i])));
    for (int j = 0; j < 7; ++j) {
      EXPECT_NEAR(m.packet.data.mass_matrix[static_cast<std::size_t>(7 * i + j)],
                  dyn.mass_matrix(i, j), 1e-5 * (1 + std::abs(dyn.mass_matrix(i, j))));
    }
  }
  const auto& f = m.packet.data.msr_cart_pos;
  EXPECT_NEAR((Eigen::Vector3d(f[3], f[7], f[11]) - dyn.tool_position).norm(), 0, 1e-5);
  // While the robot was held, the PD (which adds dynamics.gravity) sent no gravity: the PC's
  // torques at the first sample are Kp (q_des − q0) only.
  ASSERT_FALSE(res.pc.empty());
  const Eigen::VectorXd expected = law_.kp.cwiseProduct(kQDes - kQ0);
  EXPECT_LT((res.pc.front().tau - expected).cwiseAbs().maxCoeff(), 1e-5);
}

TEST_F(FriRobotTest, DynamicsOutputCarriesModelGravityWhenSubtractedFromTheCommand) {
  auto cfg = testing::LoopbackRobotConfig(kCycle);
  cfg.gravity = GravityHandling::kSubtractFromCommand;
  auto res = RunLoopback(model_, cfg, EmulatorConfig(0.6), law_);
  ASSERT_FALSE(res.pc.empty());
  auto ws = model_.MakeWorkspace();
  Eigen::VectorXd g(7);
  model_.Gravity(ws, res.pc.front().q, g);
  // The controller saw g (it adds it) and FriRobot took it off again: the KRC received the PD.
  EXPECT_LT((res.pc.front().tau - law_.kp.cwiseProduct(kQDes - kQ0) - g).cwiseAbs().maxCoeff(),
            1e-4);
  std::size_t s0 = 0;
  while (s0 < res.trajectory.size() && !res.trajectory[s0].commanded) ++s0;
  ASSERT_LT(s0, res.trajectory.size());
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(res.trajectory[s0].add_torque[static_cast<std::size_t>(i)],
                law_.kp[i] * (kQDes[i] - kQ0[i]), 1e-3 * (1 + std::abs(law_.kp[i])));
  }
}

TEST_F(FriRobotTest, NoKrcTimesOutWithinTheBoundInTheSafeState) {
  auto cfg = testing::LoopbackRobotConfig(kCycle);
  cfg.startup_timeout = 0.3;
  cfg.receive_timeout = 0.02;
  systems::DiagramBuilder b;
  auto* robot = b.AddNamedSystem<FriRobot>("robot", model_, cfg);
  b.FixInput(robot->get_torque_input_port(), Eigen::VectorXd(Eigen::VectorXd::Ones(7)));
  b.FixInput(robot->get_tool_force_input_port(), Eigen::VectorXd(Eigen::Vector3d::Zero()));
  auto d = b.Build("alone");
  systems::Simulator sim(*d);
  const auto t0 = std::chrono::steady_clock::now();
  sim.AdvanceTo(4 * kCycle);  // 5 cycles: the startup wait, then 4 × receive_timeout
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& m = robot->GetMeasurement(sim.get_context());
  EXPECT_EQ(m.status.fault, FriRobotFault::kNoKrc);
  EXPECT_EQ(m.status.phase, FriClient::Phase::kFault);
  EXPECT_FALSE(m.status.commanding);
  EXPECT_FALSE(m.valid);
  EXPECT_EQ(m.stats.missed_cycles, 5u);
  EXPECT_EQ(m.stats.commands_sent, 0u);
  EXPECT_FALSE(robot->GetSession(sim.get_context()).client().requesting());
  EXPECT_GE(wall, 0.3 + 4 * 0.02 - 0.01);  // it did wait (bounded waits, not spins)
  EXPECT_LT(wall, 0.3 + 4 * 0.02 + 5.0);   // and returned: generous margin for a loaded VM
  const auto& y =
      robot->get_state_output_port().Eval(robot->GetMyContextFromRoot(sim.get_context()));
  EXPECT_TRUE(y.isZero());
}

TEST_F(FriRobotTest, KrcThatStopsSendingLatchesTimeoutAndTheSafeState) {
  auto cfg = testing::LoopbackRobotConfig(kCycle);
  cfg.timeout_cycles = 0.1 / kCycle;  // 100 ms
  cfg.receive_timeout = 0.05;
  auto res = RunLoopback(
      model_, cfg, EmulatorConfig(0.4), law_, -1,
      [](const FriRobotMeasurement& m, bool done) {
        return done && m.status.fault != FriRobotFault::kNone;
      },
      /*max_sim_time=*/30);
  EXPECT_EQ(res.last.status.fault, FriRobotFault::kTimeout);
  EXPECT_EQ(res.last.status.phase, FriClient::Phase::kFault);
  EXPECT_FALSE(res.last.status.commanding);
  // 50 ms waits until 100 ms had passed: two of them, or one when a host stall stretched it
  // past 100 ms (seen once in a clean-clone CI run on this VM).
  EXPECT_GE(res.last.stats.missed_cycles, 1u);
  EXPECT_LT(res.last.stats.missed_cycles, 10u);
  EXPECT_GT(res.krc.commanded_cycles, 0u);
}

TEST_F(FriRobotTest, HighDropRateLowersQualityDropsToMonAndLatchesTheFault) {
  auto kc = EmulatorConfig(1.0);
  kc.link = KrcLinkConfig{};  // the KRC's real grading: −5 per miss, MON below BAD
  kc.faults.drop_rate = 0.6;
  kc.faults.start = 0.4;
  auto res = RunLoopback(model_, testing::LoopbackRobotConfig(kCycle), kc, law_);
  EXPECT_GT(res.krc.dropped, 0u);
  EXPECT_GT(res.last.stats.gaps, 0u);  // the PC counted the lost measurements
  EXPECT_EQ(res.krc.monitor_reason, MonitorReason::kQualityTooLow);
  EXPECT_EQ(res.krc.cmd_entries, 1u) << "never re-enters CMD by itself";
  EXPECT_EQ(res.last.status.fault, FriRobotFault::kUnrequestedMonitor);
  EXPECT_FALSE(res.last.status.commanding);
  EXPECT_LT(res.last.packet.intf.stats.answer_rate, 0.9f);
}

TEST_F(FriRobotTest, LowDropRateIsBridgedByExtrapolationAndCounted) {
  auto kc = EmulatorConfig(0.8);
  kc.faults.drop_rate = 0.05;
  kc.faults.start = 0.2;
  kc.faults.seed = 7;
  auto res = RunLoopback(model_, testing::LoopbackRobotConfig(kCycle), kc, law_);
  EXPECT_GT(res.krc.dropped, 0u);
  EXPECT_GE(res.last.stats.gaps, 1u);
  EXPECT_LE(res.last.stats.gaps, res.krc.dropped + res.krc.overruns + 5);
  EXPECT_GT(res.krc.extrapolated_cycles, 0u);  // a lost cycle reuses the last command
  EXPECT_EQ(res.last.status.fault, FriRobotFault::kNone);
  EXPECT_EQ(res.krc.cmd_entries, 1u);
}

TEST_F(FriRobotTest, DelayBeyondTheCycleMakesAnswersLateAndDropsToMon) {
  auto kc = EmulatorConfig(1.0);
  kc.link = KrcLinkConfig{};
  kc.faults.delay = 3 * kCycle;
  kc.faults.start = 0.4;
  auto res = RunLoopback(model_, testing::LoopbackRobotConfig(kCycle), kc, law_);
  EXPECT_GT(res.krc.delayed, 0u);
  EXPECT_GT(res.krc.commands_late, 20u);  // answers to delayed measurements come too late
  EXPECT_EQ(res.krc.monitor_reason, MonitorReason::kQualityTooLow);
  EXPECT_EQ(res.krc.cmd_entries, 1u);
  EXPECT_EQ(res.last.status.fault, FriRobotFault::kUnrequestedMonitor);
}

TEST_F(FriRobotTest, DuplicatesAndReorderedMeasurementsAreCountedAndIgnored) {
  auto kc = EmulatorConfig(0.7);
  kc.faults.duplicate_rate = 0.1;
  kc.faults.reorder_rate = 0.05;
  kc.faults.seed = 3;
  auto res = RunLoopback(model_, testing::LoopbackRobotConfig(kCycle), kc, law_);
  EXPECT_GT(res.krc.duplicated, 0u);
  EXPECT_GT(res.krc.reordered, 0u);
  EXPECT_GT(res.last.stats.duplicates, 0u);
  EXPECT_LE(res.last.stats.duplicates, res.krc.duplicated);
  EXPECT_GT(res.last.stats.reordered, 0u);
  EXPECT_LE(res.last.stats.reordered, res.krc.reordered);
  // Stale measurements are not answered: the KRC never saw a second answer for one cycle.
  EXPECT_EQ(res.krc.commands_duplicate, 0u);
  EXPECT_EQ(res.last.status.fault, FriRobotFault::kNone);
  EXPECT_EQ(res.krc.cmd_entries, 1u);
}

TEST_F(FriRobotTest, CorruptAndWrongSizeMeasurementsAreRejectedWithTheirReason) {
  auto kc = EmulatorConfig(0.7);
  kc.faults.corrupt_rate = 0.06;
  kc.faults.wrong_size_rate = 0.04;
  kc.faults.seed = 11;
  auto res = RunLoopback(model_, testing::LoopbackRobotConfig(kCycle), kc, law_);
  const auto& r = res.last.stats.rejected;
  using fri::DecodeErrorCode;
  EXPECT_GT(r[static_cast<int>(DecodeErrorCode::kWrongSize)], 0u);
  EXPECT_GT(r[static_cast<int>(DecodeErrorCode::kWrongDatagramId)], 0u);
  EXPECT_GT(r[static_cast<int>(DecodeErrorCode::kNonFiniteFloat)], 0u);
  EXPECT_GT(r[static_cast<int>(DecodeErrorCode::kInvalidEnumValue)], 0u);
  EXPECT_THAT(res.last_error, ::testing::StartsWith("FRI measurement: "));
  std::printf("[ rejected ] last reason: %s\n", res.last_error.c_str());
  EXPECT_LE(res.last.stats.rejected_total(), res.krc.corrupted + res.krc.wrong_size);
  EXPECT_GE(res.last.stats.rejected_total(), (res.krc.corrupted + res.krc.wrong_size) / 2);
  EXPECT_EQ(res.last.status.fault, FriRobotFault::kNone);
  EXPECT_EQ(res.krc.cmd_entries, 1u);
}

TEST_F(FriRobotTest, ForcedMonitorLatchesAFaultAndNeverReentersCommand) {
  auto kc = EmulatorConfig(0.9);
  kc.faults.force_monitor_at = 0.4;
  auto res = RunLoopback(model_, testing::LoopbackRobotConfig(kCycle), kc, law_);
  EXPECT_TRUE(res.krc.forced_monitor);
  EXPECT_EQ(res.krc.cmd_entries, 1u);
  EXPECT_EQ(res.krc.state, InterfaceState::kMonitor);
  EXPECT_EQ(res.krc.krl_status, KrlStatus::kIdle);  // the PC withdrew its request
  EXPECT_EQ(res.last.status.fault, FriRobotFault::kUnrequestedMonitor);
  EXPECT_FALSE(res.last.status.commanding);
  for (const auto& s : res.trajectory) {
    if (s.time >= 0.4) {
      ASSERT_FALSE(s.commanded) << "commanded after the forced MON at t = " << s.time;
    }
  }
  // After the fault the PC's answers carry the safe state: the emulator holds the robot.
  EXPECT_NEAR(res.trajectory.back().v[0], 0.0, 0.0);
}

TEST_F(FriRobotTest, NonFiniteTorqueIsRefusedAndTheRobotStops) {
  auto res = RunLoopback(model_, testing::LoopbackRobotConfig(kCycle), EmulatorConfig(0.8), law_,
                         /*nan_after=*/0.3);
  EXPECT_EQ(res.last.status.fault, FriRobotFault::kNonFiniteTorque);
  EXPECT_FALSE(res.last.status.commanding);
  EXPECT_EQ(res.krc.cmd_entries, 1u);
  EXPECT_EQ(res.krc.monitor_reason, MonitorReason::kRequested);  // friStop, not a KRC fault
  for (const auto& s : res.trajectory) {
    for (double t : s.add_torque) ASSERT_TRUE(std::isfinite(t));
  }
  EXPECT_TRUE(std::isfinite(res.krc.max_torque));
}

// ---- one KRC: the lock, and counts that include the last answer ----

/// A measurement as a KRC in MON sends it, with msrJntPos = q everywhere.
fri::MeasurementPacket MonMeasurement(std::uint16_t seq, float q) {
  fri::MeasurementPacket m;
  m.header.send_seq_count = seq;
  m.intf.state = InterfaceState::kMonitor;
  m.intf.quality = fri::Quality::kPerfect;
  m.intf.desired_msr_sample_time = static_cast<float>(kCycle);
  for (auto& x : m.data.msr_jnt_pos) x = q;
  return m;
}

// An intruder on another port of the same host sends valid measurements while the emulator runs:
// locked (the default), they are dropped before decoding, counted, never answered, and no
// measurement the controller saw is theirs; with accept_any_sender (explicit) they get in.
TEST_F(FriRobotTest, AnIntruderOnAnotherPortIsDroppedAndCountedUnlessAnySenderIsAccepted) {
  for (const bool any : {false, true}) {
    SCOPED_TRACE(any ? "accept_any_sender" : "locked (default)");
    auto cfg = testing::LoopbackRobotConfig(kCycle);
    cfg.krc = std::nullopt;  // no address given: the first valid sender is the KRC
    cfg.accept_any_sender = any;
    cfg.bind = Endpoint::Loopback(FreeLoopbackPort());
    UdpSocket intruder(Endpoint::Loopback(0));
    constexpr int kInjected = 40;
    constexpr float kIntruderQ = 0.777f;
    int injected = 0;
    std::uint16_t seq = 20000;
    auto res = RunLoopback(model_, cfg, EmulatorConfig(0.6), law_, -1,
                           [&](const FriRobotMeasurement& m, bool done) {
                             if (m.valid && m.status.krc_time > 0.1 && injected < kInjected) {
                               fri::MeasurementPacket fake = MonMeasurement(seq++, kIntruderQ);
                               fake.intf.timestamp = 100.0f;  // its own clock, far ahead
                               if (intruder.Send(fri::Encode(fake), cfg.bind)) {
                                 ++injected;
                               }
                             }
                             return done && !m.status.fresh;
                           });
    ASSERT_EQ(injected, kInjected);
    int intruder_samples = 0;
    for (const auto& p : res.pc) intruder_samples += p.q[0] == static_cast<double>(kIntruderQ);
    std::array<std::uint8_t, 512> buf{};
    int answers_to_intruder = 0;
    while (intruder.Receive(buf, std::chrono::milliseconds(0)).status == UdpSocket::Status::kOk) {
      ++answers_to_intruder;
    }
    if (!any) {
      EXPECT_EQ(res.last.stats.foreign, static_cast<std::uint64_t>(kInjected));
      EXPECT_TRUE(res.last.stats.locked);
      EXPECT_EQ(res.last.stats.peer.address, Endpoint::Loopback(0).address);
      EXPECT_NE(res.last.stats.peer.port, intruder.local().port);
      EXPECT_EQ(intruder_samples, 0);
      EXPECT_EQ(answers_to_intruder, 0);
      EXPECT_EQ(res.last.stats.rejected_total(), 0u);
      EXPECT_EQ(res.krc.cmd_entries, 1u);
    } else {
      EXPECT_EQ(res.last.stats.foreign, 0u);
      EXPECT_FALSE(res.last.stats.locked);
      EXPECT_GT(intruder_samples + answers_to_intruder, 0) << "the intruder never got in";
    }
  }
}

// The state's link_stats is the snapshot the cycle's receive took, before that cycle's answer;
// CurrentLinkStats counts it (the deploy summary's commands_sent was one short of what the KRC
// received).
TEST_F(FriRobotTest, CurrentLinkStatsCountTheAnswerTheSnapshotLacks) {
  auto cfg = testing::LoopbackRobotConfig(kCycle);
  cfg.krc = std::nullopt;
  systems::DiagramBuilder b;
  auto* robot = b.AddNamedSystem<FriRobot>("robot", model_, cfg);
  b.FixInput(robot->get_torque_input_port(), Eigen::VectorXd(Eigen::VectorXd::Zero(7)));
  b.FixInput(robot->get_tool_force_input_port(), Eigen::VectorXd(Eigen::Vector3d::Zero()));
  auto d = b.Build("one_answer");
  systems::Simulator sim(*d);
  sim.Initialize();
  const Endpoint pc = robot->GetSession(sim.get_context()).local();
  UdpSocket krc(Endpoint::Loopback(0));
  std::array<std::uint8_t, 512> buf{};
  int received = 0;
  for (std::uint16_t k = 0; k < 3; ++k) {
    ASSERT_TRUE(krc.Send(fri::Encode(MonMeasurement(k, 0.1f)), pc));
    sim.AdvanceTo(k * kCycle);  // the cycle at t = k: receive, then answer
    if (krc.Receive(buf, std::chrono::seconds(1)).status == UdpSocket::Status::kOk) ++received;
  }
  ASSERT_EQ(received, 3);
  const FriRobotMeasurement& m = robot->GetMeasurement(sim.get_context());
  EXPECT_EQ(m.stats.commands_sent, 2u);  // the snapshot of the third cycle's receive
  const FriLinkStats now = robot->CurrentLinkStats(sim.get_context());
  EXPECT_EQ(now.commands_sent, 3u);
  EXPECT_EQ(now.measurements, 3u);
  EXPECT_TRUE(now.locked);
  EXPECT_EQ(now.peer, krc.local());
}

// The real executable as a separate process, for about two seconds.
TEST_F(FriRobotTest, RunsAgainstTheDacKrcEmulatorProcess) {
  const std::string exe = std::string(DAC_BINARY_DIR) + "/bin/dac_krc_emulator";
  if (!std::filesystem::exists(exe)) GTEST_SKIP() << exe << " not built (DAC_BUILD_EXAMPLES off)";
  auto cfg = testing::LoopbackRobotConfig(kCycle);
  cfg.krc = std::nullopt;
  cfg.receive_timeout = 0.5;
  systems::DiagramBuilder b;
  auto* robot = b.AddNamedSystem<FriRobot>("robot", model_, cfg);
  auto* pd = b.AddNamedSystem<testing::JointPd>("pd", law_);
  b.Connect(robot->get_state_output_port(), pd->get_state_input_port());
  b.Connect(robot->get_dynamics_output_port(), pd->get_dynamics_input_port());
  b.Connect(pd->get_torque_output_port(), robot->get_torque_input_port());
  b.FixInput(robot->get_tool_force_input_port(), Eigen::VectorXd(Eigen::Vector3d::Zero()));
  auto d = b.Build("fri_process");
  systems::Simulator sim(*d);
  sim.Initialize();
  const auto port = robot->GetSession(sim.get_context()).local().port;

  int out_pipe[2];
  ASSERT_EQ(pipe(out_pipe), 0);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&fa, out_pipe[0]);
  const std::string remote = "127.0.0.1:" + std::to_string(port);
  const std::string cycle_ms = std::to_string(static_cast<int>(kCycle * 1000));
  std::string q0;
  for (int i = 0; i < 7; ++i) q0 += (i ? "," : "") + std::to_string(kQ0[i]);
  std::vector<std::string> args = {exe,          "--remote", remote,       "--bind", "127.0.0.1:0",
                                   "--cycle-ms", cycle_ms,   "--duration", "2",      "--q0",
                                   q0,           "--seed",   "5"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  close(out_pipe[1]);
  struct Reaper {  // kills the child (only it, by pid) if the test fails early
    pid_t pid;
    bool reaped = false;
    ~Reaper() {
      if (!reaped) {
        kill(pid, SIGTERM);
        waitpid(pid, nullptr, 0);
      }
    }
  } reaper{pid};

  bool saw_cmd = false;
  int empty = 0;
  sim.set_monitor([&](const systems::Context& root) {
    const auto& m = robot->GetMeasurement(root);
    saw_cmd = saw_cmd || m.status.commanding;
    empty = m.status.fresh ? 0 : empty + 1;
    // Two empty cycles (2 × 0.5 s) after it ran: the emulator has exited.
    return saw_cmd && empty >= 2 ? systems::MonitorResult::kTerminate
                                 : systems::MonitorResult::kContinue;
  });
  sim.AdvanceTo(20.0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  reaper.reaped = true;
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = read(out_pipe[0], buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  close(out_pipe[0]);
  std::printf("[ process ] %s", out.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_TRUE(saw_cmd);
  EXPECT_THAT(out, ::testing::HasSubstr("cmd_entries=1 "));
  const auto& m = robot->GetMeasurement(sim.get_context());
  EXPECT_GT(m.stats.measurements, static_cast<std::uint64_t>(0.5 / kCycle));
  // The PD moved the robot towards its target.
  EXPECT_LT((m.q - kQDes).cwiseAbs().maxCoeff(), 0.5 * (kQ0 - kQDes).cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace dac::hardware
