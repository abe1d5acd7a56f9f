// SafetyMonitor: clamp, limits, non-finite input, stale cloud, FRI faults, the latch and reset,
// the transition log and its callback; properties on random input sequences.
#include "dac/hardware/safety/safety_monitor.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"

namespace dac::hardware {
namespace {

using ::testing::HasSubstr;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kPeriod = 0.001;

Eigen::VectorXd V3(double a, double b, double c) { return Eigen::Vector3d(a, b, c); }

/// A 3-joint arm: efforts 10/20/5 N m, positions ±1 rad (margin 0.1), velocities 2 rad/s (90 %).
SafetyMonitorConfig Config3() {
  SafetyMonitorConfig c;
  c.effort_limit = V3(10, 20, 5);
  c.position_lower = V3(-1, -1, -1);
  c.position_upper = V3(1, 1, 1);
  c.velocity_limit = V3(2, 2, 2);
  c.damping = V3(1, 2, 0.5);
  c.position_margin = 0.1;
  c.velocity_fraction = 0.9;
  c.max_cloud_age = 0.1;
  c.period = kPeriod;
  return c;
}

/// The monitor alone, driven by the Simulator with fixed inputs (no mocks: the real events).
class Rig {
 public:
  explicit Rig(SafetyMonitorConfig cfg = Config3()) {
    cfg.on_transition = [this](const SafetyTransition& t) { reported.push_back(t); };
    m = std::make_unique<SafetyMonitor>(cfg);
    sim = std::make_unique<systems::Simulator>(*m);
    const int n = m->num_joints();
    Set(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n));
    Reset(0);
    if (cfg.watch_cloud) Age(0);
    if (cfg.watch_fri) Fri(FriInterfaceStatus{}, fri::Quality::kInvalid);
  }
  systems::Context& ctx() { return sim->get_mutable_context(); }
  void Set(const Eigen::VectorXd& tau, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    m->get_torque_input_port().FixValue(&ctx(), tau);
    m->get_q_input_port().FixValue(&ctx(), q);
    m->get_v_input_port().FixValue(&ctx(), v);
  }
  void Torque(const Eigen::VectorXd& tau) { m->get_torque_input_port().FixValue(&ctx(), tau); }
  void Q(const Eigen::VectorXd& q) { m->get_q_input_port().FixValue(&ctx(), q); }
  void Vel(const Eigen::VectorXd& v) { m->get_v_input_port().FixValue(&ctx(), v); }
  void Age(double a) {
    m->get_cloud_age_input_port().FixValue(&ctx(), Eigen::VectorXd::Constant(1, a));
  }
  void Reset(double r) {
    m->get_reset_input_port().FixValue(&ctx(), Eigen::VectorXd::Constant(1, r));
  }
  void Fri(const FriInterfaceStatus& s, fri::Quality q) {
    m->get_interface_state_input_port().FixValue(&ctx(), s);
    m->get_quality_input_port().FixValue(&ctx(), q);
  }
  /// Runs the update (and the reporting publish) at the next period.
  void Tick() {
    sim->AdvanceTo(0.0 + static_cast<double>(ticks_) * kPeriod);  // exactly the event time
    ++ticks_;
  }
  Eigen::VectorXd Out() const { return m->get_safe_torque_output_port().Eval(sim->get_context()); }
  double Freeze() const { return m->get_freeze_output_port().Eval(sim->get_context())[0]; }
  SafetyMode Mode() const { return m->GetState(sim->get_context()).status.mode; }
  double ModeOutput() const { return m->get_mode_output_port().Eval(sim->get_context())[0]; }
  const SafetyStatus& Status() const {
    return m->get_status_output_port().Eval(sim->get_context());
  }
  const SafetyLog& Log() const { return m->get_transitions_output_port().Eval(sim->get_context()); }
  Eigen::VectorXd Hold(const Eigen::VectorXd& v) const {
    Eigen::VectorXd h(v.size());
    for (int i = 0; i < v.size(); ++i) {
      const double e = m->config().effort_limit[i];
      h[i] = std::isfinite(v[i]) ? std::clamp(-m->config().damping[i] * v[i], -e, e) : 0.0;
    }
    return h;
  }

  std::unique_ptr<SafetyMonitor> m;
  std::unique_ptr<systems::Simulator> sim;
  std::vector<SafetyTransition> reported;

 private:
  int ticks_ = 0;
};

FriInterfaceStatus Commanding() {
  FriInterfaceStatus s;
  s.krc_state = fri::InterfaceState::kCommand;
  s.phase = FriClient::Phase::kCommanding;
  s.commanding = true;
  return s;
}

// ---- configuration and ports ----

TEST(SafetyMonitor, ConstructorRejectsBadConfigNamingTheOptionAndJoint) {
  const auto bad = [](auto edit, const std::string& words) {
    SafetyMonitorConfig c = Config3();
    edit(c);
    try {
      SafetyMonitor m(c);
      ADD_FAILURE() << "accepted: " << words;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(words));
    }
  };
  bad([](auto& c) { c.effort_limit.resize(0); }, "effort_limit is empty");
  bad([](auto& c) { c.effort_limit[1] = kInf; }, "effort_limit[1]");
  bad([](auto& c) { c.effort_limit[2] = 0; }, "effort_limit[2]");
  bad([](auto& c) { c.damping = Eigen::VectorXd::Ones(2); }, "damping has size 2, expected 3");
  bad([](auto& c) { c.damping[0] = -1; }, "damping[0]");
  bad([](auto& c) { c.position_upper[2] = -0.85; }, "position limits[2]");
  bad([](auto& c) { c.position_lower[0] = kNan; }, "position limits[0]");
  bad([](auto& c) { c.velocity_limit[1] = 0; }, "velocity_limit[1]");
  bad([](auto& c) { c.position_margin = -0.1; }, "position_margin");
  bad([](auto& c) { c.velocity_fraction = 1.5; }, "velocity_fraction");
  bad([](auto& c) { c.max_cloud_age = 0; }, "max_cloud_age");
  bad([](auto& c) { c.period = 0; }, "period");
}

TEST(SafetyMonitor, FromModelTakesTheUrdfLimits) {
  const auto model = multibody::RobotModel::FromUrdfFile(std::string(DAC_SOURCE_DIR) +
                                                         "/systems/multibody/models/lwr4plus.urdf");
  const auto c = SafetyMonitorConfig::FromModel(model);
  ASSERT_EQ(c.effort_limit.size(), 7);
  EXPECT_EQ(c.effort_limit[0], 176);
  EXPECT_EQ(c.effort_limit[6], 38);
  EXPECT_DOUBLE_EQ(c.position_upper[1], 2.0944);
  EXPECT_DOUBLE_EQ(c.position_lower[0], -2.96706);
  EXPECT_DOUBLE_EQ(c.velocity_limit[4], 3.56047);
  EXPECT_DOUBLE_EQ(c.damping[0], 17.6);
  const SafetyMonitor m(c);
  EXPECT_EQ(m.num_joints(), 7);
}

TEST(SafetyMonitor, OptionalInputsExistOnlyWithTheirOption) {
  auto c = Config3();
  {
    const SafetyMonitor m(c);
    EXPECT_EQ(m.num_input_ports(), 5);
    EXPECT_EQ(m.get_cloud_age_input_port().get_name(), "cloud_age");
    EXPECT_THROW(m.get_interface_state_input_port(), std::logic_error);
  }
  c.watch_cloud = false;
  c.watch_fri = true;
  const SafetyMonitor m(c);
  EXPECT_EQ(m.num_input_ports(), 6);
  EXPECT_THROW(m.get_cloud_age_input_port(), std::logic_error);
  EXPECT_EQ(m.get_interface_state_input_port().get_name(), "interface_state");
  EXPECT_EQ(m.get_quality_input_port().get_name(), "quality");
}

TEST(SafetyMonitor, FeedthroughOnlyWhereDocumented) {
  const SafetyMonitor m(Config3());
  const int torque = m.get_torque_input_port().get_index();
  const int age = m.get_cloud_age_input_port().get_index();
  const int safe_torque = m.get_safe_torque_output_port().get_index();
  const int freeze = m.get_freeze_output_port().get_index();
  for (int i = 0; i < m.num_input_ports(); ++i) {
    EXPECT_TRUE(m.HasDirectFeedthrough(i, safe_torque)) << i;
    EXPECT_FALSE(m.HasDirectFeedthrough(i, m.get_mode_output_port().get_index())) << i;
    EXPECT_FALSE(m.HasDirectFeedthrough(i, m.get_status_output_port().get_index())) << i;
    EXPECT_FALSE(m.HasDirectFeedthrough(i, m.get_transitions_output_port().get_index())) << i;
  }
  EXPECT_FALSE(m.HasDirectFeedthrough(torque, freeze));
  EXPECT_TRUE(m.HasDirectFeedthrough(age, freeze));
}

/// A "controller" whose torque depends on the freeze flag (as one that holds its cloud would):
/// input "freeze" (vector[1]), output "torque" (vector[3]), feedthrough.
class FreezeAwareController final : public systems::LeafSystem {
 public:
  FreezeAwareController()
      : freeze_(DeclareVectorInputPort("freeze", 1)),
        torque_(DeclareVectorOutputPort("torque", 3,
                                        [this](const systems::Context& c, Eigen::VectorXd* out) {
                                          out->setConstant(freeze_.Eval(c)[0] > 0.5 ? 0.0 : 1.0);
                                        })) {}
  const systems::InputPortOf<Eigen::VectorXd>& get_freeze_input_port() const { return freeze_; }
  const systems::OutputPortOf<Eigen::VectorXd>& get_torque_output_port() const { return torque_; }

 private:
  systems::InputPortOf<Eigen::VectorXd> freeze_;
  systems::OutputPortOf<Eigen::VectorXd> torque_;
};

TEST(SafetyMonitor, FreezeFlagCanFeedTheControllerWithoutAnAlgebraicLoop) {
  systems::DiagramBuilder b;
  auto* m = b.AddNamedSystem<SafetyMonitor>("safety", Config3());
  auto* ctl = b.AddNamedSystem<FreezeAwareController>("controller");
  b.Connect(m->get_freeze_output_port(), ctl->get_freeze_input_port());
  b.Connect(ctl->get_torque_output_port(), m->get_torque_input_port());
  b.FixInput(m->get_q_input_port(), V3(0, 0, 0));
  b.FixInput(m->get_v_input_port(), V3(0, 0, 0));
  b.FixInput(m->get_reset_input_port(), Eigen::VectorXd::Zero(1));
  b.FixInput(m->get_cloud_age_input_port(), Eigen::VectorXd::Zero(1));
  auto d = b.Build("loop_check");
  systems::Simulator sim(*d);
  sim.AdvanceTo(0.003);
  EXPECT_EQ(m->get_safe_torque_output_port().Eval(m->GetMyContextFromRoot(sim.get_context())),
            V3(1, 1, 1));
}

// ---- behaviour on examples ----

TEST(SafetyMonitor, PassesTheCommandClampedToTheEffortLimitsInOk) {
  Rig r;
  r.Set(V3(3, -50, 5.5), V3(0.2, -0.3, 0), V3(0.1, 0, 0));
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kOk);
  EXPECT_EQ(r.Out(), V3(3, -20, 5));
  EXPECT_EQ(r.Freeze(), 0.0);
  EXPECT_EQ(r.ModeOutput(), 0.0);
  EXPECT_EQ(r.Status().clamped, 2u);
  EXPECT_EQ(r.Log().total, 0u);
}

TEST(SafetyMonitor, StartsInSafeHoldBeforeTheFirstCloud) {
  Rig r;
  r.Age(kInf);  // MarkerReceiver's age before its first frame
  r.Vel(V3(1, -1, 0.5));
  EXPECT_EQ(r.Out(), r.Hold(V3(1, -1, 0.5)));  // already before the first update
  EXPECT_EQ(r.Freeze(), 1.0);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kSafeHold);
  ASSERT_EQ(r.Log().total, 1u);
  EXPECT_EQ(r.Log().back().cause, SafetyCause::kStaleCloud);
  EXPECT_EQ(r.Log().back().value, kInf);
}

TEST(SafetyMonitor, StaleCloudHoldsAndFreezesAndAFreshCloudReturnsToOk) {
  Rig r;
  r.Set(V3(1, 2, 3), V3(0, 0, 0), V3(0.5, 0.5, 0.5));
  r.Tick();
  ASSERT_EQ(r.Mode(), SafetyMode::kOk);
  r.Age(0.15);
  // Immediately (before the update): the hold and the freeze flag.
  EXPECT_EQ(r.Out(), r.Hold(V3(0.5, 0.5, 0.5)));
  EXPECT_EQ(r.Freeze(), 1.0);
  EXPECT_EQ(r.Mode(), SafetyMode::kOk);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kSafeHold);
  EXPECT_EQ(r.ModeOutput(), 1.0);
  r.Tick();
  r.Tick();
  EXPECT_EQ(r.Log().total, 1u);  // logged once, not per update
  EXPECT_EQ(r.Status().hold_updates, 3u);
  r.Age(0.02);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kOk);
  EXPECT_EQ(r.Out(), V3(1, 2, 3));
  EXPECT_EQ(r.Freeze(), 0.0);
  ASSERT_EQ(r.Log().total, 2u);
  EXPECT_EQ(r.Log().at(0).to, SafetyMode::kSafeHold);
  EXPECT_EQ(r.Log().at(1).cause, SafetyCause::kCloudFresh);
  EXPECT_EQ(r.Log().at(1).from, SafetyMode::kSafeHold);
  EXPECT_EQ(r.Log().at(1).to, SafetyMode::kOk);
  EXPECT_EQ(r.Status().resets, 0u);
}

TEST(SafetyMonitor, NaNCloudAgeCountsAsStale) {
  Rig r;
  r.Age(kNan);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kSafeHold);
  EXPECT_EQ(r.Freeze(), 1.0);
}

TEST(SafetyMonitor, PositionWithinTheMarginLatchesAFaultWithTheJointAndValue) {
  Rig r;
  r.Set(V3(1, 1, 1), V3(0, 0.95, 0), V3(0, 0.3, 0));
  EXPECT_EQ(r.Out(), r.Hold(V3(0, 0.3, 0)));
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kFault);
  EXPECT_EQ(r.Status().cause, SafetyCause::kPositionLimit);
  EXPECT_EQ(r.Status().joint, 1);
  EXPECT_EQ(r.Status().value, 0.95);
  EXPECT_EQ(r.Out(), V3(0, -0.6, 0));  // Γ = −D q̇
  // Back inside the limits: still latched.
  r.Q(V3(0, 0, 0));
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kFault);
  EXPECT_EQ(r.Out(), r.Hold(V3(0, 0.3, 0)));
  EXPECT_EQ(r.Freeze(), 1.0);
  EXPECT_EQ(r.ModeOutput(), 2.0);
}

TEST(SafetyMonitor, VelocityAboveTheFractionLatchesAFault) {
  Rig r;
  r.Set(V3(1, 1, 1), V3(0, 0, 0), V3(0, 0, -1.85));  // 0.9 × 2 = 1.8
  r.Tick();
  EXPECT_EQ(r.Status().cause, SafetyCause::kVelocityLimit);
  EXPECT_EQ(r.Status().joint, 2);
  EXPECT_DOUBLE_EQ(r.Out()[2], 0.925);
}

TEST(SafetyMonitor, NonFiniteCommandIsReplacedByTheHoldAndLatched) {
  Rig r;
  r.Set(V3(1, kNan, 1), V3(0, 0, 0), V3(0.2, 0.2, 0.2));
  EXPECT_EQ(r.Out(), r.Hold(V3(0.2, 0.2, 0.2)));  // never passed on, not even for one period
  r.Tick();
  EXPECT_EQ(r.Status().cause, SafetyCause::kNonFiniteCommand);
  EXPECT_EQ(r.Status().joint, 1);
  EXPECT_EQ(r.Status().non_finite_commands, 1u);
  r.Torque(V3(1, 1, 1));
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kFault);
  EXPECT_EQ(r.Out(), r.Hold(V3(0.2, 0.2, 0.2)));
}

TEST(SafetyMonitor, NonFiniteMeasurementLatchesAndTheHoldStaysFinite) {
  Rig r;
  r.Set(V3(1, 1, 1), V3(0, 0, 0), V3(kInf, 0.1, kNan));
  const auto out = r.Out();
  EXPECT_EQ(out, V3(0, -0.2, 0));
  r.Tick();
  EXPECT_EQ(r.Status().cause, SafetyCause::kNonFiniteMeasurement);
  EXPECT_EQ(r.Status().joint, 0);
}

TEST(SafetyMonitor, ResetClearsAFaultOnlyOnARisingEdge) {
  Rig r;
  r.Torque(V3(kNan, 0, 0));
  r.Tick();
  ASSERT_EQ(r.Mode(), SafetyMode::kFault);
  r.Torque(V3(1, 1, 1));
  r.Reset(0.4);  // below the threshold
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kFault);
  r.Reset(1);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kOk);
  EXPECT_EQ(r.Out(), V3(1, 1, 1));
  EXPECT_EQ(r.Log().back().cause, SafetyCause::kReset);
  EXPECT_EQ(r.Status().resets, 1u);
  // The reset stays high: a new fault is not cleared by the level.
  r.Torque(V3(0, kInf, 0));
  r.Tick();
  r.Torque(V3(1, 1, 1));
  r.Tick();
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kFault);
  r.Reset(0);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kFault);
  r.Reset(1);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kOk);
  EXPECT_EQ(r.Status().resets, 2u);
}

TEST(SafetyMonitor, ResetWhileTheCauseRemainsReentersTheFaultLoggingBoth) {
  Rig r;
  r.Q(V3(-0.95, 0, 0));
  r.Tick();
  ASSERT_EQ(r.Mode(), SafetyMode::kFault);
  r.Reset(1);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kFault);
  ASSERT_EQ(r.Log().total, 3u);
  EXPECT_EQ(r.Log().at(1).cause, SafetyCause::kReset);
  EXPECT_EQ(r.Log().at(2).cause, SafetyCause::kPositionLimit);
  EXPECT_EQ(r.Log().at(1).time, r.Log().at(2).time);
}

TEST(SafetyMonitor, ResetOutsideAFaultIsCountedAndDoesNothing) {
  Rig r;
  r.Age(1.0);
  r.Tick();
  r.Reset(1);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kSafeHold);
  EXPECT_EQ(r.Status().resets, 1u);
  EXPECT_EQ(r.Log().total, 1u);
}

TEST(SafetyMonitor, CallbackReportsEachTransitionOnceInOrder) {
  Rig r;
  r.Age(0.5);
  r.Tick();
  r.Tick();
  r.Age(0);
  r.Tick();
  r.Torque(V3(kNan, 0, 0));
  r.Tick();
  r.Tick();
  ASSERT_EQ(r.reported.size(), 3u);
  EXPECT_EQ(r.reported[0].cause, SafetyCause::kStaleCloud);
  EXPECT_EQ(r.reported[1].cause, SafetyCause::kCloudFresh);
  EXPECT_EQ(r.reported[2].cause, SafetyCause::kNonFiniteCommand);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(r.reported[k].index, k);
  EXPECT_THAT(r.reported[2].Describe(),
              HasSubstr("ok -> fault (non-finite torque command, joint 0"));
}

TEST(SafetyMonitor, TheLogIsBoundedAndKeepsTheNewest) {
  Rig r;
  for (int k = 0; k < 40; ++k) {
    r.Age(1.0);
    r.Tick();
    r.Age(0.0);
    r.Tick();
  }
  const SafetyLog& log = r.Log();
  EXPECT_EQ(log.total, 80u);
  EXPECT_EQ(log.size(), kSafetyLogCapacity);
  EXPECT_EQ(log.at(0).index, 80u - kSafetyLogCapacity);
  EXPECT_EQ(log.back().index, 79u);
  EXPECT_EQ(log.back().cause, SafetyCause::kCloudFresh);
  EXPECT_EQ(r.reported.size(), 80u);
}

// ---- FRI ----

SafetyMonitorConfig FriConfig() {
  auto c = Config3();
  c.watch_fri = true;
  return c;
}

TEST(SafetyMonitor, FriChecksApplyOnlyOnceCommanding) {
  Rig r(FriConfig());
  FriInterfaceStatus starting;
  starting.krc_state = fri::InterfaceState::kMonitor;
  starting.phase = FriClient::Phase::kStarting;
  r.Fri(starting, fri::Quality::kBad);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kOk);
  EXPECT_FALSE(r.Status().fri_armed);
  r.Fri(Commanding(), fri::Quality::kPerfect);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kOk);
  EXPECT_TRUE(r.Status().fri_armed);
}

TEST(SafetyMonitor, FriQualityBelowOkLatchesAFault) {
  Rig r(FriConfig());
  r.Fri(Commanding(), fri::Quality::kPerfect);
  r.Tick();
  r.Fri(Commanding(), fri::Quality::kOk);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kOk);
  r.Fri(Commanding(), fri::Quality::kBad);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kFault);
  EXPECT_EQ(r.Status().cause, SafetyCause::kFriQuality);
  r.Fri(Commanding(), fri::Quality::kPerfect);  // never re-entered by itself
  for (int k = 0; k < 5; ++k) r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kFault);
  r.Reset(1);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kOk);
}

TEST(SafetyMonitor, UnrequestedDropToMonitorLatchesAFault) {
  Rig r(FriConfig());
  r.Fri(Commanding(), fri::Quality::kPerfect);
  r.Tick();
  auto dropped = Commanding();
  dropped.krc_state = fri::InterfaceState::kMonitor;
  dropped.commanding = false;  // the KRC left CMD, the PC still requests it
  r.Fri(dropped, fri::Quality::kPerfect);
  EXPECT_EQ(r.Out(), r.Hold(V3(0, 0, 0)));
  r.Tick();
  EXPECT_EQ(r.Status().cause, SafetyCause::kFriLeftCommand);
  // FriRobot's own latched verdict says the same.
  Rig r2(FriConfig());
  r2.Fri(Commanding(), fri::Quality::kPerfect);
  r2.Tick();
  auto faulted = dropped;
  faulted.phase = FriClient::Phase::kFault;
  faulted.fault = FriRobotFault::kUnrequestedMonitor;
  r2.Fri(faulted, fri::Quality::kPerfect);
  r2.Tick();
  EXPECT_EQ(r2.Status().cause, SafetyCause::kFriLeftCommand);
}

TEST(SafetyMonitor, FriRobotFaultLatchesAFault) {
  Rig r(FriConfig());
  r.Fri(Commanding(), fri::Quality::kPerfect);
  r.Tick();
  auto s = Commanding();
  s.fault = FriRobotFault::kTimeout;
  s.phase = FriClient::Phase::kFault;
  s.commanding = false;
  r.Fri(s, fri::Quality::kPerfect);
  r.Tick();
  EXPECT_EQ(r.Status().cause, SafetyCause::kFriFault);
  EXPECT_EQ(r.Status().value, static_cast<double>(FriRobotFault::kTimeout));
}

TEST(SafetyMonitor, RequestedStopDisarmsTheFriChecks) {
  Rig r(FriConfig());
  r.Fri(Commanding(), fri::Quality::kPerfect);
  r.Tick();
  FriInterfaceStatus stopped;  // the PC withdrew its request: MON, no fault
  stopped.krc_state = fri::InterfaceState::kMonitor;
  stopped.phase = FriClient::Phase::kMonitor;
  r.Fri(stopped, fri::Quality::kBad);
  r.Tick();
  EXPECT_EQ(r.Mode(), SafetyMode::kOk);
  EXPECT_FALSE(r.Status().fri_armed);
}

// ---- properties ----

rc::Gen<double> AnyValue(double scale) {
  return rc::gen::weightedOneOf<double>(
      {{6,
        rc::gen::map(rc::gen::inRange(-1000, 1001), [scale](int k) { return scale * k / 1000.0; })},
       {1, rc::gen::element(kNan, kInf, -kInf, 1e300, -1e300, 0.0)},
       {1, rc::gen::arbitrary<double>()}});
}

struct Inputs {
  Eigen::VectorXd tau, q, v;
  double age = 0, reset = 0;
};

rc::Gen<Inputs> AnyInputs() {
  return rc::gen::exec([] {
    Inputs in;
    in.tau = V3(*AnyValue(40), *AnyValue(40), *AnyValue(40));
    in.q = V3(*AnyValue(1.2), *AnyValue(1.2), *AnyValue(1.2));
    in.v = V3(*AnyValue(2.5), *AnyValue(2.5), *AnyValue(2.5));
    in.age =
        *rc::gen::weightedOneOf<double>({{4, rc::gen::element(0.0, 0.05, 0.2)}, {1, AnyValue(1)}});
    in.reset = *rc::gen::element(0.0, 1.0);
    return in;
  });
}

void Apply(Rig& r, const Inputs& in) {
  r.Set(in.tau, in.q, in.v);
  r.Age(in.age);
  r.Reset(in.reset);
}

bool Bounded(const Rig& r, const Eigen::VectorXd& out) {
  for (int i = 0; i < out.size(); ++i) {
    if (!std::isfinite(out[i]) || std::abs(out[i]) > r.m->config().effort_limit[i]) return false;
  }
  return true;
}

RC_GTEST_PROP(SafetyMonitor, OutputIsAlwaysFiniteAndWithinTheClamp, ()) {
  Rig r;
  const auto steps =
      *rc::gen::container<std::vector<Inputs>>(*rc::gen::inRange(1, 12), AnyInputs());
  for (const auto& in : steps) {
    Apply(r, in);
    RC_ASSERT(Bounded(r, r.Out()));  // before the update sees them
    r.Tick();
    RC_ASSERT(Bounded(r, r.Out()));
    const double mode = r.ModeOutput();
    RC_ASSERT(mode == 0.0 || mode == 1.0 || mode == 2.0);
    const double freeze = r.Freeze();
    RC_ASSERT(freeze == 0.0 || freeze == 1.0);
  }
}

RC_GTEST_PROP(SafetyMonitor, OutputPassesTheClampedCommandExactlyWhenEverythingIsSound, ()) {
  Rig r;
  const auto steps =
      *rc::gen::container<std::vector<Inputs>>(*rc::gen::inRange(1, 12), AnyInputs());
  for (const auto& in : steps) {
    Apply(r, in);
    r.Tick();
    const auto out = r.Out();
    if (r.Mode() == SafetyMode::kOk &&
        r.m->Inspect(r.sim->get_context()).cause == SafetyCause::kNone) {
      for (int i = 0; i < 3; ++i) {
        const double e = r.m->config().effort_limit[i];
        RC_ASSERT(out[i] == std::clamp(in.tau[i], -e, e));
      }
    } else {
      RC_ASSERT(out == r.Hold(in.v));
    }
  }
}

RC_GTEST_PROP(SafetyMonitor, ALatchedFaultNeverClearsWithoutAReset, ()) {
  Rig r;
  // Latch a fault of a random kind.
  const int kind = *rc::gen::inRange(0, 4);
  if (kind == 0) r.Torque(V3(kNan, 0, 0));
  if (kind == 1) r.Q(V3(0, 0, 0.99));
  if (kind == 2) r.Vel(V3(0, 1.9, 0));
  if (kind == 3) r.Q(V3(kInf, 0, 0));
  // The reset level is random but constant: no rising edge after the first update.
  const double level = *rc::gen::element(0.0, 1.0);
  r.Reset(level);
  r.Tick();
  RC_ASSERT(r.Mode() == SafetyMode::kFault);
  const auto steps =
      *rc::gen::container<std::vector<Inputs>>(*rc::gen::inRange(1, 15), AnyInputs());
  for (auto in : steps) {
    in.reset = level;
    Apply(r, in);
    r.Tick();
    RC_ASSERT(r.Mode() == SafetyMode::kFault);
    RC_ASSERT(r.Out() == r.Hold(in.v));
    RC_ASSERT(r.Freeze() == 1.0);
  }
  RC_ASSERT(r.Log().total == 1u);
}

RC_GTEST_PROP(SafetyMonitor, EachTransitionIsLoggedOnceWithItsCause, ()) {
  Rig r;
  const auto steps =
      *rc::gen::container<std::vector<Inputs>>(*rc::gen::inRange(1, 25), AnyInputs());
  SafetyMode before = r.Mode();
  std::uint64_t total_before = 0;
  for (const auto& in : steps) {
    Apply(r, in);
    r.Tick();
    const SafetyLog& log = r.Log();
    const std::uint64_t added = log.total - total_before;
    // At most two per update (a reset and an immediate re-fault); one per change of mode.
    RC_ASSERT(added <= 2u);
    if (r.Mode() != before) RC_ASSERT(added >= 1u);
    if (r.Mode() == before) RC_ASSERT(added == 0u || added == 2u);
    for (std::uint64_t k = total_before; k < log.total; ++k) {
      const SafetyTransition& t = log.at(static_cast<std::size_t>(k - (log.total - log.size())));
      RC_ASSERT(t.index == k);
      RC_ASSERT(t.from != t.to);
      RC_ASSERT(t.time == r.sim->get_context().get_time());  // this update
      switch (t.to) {
        case SafetyMode::kFault:
          RC_ASSERT(IsLatching(t.cause));
          break;
        case SafetyMode::kSafeHold:
          RC_ASSERT(t.cause == SafetyCause::kStaleCloud);
          break;
        case SafetyMode::kOk:
          RC_ASSERT(t.cause == SafetyCause::kCloudFresh || t.cause == SafetyCause::kReset);
          RC_ASSERT((t.cause == SafetyCause::kReset) == (t.from == SafetyMode::kFault));
          break;
      }
    }
    before = r.Mode();
    total_before = log.total;
  }
  // The log is a chain ending in the present mode, and the callback saw each entry once.
  const SafetyLog& log = r.Log();
  for (std::size_t k = 1; k < log.size(); ++k) RC_ASSERT(log.at(k - 1).to == log.at(k).from);
  if (log.size() > 0) RC_ASSERT(log.back().to == r.Mode());
  RC_ASSERT(log.total == r.Status().transitions);
  RC_ASSERT(r.reported.size() == log.total);
  for (std::size_t k = 0; k < r.reported.size(); ++k) RC_ASSERT(r.reported[k].index == k);
}

}  // namespace
}  // namespace dac::hardware
