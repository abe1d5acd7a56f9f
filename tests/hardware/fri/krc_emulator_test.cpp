// KrcEmulator on real loopback UDP against a bare FriPcSession in the test thread: its physics
// (gravity compensation, brakes in MON, forward dynamics under a torque), its measurement content,
// its limits and its bounded run time. The fault injection is exercised through FriRobot in
// fri_robot_test.cpp. Timing-tolerant (loaded 2-core VM): links never drop CMD on a host stall.
#include "dac/hardware/fri/krc_emulator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <thread>

#include "dac/hardware/fri/fri_pc_session.h"
#include "loopback_harness.h"

namespace dac::hardware {
namespace {

using fri::InterfaceState;
using ::testing::HasSubstr;
using testing::LoadLwr;
using ::testing::ThrowsMessage;
using testing::Vec7;

#if defined(__SANITIZE_ADDRESS__)
constexpr double kCycle = 0.004;
#else
constexpr double kCycle = 0.001;
#endif

const Eigen::VectorXd kQ0 = Vec7({0.2, 0.6, -0.1, -1.1, 0.3, 0.5, 0.1});

using TorqueFn = std::function<std::array<double, 7>(const fri::MeasurementPacket&)>;

struct PcRun {
  int answered = 0;
  fri::MeasurementPacket last{};
};

// Runs the emulator in a thread and answers every measurement with torque(m) from a session.
PcRun Exchange(KrcEmulator& krc, FriPcSession& pc, const TorqueFn& torque) {
  std::atomic<bool> done{false};
  std::thread t([&] {
    krc.Run();
    done = true;
  });
  PcRun r;
  while (!done) {
    if (pc.Receive(std::chrono::milliseconds(20)) != FriPcSession::Event::kMeasurement) continue;
    const auto tau = torque(pc.client().last_measurement());
    pc.Answer(tau);
    ++r.answered;
    r.last = pc.client().last_measurement();
  }
  t.join();
  return r;
}

FriPcSessionConfig SessionConfig(bool request) {
  FriPcSessionConfig c;
  c.bind = Endpoint::Loopback(0);
  c.krc = Endpoint::Loopback(0);
  c.client.request_command = request;
  c.client.timeout_cycles = 1000;
  c.client.cycle_time = kCycle;
  return c;
}

KrcEmulatorConfig EmulatorConfig(const FriPcSession& pc, double duration) {
  KrcEmulatorConfig c;
  c.remote = pc.local();
  c.bind = Endpoint::Loopback(0);
  c.cycle = kCycle;
  c.duration = duration;
  c.initial_positions = kQ0;
  c.link = testing::TolerantLink();
  return c;
}

std::array<double, 7> Zero(const fri::MeasurementPacket&) { return {}; }

class KrcEmulatorTest : public ::testing::Test {
 protected:
  multibody::RobotModel model_ = LoadLwr();
};

TEST_F(KrcEmulatorTest, ConfigRejectsBadValuesNamingThem) {
  KrcEmulatorConfig c;
  c.remote = Endpoint::Loopback(40000);
  auto expect = [&](const KrcEmulatorConfig& bad, const char* name) {
    EXPECT_THAT([&] { KrcEmulator k(model_, bad); },
                ThrowsMessage<std::invalid_argument>(HasSubstr(name)));
  };
  auto b = c;
  b.remote.port = 0;
  expect(b, "remote");
  b = c;
  b.cycle = 0.2;
  expect(b, "cycle");
  b = c;
  b.substeps = 0;
  expect(b, "substeps");
  b = c;
  b.faults.drop_rate = 1.5;
  expect(b, "drop_rate");
  b = c;
  b.faults.delay = -1;
  expect(b, "delay");
  b = c;
  b.faults.late_send = 2 * c.cycle;
  expect(b, "late_send");
  b = c;
  b.faults.late_send_rate = -0.1;
  expect(b, "late_send_rate");
  b = c;
  b.initial_positions = Vec7({0, 3.0, 0, 0, 0, 0, 0});
  expect(b, "initial_positions[1]");
  b = c;
  b.initial_positions = Eigen::VectorXd::Zero(3);
  expect(b, "size 3");
}

TEST_F(KrcEmulatorTest, MonitorHoldsTheRobotAndReportsTheMirror) {
  FriPcSession pc(SessionConfig(/*request=*/false));
  KrcEmulator krc(model_, EmulatorConfig(pc, 0.25));
  const auto r = Exchange(krc, pc, [](const fri::MeasurementPacket&) {
    return std::array<double, 7>{5, 5, 5, 5, 5, 5, 5};  // never applied: the KRC stays in MON
  });
  ASSERT_GT(r.answered, 10);
  EXPECT_EQ(krc.stats().cmd_entries, 0u);
  EXPECT_EQ(krc.stats().commanded_cycles, 0u);
  EXPECT_EQ(krc.stats().mirror_violations, 0u);
  EXPECT_EQ(r.last.intf.state, InterfaceState::kMonitor);
  EXPECT_EQ((krc.positions() - kQ0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(krc.velocities().isZero());
  for (int i = 0; i < 7; ++i) {
    const auto u = static_cast<std::size_t>(i);
    EXPECT_EQ(r.last.data.cmd_jnt_pos[u] + r.last.data.cmd_jnt_pos_fri_offset[u],
              r.last.data.msr_jnt_pos[u]);
  }
}

TEST_F(KrcEmulatorTest, GravityCompensationHoldsTheArmUnderZeroAddedTorque) {
  FriPcSession pc(SessionConfig(true));
  KrcEmulator krc(model_, EmulatorConfig(pc, 0.4));
  Exchange(krc, pc, Zero);
  ASSERT_GT(krc.stats().commanded_cycles, 50u);
  // τ = 0 + g(q) cancels gravity exactly: the bent arm does not move.
  EXPECT_LT((krc.positions() - kQ0).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(krc.velocities().cwiseAbs().maxCoeff(), 1e-9);
}

TEST_F(KrcEmulatorTest, AddedTorqueAcceleratesAsTheForwardDynamics) {
  FriPcSession pc(SessionConfig(true));
  KrcEmulator krc(model_, EmulatorConfig(pc, 0.3));
  const std::array<double, 7> tau{0.5, -0.5, 0.3, 0.3, 0.1, 0.05, 0.02};
  Exchange(krc, pc, [&](const fri::MeasurementPacket&) { return tau; });
  const auto& traj = krc.trajectory();
  std::size_t s0 = 0;
  while (s0 < traj.size() && !traj[s0].commanded) ++s0;
  ASSERT_LT(s0 + 1, traj.size());
  // One cycle from rest at kQ0: q̇ ≈ q̈ T with q̈ = A⁻¹ (τ + g − b − g) = A⁻¹ τ.
  auto ws = model_.MakeWorkspace();
  Eigen::VectorXd qdd(7), t(7), g(7);
  for (int i = 0; i < 7; ++i) t[i] = static_cast<float>(tau[static_cast<std::size_t>(i)]);
  model_.Gravity(ws, kQ0, g);
  model_.ForwardDynamics(ws, kQ0, Eigen::VectorXd::Zero(7), t + g, multibody::Vector6d::Zero(),
                         qdd);
  const auto& s1 = traj[s0 + 1];
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(s1.v[static_cast<std::size_t>(i)], qdd[i] * kCycle,
                0.02 * std::abs(qdd[i] * kCycle) + 1e-9)
        << "joint " << i;
  }
}

TEST_F(KrcEmulatorTest, JacobianRowsAreXyzThenRzRyRx) {
  FriPcSession pc(SessionConfig(false));
  KrcEmulator krc(model_, EmulatorConfig(pc, 0.1));
  const auto r = Exchange(krc, pc, Zero);
  ASSERT_GT(r.answered, 0);
  auto ws = model_.MakeWorkspace();
  Eigen::MatrixXd j(6, 7);
  model_.SpatialJacobian(ws, kQ0, model_.tool(), j);  // rows ωx ωy ωz vx vy vz
  const int model_row[6] = {3, 4, 5, 2, 1, 0};
  for (int row = 0; row < 6; ++row) {
    for (int c = 0; c < 7; ++c) {
      EXPECT_NEAR(r.last.data.jacobian[static_cast<std::size_t>(7 * row + c)], j(model_row[row], c),
                  1e-6);
    }
  }
}

TEST_F(KrcEmulatorTest, VelocityLimitForcesMonitorAndBrakes) {
  FriPcSession pc(SessionConfig(true));
  auto cfg = EmulatorConfig(pc, 0.8);
  KrcEmulator krc(model_, cfg);
  // 5 N m on the light flange joint exceeds its 3.2 rad/s limit within a few tens of ms.
  Exchange(krc, pc, [](const fri::MeasurementPacket&) {
    return std::array<double, 7>{0, 0, 0, 0, 0, 0, 5};
  });
  EXPECT_GE(krc.stats().limit_violations, 1u);
  EXPECT_EQ(krc.stats().monitor_reason, MonitorReason::kLimitExceeded);
  const auto& first = krc.stats().first_limit_violation;
  EXPECT_EQ(first.joint, 7);  // the joint that was pushed, named
  EXPECT_TRUE(first.velocity);
  EXPECT_GT(std::abs(first.value), first.limit);
  EXPECT_NEAR(first.limit, model_.velocity_limits()[6], 1e-12);
  EXPECT_EQ(krc.stats().state, InterfaceState::kMonitor);
  EXPECT_EQ(krc.stats().cmd_entries, 1u);  // the PC's FriClient latched the drop
  EXPECT_TRUE(krc.velocities().isZero());
  EXPECT_EQ(pc.client().fault(), FriFault::kUnrequestedMonitor);
}

TEST_F(KrcEmulatorTest, TorqueAboveTheKrcLimitForcesMonitor) {
  auto sc = SessionConfig(true);
  sc.client.torque_limit = {500, 500, 500, 500, 500, 500, 500};  // the PC does not clamp
  FriPcSession pc(sc);
  KrcEmulator krc(model_, EmulatorConfig(pc, 0.4));
  Exchange(krc, pc, [](const fri::MeasurementPacket&) {
    return std::array<double, 7>{0, 0, 0, 0, 0, 60, 0};  // > 38 N m on joint 6
  });
  EXPECT_EQ(krc.stats().monitor_reason, MonitorReason::kLimitExceeded);
  EXPECT_EQ(krc.stats().commanded_cycles, 0u);  // the command was refused before it acted
  EXPECT_EQ((krc.positions() - kQ0).cwiseAbs().maxCoeff(), 0.0);
}

TEST_F(KrcEmulatorTest, ALateSendDoesNotCostThePcItsAnswer) {
  // The emulator's host wakes late at 10 % of the cycles, by 60 % of a cycle, and the PC takes
  // half a cycle to answer. A real KRC never sends late, so those cycles must not count as the
  // PC's misses. (When the answer window ended at the grid deadline, each of them was one: the
  // ≤ 40 % of a cycle left is less than the PC's half.) A 4 ms cycle keeps this host's own wake-up
  // noise (≈ 0.1 ms, sometimes 1 ms) small beside the fractions.
  constexpr double kSlowCycle = 0.004;
  FriPcSessionConfig pc_cfg = SessionConfig(false);
  pc_cfg.client.cycle_time = kSlowCycle;
  FriPcSession pc(pc_cfg);
  KrcEmulatorConfig c = EmulatorConfig(pc, 3.0);
  c.cycle = kSlowCycle;
  c.faults.late_send = 0.6 * kSlowCycle;
  c.faults.late_send_rate = 0.1;
  c.faults.seed = 3;
  KrcEmulator krc(model_, c);
  const auto r = Exchange(krc, pc, [](const fri::MeasurementPacket&) {
    std::this_thread::sleep_for(std::chrono::microseconds(2000));  // half a cycle of compute
    return std::array<double, 7>{};
  });
  const auto& s = krc.stats();
  const double cycles = static_cast<double>(s.cycles);
  ASSERT_GT(r.answered, 100);
  EXPECT_GE(static_cast<double>(s.late_sends), 0.07 * cycles);  // the injected ones (and more)
  EXPECT_LT(static_cast<double>(s.interface_stats.miss_counter), 0.05 * cycles)
      << s.late_sends << " late sends, " << s.overruns << " overruns in " << s.cycles << " cycles";
  // The schedule catches up with the grid rather than drifting from it.
  EXPECT_GT(cycles, 0.9 * c.duration / kSlowCycle);
}

// Lockstep (answer_wait, for tests): a PC that answers every measurement 1.5 cycles late never
// misses one, and the cycles wait for it; without it the same PC misses every cycle.
TEST_F(KrcEmulatorTest, AnswerWaitMakesEveryLateAnswerTimely) {
  for (const double wait : {0.0, 0.5}) {
    SCOPED_TRACE(wait > 0 ? "answer_wait 0.5 s" : "no answer_wait");
    FriPcSessionConfig pc_cfg = SessionConfig(false);
    pc_cfg.client.timeout_cycles = 1000;
    FriPcSession pc(pc_cfg);
    KrcEmulatorConfig c = EmulatorConfig(pc, 0.4);
    c.answer_wait = wait;
    KrcEmulator krc(model_, c);
    const auto r = Exchange(krc, pc, [](const fri::MeasurementPacket&) {
      std::this_thread::sleep_for(std::chrono::duration<double>(1.5 * kCycle));
      return std::array<double, 7>{};
    });
    const auto& s = krc.stats();
    ASSERT_GT(r.answered, 20);
    if (wait > 0) {
      EXPECT_EQ(s.commands_late, 0u);
      EXPECT_EQ(s.interface_stats.miss_counter, 0u);
      EXPECT_GE(s.commands_timely + 1, s.cycles);  // the last may be in flight at the end
    } else {
      EXPECT_GT(s.interface_stats.miss_counter, s.cycles / 2);
    }
  }
  KrcEmulatorConfig bad;
  bad.remote = Endpoint::Loopback(1);
  bad.answer_wait = -1;
  EXPECT_THROW(KrcEmulator(model_, bad), std::invalid_argument);
}

TEST_F(KrcEmulatorTest, StopsAfterItsDurationAndOnStop) {
  FriPcSession pc(SessionConfig(false));
  {
    KrcEmulator krc(model_, EmulatorConfig(pc, 0.2));
    const auto t0 = std::chrono::steady_clock::now();
    krc.Run();  // nobody answers: every wait is bounded by the cycle deadline
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GE(wall, 0.2);
    EXPECT_LT(wall, 0.2 + 5.0);  // generous margin on a loaded VM
    EXPECT_LE(krc.stats().cycles, static_cast<std::uint64_t>(0.2 / kCycle) + 2);
    EXPECT_GT(krc.stats().cycles, 0u);
    EXPECT_EQ(krc.stats().interface_stats.miss_counter, krc.stats().cycles);
    EXPECT_THROW(krc.Run(), std::logic_error);
  }
  {
    KrcEmulator krc(model_, EmulatorConfig(pc, 1000.0));
    std::thread t([&] { krc.Run(); });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto t0 = std::chrono::steady_clock::now();
    krc.Stop();
    t.join();
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  }
}

}  // namespace
}  // namespace dac::hardware
