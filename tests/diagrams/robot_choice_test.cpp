// Every scenario builder of diagrams/ run with each robot that fits it, through RobotChoice (the
// builders wire the robot through multibody::RobotSystem's accessors):
//   planar_unknown_motion, planar_known_motion  the MultibodyPlant only: their arm has 3 joints
//                                               and FRI drives 7, so FriRobot is refused (checked)
//   lwr_phantom, lwr_phantom_deploy             the MultibodyPlant (simulated) and FriRobot
//                                               against an emulated KRC (KrcEmulator in a thread,
//                                               loopback UDP)
// Each run is short (0.05 s simulated with the plant, 0.25 s of 5 ms FRI cycles with FriRobot):
// it shows the wiring runs, not the experiment's figures. The long runs are elsewhere:
// tests/examples/experiments_test.cpp runs the example executables (the plant), and
// tests/examples/lwr_deploy_test.cpp (label hil) runs dac_lwr_deploy with FriRobot against
// dac_krc_emulator and its simulated twin.
#include "dac/diagrams/robot_choice.h"
#include "dac/diagrams/package_data.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "dac/diagrams/lwr_phantom.h"
#include "dac/diagrams/lwr_phantom_deploy.h"
#include "dac/diagrams/planar_known_motion.h"
#include "dac/diagrams/planar_unknown_motion.h"
#include "dac/hardware/fri/krc_emulator.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/analysis/simulator_config.h"
#include "dac/systems/constraints/phantom_dynamics.h"
#include "dac/systems/primitives/constant_vector_source.h"

namespace dac::diagrams {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr double kFriCycle = 0.005;  // tests/examples/lwr_deploy_test.cpp: 5 ms on this VM

// FriRobot on loopback, tolerant of a loaded host (a stall is not a KRC timeout).
hardware::FriRobotConfig LoopbackFri() {
  hardware::FriRobotConfig c;
  c.bind = hardware::Endpoint::Loopback(0);
  c.krc = hardware::Endpoint::Loopback(0);
  c.cycle = kFriCycle;
  c.timeout_cycles = 0.5 / kFriCycle;
  c.receive_timeout = 0.1;
  c.startup_timeout = 3.0;
  return c;
}

const systems::System& Robot(const systems::Diagram& diagram) {
  return diagram.GetSubsystemByName("robot");
}

// Simulates `diagram` to `duration` and checks the robot's exported tool position is finite.
void RunBriefly(const systems::Diagram& diagram, double duration) {
  systems::SimulatorConfig config = systems::NonStiffConfig();
  config.progress_bar = false;
  systems::Simulator simulator(diagram, nullptr, config);
  simulator.AdvanceTo(duration);
  EXPECT_DOUBLE_EQ(simulator.get_context().get_time(), duration);
  const Eigen::VectorXd& x = diagram.GetOutputPort("tool_position").Eval(simulator.get_context());
  EXPECT_TRUE(x.allFinite()) << x.transpose();
}

// Runs `diagram` (with its FriRobot named "robot") for `duration` s of FRI cycles against an
// emulated KRC on `model`, starting at `q0`, and checks the link worked both ways.
void RunAgainstEmulatedKrc(const systems::Diagram& diagram, const multibody::RobotModel& model,
                           const Eigen::VectorXd& q0, double duration) {
  const auto& robot = dynamic_cast<const hardware::FriRobot&>(Robot(diagram));
  systems::SimulatorConfig config = systems::NonStiffConfig();
  config.progress_bar = false;
  systems::Simulator simulator(diagram, nullptr, config);
  simulator.Initialize();  // binds the FriRobot's socket
  hardware::KrcEmulatorConfig krc_config;
  krc_config.remote = robot.GetSession(simulator.get_context()).local();
  krc_config.bind = hardware::Endpoint::Loopback(0);
  krc_config.cycle = kFriCycle;
  krc_config.duration = duration + 1.0;
  krc_config.initial_positions = q0;
  krc_config.link.quality_down = 1;  // tolerant of a loaded host
  krc_config.link.quality_bad = 0;
  hardware::KrcEmulator krc(model, krc_config);
  std::thread thread([&krc] { krc.Run(); });
  try {
    simulator.AdvanceTo(duration);
  } catch (...) {
    krc.Stop();
    thread.join();
    throw;
  }
  krc.Stop();
  thread.join();

  const hardware::FriRobotMeasurement& m = robot.GetMeasurement(simulator.get_context());
  EXPECT_TRUE(m.valid);
  EXPECT_EQ(m.status.fault, hardware::FriRobotFault::kNone) << ToString(m.status.fault);
  EXPECT_GT(m.stats.measurements, 0.5 * duration / kFriCycle);
  EXPECT_GT(m.stats.commands_sent, 0u);
  EXPECT_GT(krc.stats().commands_timely + krc.stats().commands_late, 0u);
  const auto& state =
      robot.get_robot_state_output_port().Eval(robot.GetMyContextFromRoot(simulator.get_context()));
  EXPECT_EQ(state.q, m.q);
}

TEST(RobotChoice, PlanarScenariosRunWithThePlant) {
  {
    SCOPED_TRACE("planar_unknown_motion");
    const ExperimentDiagram e = BuildPlanarUnknownMotion(PlanarUnknownMotionConfig::Default());
    EXPECT_NE(dynamic_cast<const multibody::MultibodyPlant*>(&Robot(*e.diagram)), nullptr);
    RunBriefly(*e.diagram, 0.05);
  }
  {
    SCOPED_TRACE("planar_known_motion");
    const ExperimentDiagram e = BuildPlanarKnownMotion(PlanarKnownMotionConfig::Default());
    EXPECT_NE(dynamic_cast<const multibody::MultibodyPlant*>(&Robot(*e.diagram)), nullptr);
    RunBriefly(*e.diagram, 0.05);
  }
}

// The planar arm has 3 joints; FRI 1.x drives the LWR's 7: FriRobot refuses the model.
TEST(RobotChoice, PlanarScenariosRefuseFriRobot) {
  const RobotChoice fri = FriRobotChoice(LoopbackFri());
  const auto refused = ::testing::ThrowsMessage<std::invalid_argument>(
      AllOf(HasSubstr("3 joints"), HasSubstr("FRI 1.x drives 7")));
  EXPECT_THAT([&] { BuildPlanarUnknownMotion(PlanarUnknownMotionConfig::Default(), fri); },
              refused);
  EXPECT_THAT([&] { BuildPlanarKnownMotion(PlanarKnownMotionConfig::Default(), fri); }, refused);
}

TEST(RobotChoice, LwrScenariosRunWithThePlant) {
  {
    SCOPED_TRACE("lwr_phantom");
    const ExperimentDiagram e = BuildLwrPhantom(LwrPhantomConfig::Default());
    EXPECT_NE(dynamic_cast<const multibody::MultibodyPlant*>(&Robot(*e.diagram)), nullptr);
    RunBriefly(*e.diagram, 0.05);
  }
  {
    SCOPED_TRACE("lwr_phantom_deploy");
    LwrPhantomDeployConfig c = LwrPhantomDeployConfig::Default();
    c.fri.cycle = kFriCycle;
    const RobotChoice plant = RobotChoice::SimulatedPlant();
    // The markers at rest: the reference markers of the phantom's template.
    const constraints::PhantomDynamics phantom(c.phantom);
    Eigen::VectorXd markers(3 * phantom.num_markers());
    for (int k = 0; k < phantom.num_markers(); ++k) {
      const Eigen::Vector2d& uv = c.phantom.marker_offsets[static_cast<std::size_t>(k)];
      markers.segment<3>(3 * k) = phantom.RestPoint(uv.x(), uv.y());
    }
    const LwrPhantomDeployDiagram d =
        BuildLwrPhantomDeploy(c, &plant, std::make_unique<systems::ConstantVectorSource>(markers));
    EXPECT_EQ(d.fri_robot, nullptr);
    EXPECT_NE(dynamic_cast<const multibody::MultibodyPlant*>(&Robot(*d.diagram)), nullptr);
    RunBriefly(*d.diagram, 0.05);
  }
}

TEST(RobotChoice, LwrScenariosRunWithFriRobotAgainstAnEmulatedKrc) {
  {
    SCOPED_TRACE("lwr_phantom");
    const LwrPhantomConfig c = LwrPhantomConfig::Default();
    const ExperimentDiagram e = BuildLwrPhantom(c, FriRobotChoice(LoopbackFri()));
    RunAgainstEmulatedKrc(*e.diagram, e.model, c.arm.initial_positions, 0.25);
  }
  {
    SCOPED_TRACE("lwr_phantom_deploy");
    LwrPhantomDeployConfig c = LwrPhantomDeployConfig::Default();
    c.fri = LoopbackFri();
    c.marker_stream.bind = hardware::Endpoint::Loopback(0);      // no sender: a safe hold, no fault
    c.marker_stream.accept_unauthenticated = true;               // (no stream to authenticate)
    const LwrPhantomDeployDiagram d = BuildLwrPhantomDeploy(c);  // FriRobot by default
    ASSERT_NE(d.fri_robot, nullptr);
    RunAgainstEmulatedKrc(*d.diagram, d.model, c.arm.initial_positions, 0.25);
  }
}

TEST(RobotChoice, ARobotOfAnotherSizeIsRejectedNamingItAndBothSizes) {
  RobotChoice planar;
  planar.description = "a planar stand-in";
  planar.make = [](const multibody::RobotModel&, const Eigen::VectorXd&) {
    return std::make_unique<multibody::MultibodyPlant>(
        LoadRobotModel("package://dac/models/planar3.urdf"));
  };
  EXPECT_THAT(
      [&] { BuildLwrPhantom(LwrPhantomConfig::Default(), planar); },
      ::testing::ThrowsMessage<std::invalid_argument>(
          AllOf(HasSubstr("a planar stand-in"), HasSubstr("drives 3 joints"), HasSubstr("has 7"))));
}

}  // namespace
}  // namespace dac::diagrams
