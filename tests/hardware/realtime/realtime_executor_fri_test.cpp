// RealtimeExecutor driven by the hardware: FriRobot + a joint PD controller stepped with
// TickSource::kExternal against the emulated KRC (KrcEmulator) over real UDP on loopback, in
// another thread. FriRobot's "receive" update blocks until the KRC's measurement arrives, so the
// KRC's clock paces the ticks; every measurement is answered and the arm follows the commands.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "dac/hardware/realtime/realtime_executor.h"
#include "loopback_harness.h"

namespace dac::hardware {
namespace {

using testing::LoadLwr;
using testing::Vec7;

#if defined(__SANITIZE_ADDRESS__)
constexpr double kCycle = 0.004;  // ASan slows the dynamics: keep the cycle feasible
#else
constexpr double kCycle = 0.001;
#endif

TEST(RealtimeExecutorFri, TheKrcPacesTheTicksAndEveryMeasurementIsAnswered) {
  const multibody::RobotModel model = LoadLwr();
  const Eigen::VectorXd q0 = Vec7({0.0, 0.5, 0.0, -1.0, 0.0, 0.6, 0.0});
  const Eigen::VectorXd q_des = Vec7({0.3, 0.3, 0.3, -0.7, -0.3, 0.9, 0.3});
  const testing::PdLaw law = testing::MakeLaw(model, q0, q_des, 1.5);

  systems::DiagramBuilder b;
  auto* robot = b.AddNamedSystem<FriRobot>("robot", model, testing::LoopbackRobotConfig(kCycle));
  auto* pd = b.AddNamedSystem<testing::JointPd>("pd", law);
  b.Connect(robot->get_state_output_port(), pd->get_state_input_port());
  b.Connect(robot->get_dynamics_output_port(), pd->get_dynamics_input_port());
  b.Connect(pd->get_torque_output_port(), robot->get_torque_input_port());
  b.FixInput(robot->get_tool_force_input_port(), Eigen::VectorXd(Eigen::Vector3d::Zero()));
  auto diagram = b.Build("fri_realtime");

  RealtimeExecutorConfig config;
  config.tick_source = TickSource::kExternal;
  config.period = std::chrono::nanoseconds(static_cast<std::int64_t>(kCycle * 1e9));
  config.realtime = RealtimeConfig::kIgnore;
  RealtimeExecutor executor(*diagram, nullptr, config);
  executor.Initialize();  // binds the FriRobot's socket

  KrcEmulatorConfig krc_config;
  krc_config.bind = Endpoint::Loopback(0);
  krc_config.cycle = kCycle;
  krc_config.duration = 2.0;
  krc_config.initial_positions = q0;
  krc_config.link = testing::TolerantLink();
  krc_config.remote = robot->GetSession(executor.get_context()).local();
  KrcEmulator krc(model, krc_config);
  std::atomic<bool> done{false};
  std::thread krc_thread([&] {
    krc.Run();
    done = true;
  });
  std::int64_t fresh = 0;
  executor.set_monitor([&](const TickInfo&, const systems::Context& root) {
    const FriRobotMeasurement& m = robot->GetMeasurement(root);
    if (m.status.fresh) ++fresh;
    return done && !m.status.fresh ? TickAction::kStop : TickAction::kContinue;
  });
  ExecutorStatus status = ExecutorStatus::kReachedDuration;
  try {
    status = executor.Run(30.0);
  } catch (...) {
    krc.Stop();
    krc_thread.join();
    throw;
  }
  krc.Stop();
  krc_thread.join();

  const FriRobotMeasurement& m = robot->GetMeasurement(executor.get_context());
  const KrcEmulatorStats& k = krc.stats();
  std::printf("ticks %lld, fresh %lld, KRC sent %llu, commanded cycles %llu, missed %llu\n",
              static_cast<long long>(executor.statistics().ticks), static_cast<long long>(fresh),
              static_cast<unsigned long long>(k.sent),
              static_cast<unsigned long long>(k.commanded_cycles),
              static_cast<unsigned long long>(m.stats.missed_cycles));
  EXPECT_EQ(status, ExecutorStatus::kMonitorStopped);
  EXPECT_EQ(m.status.fault, FriRobotFault::kNone);
  EXPECT_EQ(k.cmd_entries, 1u);
  // The ticks follow the KRC: about one tick per measurement (plus the few bounded waits that
  // found none), and every fresh measurement was answered.
  EXPECT_GT(fresh, static_cast<std::int64_t>(0.5 * k.sent));
  EXPECT_LE(executor.statistics().ticks,
            static_cast<std::int64_t>(k.sent + m.stats.missed_cycles + 1));
  EXPECT_EQ(m.stats.commands_sent, m.stats.measurements - m.stats.superseded);
  EXPECT_GT(k.commanded_cycles, static_cast<std::uint64_t>(0.5 / kCycle));
  // The PD controller pulled the arm towards q_des.
  EXPECT_LT((m.q - q_des).norm(), 0.5 * (q0 - q_des).norm());
}

}  // namespace
}  // namespace dac::hardware
