// RobotSystem, the robot's ports declared once: MultibodyPlant and FriRobot have the same ports
// (names, order, sizes, types) through the same accessors, and no direct feedthrough; the base
// rejects prerequisites that would give a robot feedthrough; the plant's outputs agree with one
// another and with the model at every state (a property). The FriRobot is only constructed: its
// socket is a resource opened by a driver's Initialize, which no test here calls.
#include "dac/systems/multibody/robot_system.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <string>
#include <typeinfo>
#include <vector>

#include "dac/hardware/fri/fri_robot.h"
#include "dac/systems/multibody/multibody_plant.h"
#include "dac/systems/multibody/robot_model.h"

namespace dac::multibody {
namespace {

using systems::Context;
using systems::DependencyTicket;

RobotModel Load(const std::string& name) {
  return RobotModel::FromUrdfFile(std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/" +
                                  name + ".urdf");
}

hardware::FriRobotConfig Unopened() {
  hardware::FriRobotConfig c;
  c.bind = hardware::Endpoint::Loopback(0);  // never bound: no driver opens the session
  return c;
}

struct ExpectedPort {
  const char* name;
  int size;  // -1: abstract
  const std::type_info& type;
};

// What every RobotSystem of n joints declares first, in this order.
std::vector<ExpectedPort> Inputs(int n) {
  return {{"torque", n, typeid(Eigen::VectorXd)}, {"tool_force", 3, typeid(Eigen::VectorXd)}};
}
std::vector<ExpectedPort> Outputs(int n) {
  return {{"state", 2 * n, typeid(Eigen::VectorXd)}, {"q", n, typeid(Eigen::VectorXd)},
          {"v", n, typeid(Eigen::VectorXd)},         {"tool_position", 3, typeid(Eigen::VectorXd)},
          {"robot_state", -1, typeid(RobotState)},   {"dynamics", -1, typeid(RobotDynamics)}};
}

void ExpectTheRobotPorts(const RobotSystem& robot, int n) {
  ASSERT_EQ(robot.num_joints(), n);
  ASSERT_GE(robot.num_input_ports(), 2);
  ASSERT_GE(robot.num_output_ports(), 6);
  const auto inputs = Inputs(n);
  for (int i = 0; i < 2; ++i) {
    const systems::InputPort& port = robot.get_input_port(i);
    EXPECT_EQ(port.get_name(), inputs[static_cast<size_t>(i)].name);
    EXPECT_EQ(port.size(), inputs[static_cast<size_t>(i)].size) << port.get_name();
    EXPECT_TRUE(port.type_info() == inputs[static_cast<size_t>(i)].type) << port.get_name();
  }
  const auto outputs = Outputs(n);
  for (int o = 0; o < 6; ++o) {
    const systems::OutputPort& port = robot.get_output_port(o);
    EXPECT_EQ(port.get_name(), outputs[static_cast<size_t>(o)].name);
    EXPECT_EQ(port.size(), outputs[static_cast<size_t>(o)].size) << port.get_name();
    EXPECT_TRUE(port.type_info() == outputs[static_cast<size_t>(o)].type) << port.get_name();
  }
  // The accessors hand out exactly these ports.
  EXPECT_EQ(&robot.get_torque_input_port().port(), &robot.get_input_port(0));
  EXPECT_EQ(&robot.get_tool_force_input_port().port(), &robot.get_input_port(1));
  EXPECT_EQ(&robot.get_state_output_port().port(), &robot.get_output_port(0));
  EXPECT_EQ(&robot.get_positions_output_port().port(), &robot.get_output_port(1));
  EXPECT_EQ(&robot.get_velocities_output_port().port(), &robot.get_output_port(2));
  EXPECT_EQ(&robot.get_tool_position_output_port().port(), &robot.get_output_port(3));
  EXPECT_EQ(&robot.get_robot_state_output_port().port(), &robot.get_output_port(4));
  EXPECT_EQ(&robot.get_dynamics_output_port().port(), &robot.get_output_port(5));
  // No output (its own ones included) depends on an input without delay.
  for (int i = 0; i < robot.num_input_ports(); ++i) {
    for (int o = 0; o < robot.num_output_ports(); ++o) {
      EXPECT_FALSE(robot.HasDirectFeedthrough(i, o))
          << robot.get_input_port(i).get_name() << " -> " << robot.get_output_port(o).get_name();
    }
  }
}

TEST(RobotSystem, MultibodyPlantAndFriRobotHaveTheSamePortsInTheSameOrder) {
  const RobotModel lwr = Load("lwr4plus");
  const MultibodyPlant plant(lwr);
  const hardware::FriRobot fri(lwr, Unopened());
  {
    SCOPED_TRACE("MultibodyPlant");
    ExpectTheRobotPorts(plant, 7);
  }
  {
    SCOPED_TRACE("FriRobot");
    ExpectTheRobotPorts(fri, 7);
  }
  // FriRobot's own ports come after the robot's.
  EXPECT_EQ(fri.get_krc_mass_matrix_output_port().get_index(), 6);
  EXPECT_EQ(fri.get_gravity_compensated_output_port().get_index(), fri.num_output_ports() - 1);
  EXPECT_EQ(plant.num_output_ports(), 6);
  EXPECT_EQ(plant.num_input_ports(), 2);
  EXPECT_EQ(fri.num_input_ports(), 2);
  // Who adds g(q): the plant applies Γ as given, the KRC adds gravity itself.
  EXPECT_FALSE(plant.gravity_compensated_by_robot());
  EXPECT_TRUE(fri.gravity_compensated_by_robot());

  const MultibodyPlant planar(Load("planar3"));
  SCOPED_TRACE("MultibodyPlant, planar3");
  ExpectTheRobotPorts(planar, 3);
}

/// A robot whose outputs are constants of its abstract state, with the prerequisites it is
/// given: for the base's checks.
class ScriptedRobot final : public RobotSystem {
 public:
  explicit ScriptedRobot(const OutputPrerequisites& prerequisites) : RobotSystem(2, prerequisites) {
    DeclareAbstractState(RobotState{Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)});
  }
  bool gravity_compensated_by_robot() const final { return false; }

 private:
  void CalcState(const Context&, Eigen::VectorXd* out) const final { out->setZero(); }
  void CalcPositions(const Context&, Eigen::VectorXd* out) const final { out->setZero(); }
  void CalcVelocities(const Context&, Eigen::VectorXd* out) const final { out->setZero(); }
  void CalcToolPosition(const Context&, Eigen::VectorXd* out) const final { out->setZero(); }
  void CalcRobotState(const Context& c, RobotState* out) const final {
    *out = c.get_abstract_state<RobotState>(0);
  }
  void CalcDynamics(const Context&, RobotDynamics* out) const final { *out = RobotDynamics(2); }
};

RobotSystem::OutputPrerequisites OnTheState() {
  const systems::Prerequisites xa{DependencyTicket::xa()};
  RobotSystem::OutputPrerequisites p;
  p.state = p.positions = p.velocities = p.tool_position = p.robot_state = p.dynamics = xa;
  return p;
}

TEST(RobotSystem, RejectsOutputsThatDependOnAnInputOrOnNothing) {
  EXPECT_NO_THROW(ScriptedRobot{OnTheState()});
  RobotSystem::OutputPrerequisites p = OnTheState();
  p.dynamics = {DependencyTicket::xa(), DependencyTicket::input(0)};  // the torque input
  EXPECT_THAT([&] { ScriptedRobot r(p); },
              ::testing::ThrowsMessage<std::logic_error>(
                  ::testing::AllOf(::testing::HasSubstr("'dynamics'"),
                                   ::testing::HasSubstr("must not depend on its inputs"))));
  p = OnTheState();
  p.positions = systems::Prerequisites::AllSources();  // every source includes the inputs
  EXPECT_THAT([&] { ScriptedRobot r(p); },
              ::testing::ThrowsMessage<std::logic_error>(::testing::HasSubstr("'q'")));
  p = OnTheState();
  p.tool_position = {};  // nothing: never recomputed
  EXPECT_THAT([&] { ScriptedRobot r(p); },
              ::testing::ThrowsMessage<std::logic_error>(::testing::AllOf(
                  ::testing::HasSubstr("'tool_position'"), ::testing::HasSubstr("name nothing"))));
}

// The plant's outputs at a random state of a random model: state = [q; v], q, v and robot_state
// are the state's halves, tool_position and dynamics the model's at (q, v); and after the state
// changes, every output follows (the cache is invalidated by xc).
RC_GTEST_PROP(RobotSystem, ThePlantsOutputsAgreeWithTheStateAndTheModel, ()) {
  static const RobotModel kLwr = Load("lwr4plus");
  static const RobotModel kPlanar = Load("planar3");
  const RobotModel& model = **rc::gen::element(&kLwr, &kPlanar);
  const MultibodyPlant plant(model);
  const RobotSystem& robot = plant;
  const int n = robot.num_joints();
  auto context = robot.CreateDefaultContext();
  auto workspace = model.MakeWorkspace();
  RobotDynamics expected(n);
  for (int round = 0; round < 2; ++round) {
    Eigen::VectorXd q(n), v(n);
    const Eigen::VectorXd lo = model.position_lower_limits(), hi = model.position_upper_limits();
    for (int i = 0; i < n; ++i) {
      const double u = *rc::gen::inRange(0, 1001) / 1000.0;
      const double a = std::isfinite(lo[i]) ? lo[i] : -3.0, b = std::isfinite(hi[i]) ? hi[i] : 3.0;
      q[i] = a + u * (b - a);
      v[i] = (*rc::gen::inRange(-2000, 2001)) / 1000.0;
    }
    plant.SetPositions(context.get(), q);
    plant.SetVelocities(context.get(), v);

    const Eigen::VectorXd& state = robot.get_state_output_port().Eval(*context);
    RC_ASSERT(state.size() == 2 * n);
    RC_ASSERT(state.head(n) == q);
    RC_ASSERT(state.tail(n) == v);
    RC_ASSERT(robot.get_positions_output_port().Eval(*context) == q);
    RC_ASSERT(robot.get_velocities_output_port().Eval(*context) == v);
    const RobotState& rs = robot.get_robot_state_output_port().Eval(*context);
    RC_ASSERT(rs.q == q);
    RC_ASSERT(rs.v == v);

    model.ComputeDynamics(workspace, q, v, expected);
    const RobotDynamics& d = robot.get_dynamics_output_port().Eval(*context);
    RC_ASSERT((d.mass_matrix - expected.mass_matrix).norm() <=
              1e-12 * (1 + expected.mass_matrix.norm()));
    RC_ASSERT((d.coriolis - expected.coriolis).norm() <= 1e-12 * (1 + expected.coriolis.norm()));
    RC_ASSERT((d.gravity - expected.gravity).norm() <= 1e-12 * (1 + expected.gravity.norm()));
    const Eigen::VectorXd& x = robot.get_tool_position_output_port().Eval(*context);
    RC_ASSERT((x - d.tool_position).norm() <= 1e-12);
    RC_ASSERT((x - model.StationPosition(workspace, q, model.tool())).norm() <= 1e-12);
  }
}

}  // namespace
}  // namespace dac::multibody
