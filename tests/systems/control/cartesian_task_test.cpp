// CartesianTask: ports and sizes as the header lists them (d = number of selected axes; no target
// input with CartesianTargetSource::kToolPoint), the output is CartesianTaskLaw's on random
// dynamics, targets, gains and axis subsets (J_c = S J, J̇_c q̇ = S J̇q̇, ẍ_ref = S(ẍ_des +
// Kp(x_des − x) + Kd(ẋ_des − ẋ))), with the tool point as target for kToolPoint (ẍ_ref = −Kd S ẋ),
// zero gains leave the tool free, and bad arguments / missing or ill-sized inputs name what is at
// fault.
#include "dac/systems/control/cartesian_task.h"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "block_test_support.h"
#include "control_test_support.h"

namespace dac::control {
namespace {

using multibody::RobotDynamics;

Eigen::VectorXd Target(const Eigen::Vector3d& x, const Eigen::Vector3d& v,
                       const Eigen::Vector3d& a) {
  Eigen::VectorXd t(9);
  t << x, v, a;
  return t;
}

TEST(CartesianTask, PortsAndSizesAreAsDocumented) {
  CartesianTask block(7, CartesianTaskLaw::Parameters{}, "tool");
  ASSERT_EQ(block.num_input_ports(), 2);
  ASSERT_EQ(block.num_output_ports(), 1);
  EXPECT_EQ(block.get_dynamics_input_port().get_name(), "dynamics");
  EXPECT_EQ(block.get_dynamics_input_port()->get_data_type(), systems::PortDataType::kAbstract);
  EXPECT_EQ(block.get_target_input_port().get_name(), "target");
  EXPECT_EQ(block.get_target_input_port().size(), 9);
  EXPECT_EQ(block.get_task_output_port().get_name(), "task");
  EXPECT_EQ(block.dimension(), 3);
  EXPECT_EQ(
      CartesianTask(3, CartesianTaskLaw::Parameters{.axes = {true, false, false}}).dimension(), 1);
  EXPECT_EQ(CartesianTask(3, CartesianTaskLaw::Parameters{.axes = {false, true, true}}).dimension(),
            2);

  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(7));
  block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(9));
  const auto& task = block.get_task_output_port().Eval(*context);
  EXPECT_EQ(task.name, "tool");
  EXPECT_EQ(task.dimension(), 3);
  EXPECT_EQ(task.num_joints(), 7);
  EXPECT_TRUE(task.active);

  // kToolPoint: the dynamics are the only input; asking for the target names the option.
  CartesianTask tool_point(7, CartesianTaskLaw::Parameters{}, "free",
                           CartesianTargetSource::kToolPoint);
  tool_point.set_name("free_task");
  ASSERT_EQ(tool_point.num_input_ports(), 1);
  EXPECT_EQ(tool_point.get_input_port(0).get_name(), "dynamics");
  test::ExpectThrowNaming<std::logic_error>([&] { tool_point.get_target_input_port(); },
                                            {"free_task", "target", "kToolPoint"});
  auto c2 = tool_point.CreateDefaultContext();
  tool_point.get_dynamics_input_port().FixValue(c2.get(), RobotDynamics(7));
  EXPECT_EQ(tool_point.get_task_output_port().Eval(*c2).name, "free");
}

RC_GTEST_PROP(CartesianTask, ToolPointTargetIsTheLawWithTheToolAsTarget, ()) {
  const int n = *rc::gen::inRange(1, 9);
  const CartesianTaskLaw::Parameters gains{.kp = *rc::gen::inRange(0, 1000) * 0.5,
                                           .kd = *rc::gen::inRange(0, 100) * 0.5};
  RobotDynamics d = test::RandomDynamics(n);
  d.tool_position = test::RandomVector(3);
  d.tool_velocity = test::RandomVector(3);
  CartesianTask block(n, gains, "cartesian", CartesianTargetSource::kToolPoint);
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), d);
  const TaskSpec& task = block.get_task_output_port().Eval(*context);
  const CartesianTaskLaw law(n, gains);
  TaskSpec expected = law.MakeTaskSpec();
  law.Compute(d, TargetAtToolPoint(d.tool_position), &expected);
  RC_ASSERT(task.jacobian == expected.jacobian);
  RC_ASSERT(task.bias_acceleration == expected.bias_acceleration);
  RC_ASSERT(task.reference_acceleration == expected.reference_acceleration);
  // x_des = x, ẋ_des = ẍ_des = 0: Kp has no effect and Kd damps the tool.
  const Eigen::Vector3d damping = -gains.kd * d.tool_velocity;
  RC_ASSERT((task.reference_acceleration - damping).norm() <= 1e-12 * (1 + damping.norm()));
}

RC_GTEST_PROP(CartesianTask, OutputIsTheLawOnRandomInputs, ()) {
  const int n = *rc::gen::inRange(1, 9);
  std::array<bool, 3> axes{};
  do {
    axes = {*rc::gen::arbitrary<bool>(), *rc::gen::arbitrary<bool>(), *rc::gen::arbitrary<bool>()};
  } while (!axes[0] && !axes[1] && !axes[2]);
  const CartesianTaskLaw::Parameters gains{
      .kp = *rc::gen::inRange(0, 1000) * 0.5, .kd = *rc::gen::inRange(0, 100) * 0.5, .axes = axes};
  RobotDynamics d = test::RandomDynamics(n);
  d.tool_position = test::RandomVector(3);
  d.tool_velocity = test::RandomVector(3);
  const Eigen::Vector3d xd = test::RandomVector(3), vd = test::RandomVector(3),
                        ad = test::RandomVector(3);

  CartesianTask block(n, gains);
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), d);
  block.get_target_input_port().FixValue(context.get(), Target(xd, vd, ad));
  const auto& task = block.get_task_output_port().Eval(*context);

  const CartesianTaskLaw law(n, gains);
  TaskSpec expected = law.MakeTaskSpec();
  law.Compute(d, CartesianTarget{xd, vd, ad}, &expected);
  RC_ASSERT(task.active);
  RC_ASSERT(task.dimension() == law.dimension());
  RC_ASSERT(task.jacobian == expected.jacobian);
  RC_ASSERT(task.bias_acceleration == expected.bias_acceleration);
  RC_ASSERT(task.reference_acceleration == expected.reference_acceleration);
  // And the law is the header's formula, row by selected axis (x, y, z order).
  const Eigen::Vector3d ref =
      ad + gains.kp * (xd - d.tool_position) + gains.kd * (vd - d.tool_velocity);
  int row = 0;
  for (int axis = 0; axis < 3; ++axis) {
    if (!axes[static_cast<size_t>(axis)]) continue;
    RC_ASSERT(task.jacobian.row(row) == d.tool_jacobian.row(axis));
    RC_ASSERT(task.bias_acceleration(row) == d.tool_bias_acceleration(axis));
    RC_ASSERT(std::abs(task.reference_acceleration(row) - ref(axis)) <= 1e-12 * (1 + ref.norm()));
    ++row;
  }
}

TEST(CartesianTask, ZeroGainsAndNoFeedForwardLeaveTheToolFree) {
  // The hands-on run (§IV.B): whatever the tool's position and velocity, ẍ_ref = 0.
  CartesianTask block(7, CartesianTaskLaw::Parameters{});
  auto context = block.CreateDefaultContext();
  RobotDynamics d(7);
  d.tool_position = Eigen::Vector3d(0.4, -0.2, 0.5);
  d.tool_velocity = Eigen::Vector3d(0.3, 0.1, -0.2);
  block.get_dynamics_input_port().FixValue(context.get(), d);
  block.get_target_input_port().FixValue(
      context.get(),
      Target(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-1, 0, 1), Eigen::Vector3d::Zero()));
  EXPECT_TRUE(block.get_task_output_port().Eval(*context).reference_acceleration.isZero(0));
}

TEST(CartesianTask, OutputFollowsNewInputs) {
  CartesianTask block(
      2, CartesianTaskLaw::Parameters{.kp = 10.0, .kd = 0.0, .axes = {true, false, false}});
  auto context = block.CreateDefaultContext();
  RobotDynamics d(2);
  d.tool_position = Eigen::Vector3d(0.1, 0.0, 0.0);
  block.get_dynamics_input_port().FixValue(context.get(), d);
  block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(9));
  EXPECT_DOUBLE_EQ(block.get_task_output_port().Eval(*context).reference_acceleration(0), -1.0);
  d.tool_position.x() = -0.3;
  block.get_dynamics_input_port().FixValue(context.get(), d);
  EXPECT_DOUBLE_EQ(block.get_task_output_port().Eval(*context).reference_acceleration(0), 3.0);
  block.get_target_input_port().FixValue(
      context.get(),
      Target(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 0, 0)));
  EXPECT_DOUBLE_EQ(block.get_task_output_port().Eval(*context).reference_acceleration(0), 5.0);
}

TEST(CartesianTask, BadConstructionArgumentsNameTheArgument) {
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { CartesianTask(0, CartesianTaskLaw::Parameters{}); }, {"num_joints", "0"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { CartesianTask(3, CartesianTaskLaw::Parameters{.kp = -2.0}); }, {"kp"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] {
        CartesianTask(3,
                      CartesianTaskLaw::Parameters{.kd = std::numeric_limits<double>::infinity()});
      },
      {"kd"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] {
        CartesianTask(3, CartesianTaskLaw::Parameters{.axes = {false, false, false}});
      },
      {"axes"});
}

TEST(CartesianTask, MissingAndIllSizedInputsNameThePort) {
  CartesianTask block(3, CartesianTaskLaw::Parameters{});
  block.set_name("tool_task");
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(3));
  test::ExpectThrowNaming<std::logic_error>([&] { block.get_task_output_port().Eval(*context); },
                                            {"target", "tool_task"});
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(6)); },
      {"target", "9", "6"});
  block.get_target_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(9));
  block.get_dynamics_input_port().FixValue(context.get(), RobotDynamics(7));
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { block.get_task_output_port().Eval(*context); },
      {"CartesianTaskLaw", "3x7", "3 joints"});
  CartesianTask unfed(3, CartesianTaskLaw::Parameters{});
  unfed.set_name("unfed");
  auto c2 = unfed.CreateDefaultContext();
  unfed.get_target_input_port().FixValue(c2.get(), Eigen::VectorXd::Zero(9));
  test::ExpectThrowNaming<std::logic_error>([&] { unfed.get_task_output_port().Eval(*c2); },
                                            {"dynamics", "unfed"});
}

}  // namespace
}  // namespace dac::control
