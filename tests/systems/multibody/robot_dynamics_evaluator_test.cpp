// RobotDynamicsEvaluator: its output equals RobotModel::ComputeDynamics and a plant's "dynamics"
// output, the Coriolis switch, feedthrough, errors, and allocation-free evaluation. This binary
// counts heap allocations (allocation_counter.h: a counter, not a mock).
#include "dac/systems/multibody/robot_dynamics_evaluator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "allocation_counter.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/multibody/multibody_plant.h"

namespace dac::multibody {
namespace {

using systems::Context;
using testing::HasSubstr;
using testing::ThrowsMessage;

RobotModel Lwr() {
  return RobotModel::FromUrdfFile(std::string(DAC_SOURCE_DIR) +
                                  "/systems/multibody/models/lwr4plus.urdf");
}

RobotState RandomState(std::mt19937* rng) {
  std::uniform_real_distribution<double> pos(-2.0, 2.0), vel(-1.5, 1.5);
  RobotState s{Eigen::VectorXd(7), Eigen::VectorXd(7)};
  for (int i = 0; i < 7; ++i) {
    s.q[i] = pos(*rng);
    s.v[i] = vel(*rng);
  }
  return s;
}

void ExpectSame(const RobotDynamics& a, const RobotDynamics& b, bool coriolis = true) {
  EXPECT_TRUE(a.mass_matrix.isApprox(b.mass_matrix, 1e-14));
  if (coriolis) {
    EXPECT_TRUE(a.coriolis.isApprox(b.coriolis, 1e-14));
  }
  EXPECT_TRUE(a.gravity.isApprox(b.gravity, 1e-14));
  EXPECT_TRUE(a.tool_position.isApprox(b.tool_position, 1e-14));
  EXPECT_TRUE(a.tool_velocity.isApprox(b.tool_velocity, 1e-14));
  EXPECT_TRUE(a.tool_jacobian.isApprox(b.tool_jacobian, 1e-14));
  EXPECT_TRUE(a.tool_bias_acceleration.isApprox(b.tool_bias_acceleration, 1e-14));
}

TEST(RobotDynamicsEvaluator, PortsAndFeedthrough) {
  const RobotDynamicsEvaluator evaluator(Lwr());
  ASSERT_EQ(evaluator.num_input_ports(), 1);
  ASSERT_EQ(evaluator.num_output_ports(), 1);
  EXPECT_EQ(evaluator.get_input_port(0).get_name(), "robot_state");
  EXPECT_EQ(evaluator.get_output_port(0).get_name(), "dynamics");
  EXPECT_TRUE(evaluator.get_input_port(0).type_info() == typeid(RobotState));
  EXPECT_TRUE(evaluator.get_output_port(0).type_info() == typeid(RobotDynamics));
  EXPECT_TRUE(evaluator.HasDirectFeedthrough(0, 0));  // a function of the measured state
  EXPECT_EQ(evaluator.num_continuous_states(), 0);
}

TEST(RobotDynamicsEvaluator, OutputEqualsRobotModelComputeDynamics) {
  const RobotModel model = Lwr();
  const RobotDynamicsEvaluator evaluator(model);
  auto context = evaluator.CreateDefaultContext();
  RobotWorkspace ws = model.MakeWorkspace();
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const RobotState s = RandomState(&rng);
    evaluator.get_robot_state_input_port().FixValue(context.get(), s);
    RobotDynamics expected(7);
    model.ComputeDynamics(ws, s.q, s.v, expected);
    ExpectSame(evaluator.get_dynamics_output_port().Eval(*context), expected);
  }
}

TEST(RobotDynamicsEvaluator, CoriolisSwitchZeroesOnlyTheCoriolisTerm) {
  const RobotModel model = Lwr();
  const RobotDynamicsEvaluator evaluator(model, {.compute_coriolis = false});
  EXPECT_FALSE(evaluator.options().compute_coriolis);
  auto context = evaluator.CreateDefaultContext();
  std::mt19937 rng(6);
  const RobotState s = RandomState(&rng);
  evaluator.get_robot_state_input_port().FixValue(context.get(), s);
  RobotWorkspace ws = model.MakeWorkspace();
  RobotDynamics expected(7);
  model.ComputeDynamics(ws, s.q, s.v, expected);
  ASSERT_GT(expected.coriolis.norm(), 1e-3);
  const auto& d = evaluator.get_dynamics_output_port().Eval(*context);
  EXPECT_EQ(d.coriolis, Eigen::VectorXd::Zero(7));
  ExpectSame(d, expected, false);
}

// Fed the plant's "robot_state", the evaluator reproduces the plant's "dynamics" output: the
// hardware diagram (FRI → evaluator) sees the same quantities as the simulated one.
TEST(RobotDynamicsEvaluator, MatchesThePlantsDynamicsOutput) {
  systems::DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<MultibodyPlant>("plant", Lwr());
  auto* evaluator = builder.AddNamedSystem<RobotDynamicsEvaluator>("evaluator", Lwr());
  builder.Connect(plant->get_robot_state_output_port(), evaluator->get_robot_state_input_port());
  builder.FixInput(plant->get_torque_input_port(), Eigen::VectorXd::Zero(7));
  builder.FixInput(plant->get_tool_force_input_port(), Eigen::VectorXd::Zero(3));
  auto diagram = builder.Build("pair");
  auto root = diagram->CreateDefaultContext();
  std::mt19937 rng(8);
  for (int trial = 0; trial < 3; ++trial) {
    const RobotState s = RandomState(&rng);
    plant->SetPositions(root.get(), s.q);
    plant->SetVelocities(root.get(), s.v);
    ExpectSame(evaluator->get_dynamics_output_port().Eval(evaluator->GetMyContextFromRoot(*root)),
               plant->get_dynamics_output_port().Eval(plant->GetMyContextFromRoot(*root)));
  }
}

TEST(RobotDynamicsEvaluator, BadRobotStateIsNamed) {
  const RobotDynamicsEvaluator evaluator(Lwr());
  auto context = evaluator.CreateDefaultContext();
  evaluator.get_robot_state_input_port().FixValue(
      context.get(), RobotState{Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(7)});
  EXPECT_THAT([&] { evaluator.get_dynamics_output_port().Eval(*context); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("input robot_state has sizes q 6, v 7; model 'lwr4plus' has 7")));
  RobotState nan{Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)};
  nan.v[2] = std::numeric_limits<double>::quiet_NaN();
  evaluator.get_robot_state_input_port().FixValue(context.get(), nan);
  EXPECT_THAT([&] { evaluator.get_dynamics_output_port().Eval(*context); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("is not finite")));
}

TEST(RobotDynamicsEvaluator, EvaluationAllocatesNothingAfterWarmUp) {
  // The robot state comes from a plant upstream; changing the plant's state invalidates the
  // evaluator's output through its input dependency.
  systems::DiagramBuilder builder;
  auto* plant = builder.AddNamedSystem<MultibodyPlant>("plant", Lwr());
  auto* evaluator = builder.AddNamedSystem<RobotDynamicsEvaluator>("evaluator", Lwr());
  builder.Connect(plant->get_robot_state_output_port(), evaluator->get_robot_state_input_port());
  builder.FixInput(plant->get_torque_input_port(), Eigen::VectorXd::Zero(7));
  builder.FixInput(plant->get_tool_force_input_port(), Eigen::VectorXd::Zero(3));
  auto diagram = builder.Build("pair");
  auto root = diagram->CreateDefaultContext();
  Context& plant_context = plant->GetMyMutableContextFromRoot(root.get());
  const Context& evaluator_context = evaluator->GetMyContextFromRoot(*root);
  auto update_and_eval = [&](int k) {
    plant_context.get_mutable_continuous_state().setConstant(0.01 * k);
    return evaluator->get_dynamics_output_port().Eval(evaluator_context).mass_matrix(6, 6);
  };
  double sink = update_and_eval(0);
  const long allocations = test::CountAllocations([&] {
    for (int k = 1; k <= 200; ++k) sink += update_and_eval(k);
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(
      evaluator->get_dynamics_output_port().Eval(evaluator_context).tool_velocity,
      plant->get_dynamics_output_port().Eval(plant->GetMyContextFromRoot(*root)).tool_velocity);
}

}  // namespace
}  // namespace dac::multibody
