// PostureTask: ports and sizes as the header lists them, the output is PostureTaskLaw's on random
// states and gains (J = I, J̇q̇ = 0, ẍ_ref = Kp (q_des − q) − Kd q̇), the output follows its inputs
// (cache invalidation), and bad arguments / missing or ill-sized inputs name what is at fault.
#include "dac/systems/control/posture_task.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "block_test_support.h"
#include "control_test_support.h"

namespace dac::control {
namespace {

using multibody::RobotState;

TEST(PostureTask, PortsAndSizesAreAsDocumented) {
  PostureTask block(7, PostureTaskLaw::Parameters{.kp = 0.0, .kd = 5.0}, "hold");
  ASSERT_EQ(block.num_input_ports(), 2);
  ASSERT_EQ(block.num_output_ports(), 1);
  EXPECT_EQ(block.get_robot_state_input_port().get_name(), "robot_state");
  EXPECT_EQ(block.get_robot_state_input_port()->get_data_type(), systems::PortDataType::kAbstract);
  EXPECT_EQ(block.get_q_desired_input_port().get_name(), "q_desired");
  EXPECT_EQ(block.get_q_desired_input_port().size(), 7);
  EXPECT_EQ(block.get_task_output_port().get_name(), "task");
  EXPECT_EQ(block.law().num_joints(), 7);
  EXPECT_EQ(block.law().parameters().kd, 5.0);

  auto context = block.CreateDefaultContext();
  block.get_robot_state_input_port().FixValue(
      context.get(), RobotState{Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)});
  block.get_q_desired_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(7));
  const auto& task = block.get_task_output_port().Eval(*context);
  EXPECT_EQ(task.name, "hold");
  EXPECT_EQ(task.dimension(), 7);
  EXPECT_EQ(task.num_joints(), 7);
  EXPECT_TRUE(task.active);
}

RC_GTEST_PROP(PostureTask, OutputIsTheLawOnRandomStatesAndGains, ()) {
  const int n = *rc::gen::inRange(1, 9);
  const PostureTaskLaw::Parameters gains{.kp = *rc::gen::inRange(0, 1000) * 0.5,
                                         .kd = *rc::gen::inRange(0, 100) * 0.5};
  const RobotState state{test::RandomVector(n) * 3.0, test::RandomVector(n) * 2.0};
  const Eigen::VectorXd q_des = test::RandomVector(n) * 3.0;

  PostureTask block(n, gains);
  auto context = block.CreateDefaultContext();
  block.get_robot_state_input_port().FixValue(context.get(), state);
  block.get_q_desired_input_port().FixValue(context.get(), q_des);
  const auto& task = block.get_task_output_port().Eval(*context);

  const PostureTaskLaw law(n, gains);
  TaskSpec expected = law.MakeTaskSpec();
  law.Compute(state, q_des, &expected);
  RC_ASSERT(task.name == "posture");
  RC_ASSERT(task.active);
  RC_ASSERT(task.jacobian == expected.jacobian);
  RC_ASSERT(task.bias_acceleration == expected.bias_acceleration);
  RC_ASSERT(task.reference_acceleration == expected.reference_acceleration);
  // And the law is what the header says, eq. (20)/(21): J_p = I, J̇_p q̇ = 0, PD in joint space.
  RC_ASSERT(task.jacobian.isIdentity(0.0));
  RC_ASSERT(task.bias_acceleration.isZero(0.0));
  const Eigen::VectorXd pd = gains.kp * (q_des - state.q) - gains.kd * state.v;
  RC_ASSERT((task.reference_acceleration - pd).norm() <= 1e-12 * (1.0 + pd.norm()));
}

TEST(PostureTask, OutputFollowsNewInputs) {
  PostureTask block(3, PostureTaskLaw::Parameters{.kp = 2.0, .kd = 1.0});
  auto context = block.CreateDefaultContext();
  RobotState state{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d::Zero()};
  block.get_robot_state_input_port().FixValue(context.get(), state);
  block.get_q_desired_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(3));
  EXPECT_TRUE(block.get_task_output_port().Eval(*context).reference_acceleration.isApprox(
      Eigen::Vector3d(-0.2, -0.4, -0.6)));
  state.v = Eigen::Vector3d(1.0, 0.0, -1.0);
  block.get_robot_state_input_port().FixValue(context.get(), state);
  EXPECT_TRUE(block.get_task_output_port().Eval(*context).reference_acceleration.isApprox(
      Eigen::Vector3d(-1.2, -0.4, 0.4)));
  block.get_q_desired_input_port().FixValue(context.get(), Eigen::VectorXd::Ones(3));
  EXPECT_TRUE(block.get_task_output_port().Eval(*context).reference_acceleration.isApprox(
      Eigen::Vector3d(0.8, 1.6, 2.4)));
}

TEST(PostureTask, PureDampingIgnoresTheDesiredPosture) {
  // Kp = 0, the LWR run (§IV.B): q_desired must be there but its value does not matter.
  PostureTask block(4, PostureTaskLaw::Parameters{.kp = 0.0, .kd = 3.0});
  auto context = block.CreateDefaultContext();
  const RobotState state{Eigen::Vector4d(1, 2, 3, 4), Eigen::Vector4d(0.5, -0.5, 1.0, 0.0)};
  block.get_robot_state_input_port().FixValue(context.get(), state);
  block.get_q_desired_input_port().FixValue(context.get(), Eigen::VectorXd::Constant(4, 9.0));
  const Eigen::VectorXd a = block.get_task_output_port().Eval(*context).reference_acceleration;
  block.get_q_desired_input_port().FixValue(context.get(), Eigen::VectorXd::Constant(4, -9.0));
  const Eigen::VectorXd b = block.get_task_output_port().Eval(*context).reference_acceleration;
  EXPECT_EQ(a, b);
  EXPECT_TRUE(a.isApprox(-3.0 * state.v));
}

TEST(PostureTask, BadConstructionArgumentsNameTheArgument) {
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { PostureTask(0, PostureTaskLaw::Parameters{}); }, {"num_joints", "0"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { PostureTask(3, PostureTaskLaw::Parameters{.kp = -1.0, .kd = 0.0}); }, {"kp"});
  test::ExpectThrowNaming<std::invalid_argument>(
      [] { PostureTask(3, PostureTaskLaw::Parameters{.kp = 0.0, .kd = std::nan("")}); }, {"kd"});
}

TEST(PostureTask, MissingAndIllSizedInputsNameThePort) {
  PostureTask block(3, PostureTaskLaw::Parameters{.kp = 1.0, .kd = 1.0});
  block.set_name("posture_block");
  auto context = block.CreateDefaultContext();
  block.get_robot_state_input_port().FixValue(
      context.get(), RobotState{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)});
  // q_desired neither connected nor fixed.
  test::ExpectThrowNaming<std::logic_error>([&] { block.get_task_output_port().Eval(*context); },
                                            {"q_desired", "posture_block"});
  // A q_desired of the wrong size is refused when fixed.
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_q_desired_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(4)); },
      {"q_desired", "3", "4"});
  // A robot state for another robot: the law names the sizes.
  block.get_q_desired_input_port().FixValue(context.get(), Eigen::VectorXd::Zero(3));
  block.get_robot_state_input_port().FixValue(
      context.get(), RobotState{Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)});
  test::ExpectThrowNaming<std::invalid_argument>(
      [&] { block.get_task_output_port().Eval(*context); }, {"PostureTaskLaw", "size 3", "got 7"});
  // A robot state of the wrong type is refused when fixed.
  test::ExpectThrowNaming<std::logic_error>(
      [&] {
        block.get_robot_state_input_port().port().FixValue(context.get(), Eigen::VectorXd::Zero(3));
      },
      {"robot_state"});
}

}  // namespace
}  // namespace dac::control
