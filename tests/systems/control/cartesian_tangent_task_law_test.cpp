// Properties of CartesianTangentTaskLaw (J_pt of eq. 20): an orthonormal frame aligned with ∇f
// that turns continuously, rows tangent to the level set, a bias that matches a finite
// difference along the motion, and zero gains meaning free motion.
#include "dac/systems/control/cartesian_tangent_task_law.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <Eigen/Geometry>

#include "allocation_counter.h"
#include "control_test_support.h"

namespace dac::control {
namespace {

using test::MovingSphere;
using test::RandomMatrix;
using test::RandomVector;

Eigen::Vector3d RandomDirection() {
  const Eigen::Vector3d v = RandomVector(3);
  RC_PRE(v.norm() > 0.1);
  return v.normalized();
}

TangentFrame RandomFrame() {
  TangentFrame frame;
  RC_ASSERT(CartesianTangentTaskLaw::UpdateFrame(RandomDirection(), 1e-9, &frame));
  return frame;
}

void AssertOrthonormal(const TangentFrame& f, const Eigen::Vector3d& gradient) {
  RC_ASSERT((f.normal - gradient.normalized()).norm() <= 1e-12);
  RC_ASSERT(std::abs(f.tangent1.norm() - 1.0) <= 1e-12);
  RC_ASSERT(std::abs(f.tangent2.norm() - 1.0) <= 1e-12);
  RC_ASSERT(std::abs(f.tangent1.dot(f.normal)) <= 1e-12);
  RC_ASSERT(std::abs(f.tangent2.dot(f.normal)) <= 1e-12);
  RC_ASSERT((f.normal.cross(f.tangent1) - f.tangent2).norm() <= 1e-12);  // right-handed
}

RC_GTEST_PROP(CartesianTangentTaskLaw, FrameIsOrthonormalAndAlignedWithGradient, ()) {
  TangentFrame frame;
  if (*rc::gen::arbitrary<bool>()) frame = RandomFrame();
  const Eigen::Vector3d g = (0.01 + std::abs(RandomVector(1)(0))) * RandomDirection();
  RC_ASSERT(CartesianTangentTaskLaw::UpdateFrame(g, 1e-9, &frame));
  AssertOrthonormal(frame, g);
}

RC_GTEST_PROP(CartesianTangentTaskLaw, FrameTurnsContinuouslyWithTheNormal, ()) {
  TangentFrame frame = RandomFrame();
  const TangentFrame before = frame;
  const double step = 1e-3 * (1 + *rc::gen::inRange(0, 100));
  const Eigen::Vector3d g = (before.normal + step * RandomVector(3)).normalized();
  RC_ASSERT(CartesianTangentTaskLaw::UpdateFrame(g, 1e-9, &frame));
  const double dn = (frame.normal - before.normal).norm();
  RC_ASSERT((frame.tangent1 - before.tangent1).norm() <= 1.01 * dn + 1e-12);
  RC_ASSERT((frame.tangent2 - before.tangent2).norm() <= 2.01 * dn + 1e-12);
}

RC_GTEST_PROP(CartesianTangentTaskLaw, RowsAreTangentProjectionsOfTheToolJacobian, ()) {
  const int n = *rc::gen::inRange(1, 9);
  multibody::RobotDynamics d(n);
  d.tool_jacobian = RandomMatrix(3, n);
  constraints::FieldSample f;
  f.gradient = RandomDirection();
  const CartesianTangentTaskLaw law(n, {});
  TangentFrame frame;
  TaskSpec task = law.MakeTaskSpec();
  RC_ASSERT(law.Compute(f, d, CartesianTarget{}, &frame, &task));
  RC_ASSERT(task.active);
  RC_ASSERT((task.jacobian.row(0) - frame.tangent1.transpose() * d.tool_jacobian).norm() <= 1e-12);
  RC_ASSERT((task.jacobian.row(1) - frame.tangent2.transpose() * d.tool_jacobian).norm() <= 1e-12);
  // Null in the normal direction: [t1 t2]ᵀ ∇f = 0.
  RC_ASSERT(std::abs(frame.tangent1.dot(f.gradient)) + std::abs(frame.tangent2.dot(f.gradient)) <=
            1e-12);
}

RC_GTEST_PROP(CartesianTangentTaskLaw, BiasMatchesFiniteDifferenceAlongTheMotion, ()) {
  // Point mass (J = I): d/dτ (tᵢ(τ)·ẋ(τ)) = tᵢ·ẍ + J̇_pt q̇, with the frame carried along.
  MovingSphere sphere;
  sphere.center0 = 0.2 * RandomVector(3);
  sphere.amplitude = 0.05 * RandomVector(3);
  sphere.omega = 3.0;
  const double t = RandomVector(1)(0);
  const Eigen::Vector3d x =
      sphere.Center(t) + (0.1 + 0.05 * RandomVector(1)(0)) * RandomDirection();
  const Eigen::Vector3d v = RandomVector(3), a = RandomVector(3);
  const CartesianTangentTaskLaw law(3, {});
  const TangentFrame start = RandomFrame();
  auto evaluate = [&](double tau, TangentFrame frame, TaskSpec* task) {
    multibody::RobotDynamics d(3);
    d.tool_jacobian.setIdentity();
    d.tool_position = x + v * tau + 0.5 * a * tau * tau;
    d.tool_velocity = v + a * tau;
    RC_ASSERT(
        law.Compute(sphere.Sample(d.tool_position, t + tau), d, CartesianTarget{}, &frame, task));
    return Eigen::Vector2d(task->jacobian * d.tool_velocity);
  };
  TaskSpec task = law.MakeTaskSpec(), scratch = law.MakeTaskSpec();
  TangentFrame frame0 = start;
  evaluate(0.0, start, &task);
  RC_ASSERT(CartesianTangentTaskLaw::UpdateFrame(sphere.Sample(x, t).gradient, 1e-9, &frame0));
  const double h = 1e-5;
  const Eigen::Vector2d fd =
      (evaluate(h, frame0, &scratch) - evaluate(-h, frame0, &scratch)) / (2 * h);
  const Eigen::Vector2d predicted = task.jacobian * a + task.bias_acceleration;
  RC_ASSERT((fd - predicted).norm() <= 1e-5 * (1.0 + fd.norm()));
}

RC_GTEST_PROP(CartesianTangentTaskLaw, ReferenceIsTangentPdWithFeedForwardAndZeroGainsAreFree, ()) {
  const int n = *rc::gen::inRange(1, 9);
  multibody::RobotDynamics d(n);
  d.tool_jacobian = RandomMatrix(3, n);
  d.tool_position = RandomVector(3);
  d.tool_velocity = RandomVector(3);
  constraints::FieldSample f;
  f.gradient = RandomDirection();
  CartesianTarget target{RandomVector(3), RandomVector(3), RandomVector(3)};
  const double kp = 16.0, kd = 8.0;
  const CartesianTangentTaskLaw law(n, {.kp = kp, .kd = kd});
  TangentFrame frame;
  TaskSpec task = law.MakeTaskSpec();
  law.Compute(f, d, target, &frame, &task);
  const Eigen::Vector3d pd = target.acceleration + kp * (target.position - d.tool_position) +
                             kd * (target.velocity - d.tool_velocity);
  RC_ASSERT(std::abs(task.reference_acceleration(0) - frame.tangent1.dot(pd)) <=
            1e-12 * (1 + pd.norm()));
  RC_ASSERT(std::abs(task.reference_acceleration(1) - frame.tangent2.dot(pd)) <=
            1e-12 * (1 + pd.norm()));
  const CartesianTangentTaskLaw free_law(n, {});
  free_law.Compute(f, d, CartesianTarget{RandomVector(3), RandomVector(3), Eigen::Vector3d::Zero()},
                   &frame, &task);
  RC_ASSERT(task.reference_acceleration.norm() == 0.0);
}

TEST(CartesianTangentTaskLaw, InactiveWithoutGradientAndKeepsFrame) {
  const CartesianTangentTaskLaw law(3, {});
  TangentFrame frame;
  ASSERT_TRUE(CartesianTangentTaskLaw::UpdateFrame(Eigen::Vector3d(0, 0, 2), 1e-9, &frame));
  const TangentFrame before = frame;
  multibody::RobotDynamics d(3);
  d.tool_jacobian.setIdentity();
  TaskSpec task = law.MakeTaskSpec();
  EXPECT_FALSE(law.Compute(constraints::FieldSample{}, d, CartesianTarget{}, &frame, &task));
  EXPECT_FALSE(task.active);
  EXPECT_EQ(task.jacobian.norm(), 0.0);
  EXPECT_EQ(frame.tangent1, before.tangent1);
  EXPECT_EQ(frame.normal, before.normal);
}

TEST(CartesianTangentTaskLaw, ComputeAllocatesNothingAndRejectsBadInput) {
  const CartesianTangentTaskLaw law(7, {.kp = 1.0, .kd = 1.0});
  TaskSpec task = law.MakeTaskSpec();
  TangentFrame frame;
  multibody::RobotDynamics d(7);
  d.tool_jacobian.setRandom();
  constraints::FieldSample f;
  f.gradient << 0.3, -0.2, 0.9;
  f.hessian.setIdentity();
  f.has_motion = true;
  EXPECT_EQ(test::CountAllocations([&] {
              for (int i = 0; i < 10; ++i) law.Compute(f, d, CartesianTarget{}, &frame, &task);
            }),
            0);
  EXPECT_THROW(CartesianTangentTaskLaw(7, {.kp = -1.0}), std::invalid_argument);
  EXPECT_THROW(CartesianTangentTaskLaw(7, {.min_gradient_norm = -1.0}), std::invalid_argument);
  TaskSpec wrong("pt", 3, 7);
  EXPECT_THROW(law.Compute(f, d, CartesianTarget{}, &frame, &wrong), std::invalid_argument);
  EXPECT_THROW(law.Compute(f, d, CartesianTarget{}, nullptr, &task), std::invalid_argument);
}

}  // namespace
}  // namespace dac::control
