// Properties of ImplicitFunctionTaskLaw (eq. 9–11, 15–17): J_IF has unit norm, ẋ_IF^des and
// ẍ_IF^des match finite differences along a moving analytic field (a moving sphere stands in for
// the metaball field), J̇_IF q̇ matches a finite difference of ẋ_IF, and in closed loop on a point
// mass Kd = 2√Kp gives the critically damped level-set response.
#include "dac/systems/control/implicit_function_task_law.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "allocation_counter.h"
#include "control_test_support.h"
#include "dac/systems/control/task_hierarchy_solver.h"

namespace dac::control {
namespace {

using test::MovingSphere;
using test::RandomMatrix;
using test::RandomVector;
using test::TwoLinkArm;

MovingSphere RandomSphere() {
  MovingSphere s;
  s.center0 = 0.2 * RandomVector(3);
  s.amplitude = 0.05 * RandomVector(3);
  s.omega = 2.0 * M_PI * 0.45 * (1.0 + RandomVector(1)(0));
  s.radius = 0.1;
  return s;
}

/// A point at distance (radius + level) from the sphere centre at time t, direction random.
Eigen::Vector3d PointAtLevel(const MovingSphere& s, double t, double level) {
  Eigen::Vector3d dir = RandomVector(3);
  RC_PRE(dir.norm() > 0.1);
  return s.Center(t) + (s.radius + level) * dir.normalized();
}

RC_GTEST_PROP(ImplicitFunctionTaskLaw, JacobianIsTheNormalisedFieldJacobian, ()) {
  const int n = *rc::gen::inRange(1, 9);
  multibody::RobotDynamics d(n);
  d.tool_jacobian = RandomMatrix(3, n);
  constraints::FieldSample f;
  f.f = RandomVector(1)(0);
  f.gradient = RandomVector(3);
  const Eigen::RowVectorXd jf_j = f.gradient.transpose() * d.tool_jacobian;
  RC_PRE(jf_j.norm() > 1e-3);
  const ImplicitFunctionTaskLaw law(n, {.kp = 4.0, .kd = 4.0});
  TaskSpec task = law.MakeTaskSpec();
  const auto state = law.Compute(f, d, &task);
  RC_ASSERT(state.active && task.active);
  RC_ASSERT(std::abs(task.jacobian.norm() - 1.0) <= 1e-12);  // eq. (9)
  RC_ASSERT((task.jacobian * jf_j.norm() - jf_j).norm() <= 1e-12 * (1 + jf_j.norm()));
  RC_ASSERT(std::abs(state.jacobian_norm - jf_j.norm()) <= 1e-12);
}

RC_GTEST_PROP(ImplicitFunctionTaskLaw, DesiredVelocityMatchesFiniteDifferenceOfField, ()) {
  // df/dt along the motion = ∂f/∂t + ∇f·ẋ = ‖J_f J‖ (ẋ_IF − ẋ_IF^des)  (eq. 4, 8, 10, 11).
  const int n = *rc::gen::inRange(1, 9);
  const MovingSphere sphere = RandomSphere();
  const double t = RandomVector(1)(0) * 3.0;
  const Eigen::Vector3d x = PointAtLevel(sphere, t, 0.05 * RandomVector(1)(0));
  multibody::RobotDynamics d(n);
  d.tool_jacobian = RandomMatrix(3, n);
  d.tool_position = x;
  d.tool_velocity = d.tool_jacobian * RandomVector(n);
  const ImplicitFunctionTaskLaw law(n, {});
  TaskSpec task = law.MakeTaskSpec();
  const auto s = law.Compute(sphere.Sample(x, t), d, &task);
  RC_PRE(s.active && s.jacobian_norm > 1e-2);
  const double h = 1e-6;
  const Eigen::Vector3d& v = d.tool_velocity;
  const double fd = (sphere.Value(x + h * v, t + h) - sphere.Value(x - h * v, t - h)) / (2 * h);
  RC_ASSERT(std::abs(fd - s.jacobian_norm * (s.velocity - s.desired_velocity)) <= 1e-6);
  // and ẋ_IF^des alone: the field's own rate at a fixed point.
  const double ft = (sphere.Value(x, t + h) - sphere.Value(x, t - h)) / (2 * h);
  RC_ASSERT(std::abs(-ft / s.jacobian_norm - s.desired_velocity) <= 1e-6 / s.jacobian_norm);
}

RC_GTEST_PROP(ImplicitFunctionTaskLaw, DesiredAccelerationAndBiasMatchFiniteDifferencesOnTwoLinkArm,
              ()) {
  // Along q(τ) = q + q̇τ + ½q̈τ²: d/dτ ẋ_IF^des = ẍ_IF^des (eq. 16), d/dτ ẋ_IF = J_IF q̈ + J̇_IF q̇,
  // with J̇ given to the law.
  const TwoLinkArm arm;
  MovingSphere sphere = RandomSphere();
  const Eigen::Vector2d q = M_PI * RandomVector(2);
  const Eigen::Vector2d qd = RandomVector(2);
  const Eigen::Vector2d qdd = RandomVector(2);
  const double t = 3.0 * RandomVector(1)(0);
  // Put the sphere so the tool is at a random level near the surface (kept off the centre).
  Eigen::Vector3d dir = RandomVector(3);
  RC_PRE(dir.norm() > 0.1);
  sphere.center0 = arm.Position(q) -
                   (sphere.radius + 0.05 * RandomVector(1)(0)) * dir.normalized() -
                   (sphere.Center(t) - sphere.center0);
  const ImplicitFunctionTaskLaw law(2, {.kp = 25.0, .kd = 10.0});
  auto evaluate = [&](double tau, TaskSpec* task) {
    const Eigen::Vector2d qt = q + qd * tau + 0.5 * qdd * tau * tau;
    const Eigen::Vector2d vt = qd + qdd * tau;
    multibody::RobotDynamics d(2);
    arm.Fill(qt, vt, &d);
    const Eigen::Matrix<double, 3, Eigen::Dynamic> jdot = arm.JacobianDerivative(qt, vt);
    return law.Compute(sphere.Sample(d.tool_position, t + tau), d, task, &jdot);
  };
  TaskSpec task = law.MakeTaskSpec(), scratch = law.MakeTaskSpec();
  const auto s0 = evaluate(0.0, &task);
  RC_PRE(s0.active && s0.jacobian_norm > 0.05);
  // Central differences at h and h/2, Richardson-extrapolated (error O(h⁴)): near the surface the
  // third derivatives are large enough for a plain O(h²) difference to miss the bound now and then.
  const double h = 1e-5;
  auto central = [&](double step, double* des, double* vel) {
    const auto sp = evaluate(step, &scratch);
    const auto sm = evaluate(-step, &scratch);
    *des = (sp.desired_velocity - sm.desired_velocity) / (2 * step);
    *vel = (sp.velocity - sm.velocity) / (2 * step);
    return sp.active && sm.active;
  };
  double des_h = 0, vel_h = 0, des_h2 = 0, vel_h2 = 0;
  RC_PRE(central(h, &des_h, &vel_h) && central(h / 2, &des_h2, &vel_h2));
  const double fd_des = (4 * des_h2 - des_h) / 3;
  const double fd_vel = (4 * vel_h2 - vel_h) / 3;
  const double predicted_vel = (task.jacobian * qdd)(0) + task.bias_acceleration(0);
  const double scale = 1.0 + std::abs(fd_des) + std::abs(fd_vel);
  RC_ASSERT(std::abs(fd_des - s0.desired_acceleration) <= 1e-5 * scale);
  RC_ASSERT(std::abs(fd_vel - predicted_vel) <= 1e-5 * scale);
}

RC_GTEST_PROP(ImplicitFunctionTaskLaw, DerivativesHoldWithAMovingThreshold, ()) {
  // An uncertainty margin moves the threshold: f = T(t) − Σψ, i.e. the sample's value gains
  // T(t) − T₀, ∂f/∂t gains Ṫ and ∂²f/∂t² gains T̈ (ImplicitField::SetThresholdMotion). Along
  // q(τ) the law's ẍ_IF^des is still d/dτ ẋ_IF^des and J̇_IF q̇ + J_IF q̈ still d/dτ ẋ_IF
  // (eqs. 13–17 with the moving threshold), and ẋ_IF − ẋ_IF^des is df/dτ / s.
  const TwoLinkArm arm;
  MovingSphere sphere = RandomSphere();
  const Eigen::Vector2d q = M_PI * RandomVector(2);
  const Eigen::Vector2d qd = RandomVector(2);
  const Eigen::Vector2d qdd = RandomVector(2);
  const double t = 3.0 * RandomVector(1)(0);
  Eigen::Vector3d dir = RandomVector(3);
  RC_PRE(dir.norm() > 0.1);
  sphere.center0 = arm.Position(q) -
                   (sphere.radius + 0.05 * RandomVector(1)(0)) * dir.normalized() -
                   (sphere.Center(t) - sphere.center0);
  const double a = 0.02 * RandomVector(1)(0), w = 2.0 + 10.0 * std::abs(RandomVector(1)(0));
  const auto threshold = [&](double tau) {  // T(τ) − T₀ and its rates
    return Eigen::Vector3d(a * std::sin(w * tau), a * w * std::cos(w * tau),
                           -a * w * w * std::sin(w * tau));
  };
  const ImplicitFunctionTaskLaw law(2, {.kp = 25.0, .kd = 10.0});
  auto evaluate = [&](double tau, TaskSpec* task) {
    const Eigen::Vector2d qt = q + qd * tau + 0.5 * qdd * tau * tau;
    const Eigen::Vector2d vt = qd + qdd * tau;
    multibody::RobotDynamics d(2);
    arm.Fill(qt, vt, &d);
    const Eigen::Matrix<double, 3, Eigen::Dynamic> jdot = arm.JacobianDerivative(qt, vt);
    constraints::FieldSample sample = sphere.Sample(d.tool_position, t + tau);
    const Eigen::Vector3d moved = threshold(t + tau);
    sample.f += moved[0];
    sample.df_dt += moved[1];
    sample.d2f_dt2 += moved[2];
    return std::pair(law.Compute(sample, d, task, &jdot), sample.f);
  };
  TaskSpec task = law.MakeTaskSpec(), scratch = law.MakeTaskSpec();
  const auto [s0, f0] = evaluate(0.0, &task);
  RC_PRE(s0.active && s0.jacobian_norm > 0.05);
  RC_ASSERT(s0.feed_forward);
  const double h = 1e-5;
  auto central = [&](double step, double* des, double* vel, double* level) {
    const auto [sp, fp] = evaluate(step, &scratch);
    const auto [sm, fm] = evaluate(-step, &scratch);
    *des = (sp.desired_velocity - sm.desired_velocity) / (2 * step);
    *vel = (sp.velocity - sm.velocity) / (2 * step);
    *level = (fp - fm) / (2 * step);
    return sp.active && sm.active;
  };
  double des_h = 0, vel_h = 0, f_h = 0, des_h2 = 0, vel_h2 = 0, f_h2 = 0;
  RC_PRE(central(h, &des_h, &vel_h, &f_h) && central(h / 2, &des_h2, &vel_h2, &f_h2));
  const double fd_des = (4 * des_h2 - des_h) / 3;
  const double fd_vel = (4 * vel_h2 - vel_h) / 3;
  const double fd_level = (4 * f_h2 - f_h) / 3;
  const double predicted_vel = (task.jacobian * qdd)(0) + task.bias_acceleration(0);
  const double scale = 1.0 + std::abs(fd_des) + std::abs(fd_vel);
  RC_ASSERT(std::abs(fd_des - s0.desired_acceleration) <= 1e-5 * scale);
  RC_ASSERT(std::abs(fd_vel - predicted_vel) <= 1e-5 * scale);
  RC_ASSERT(std::abs(fd_level - s0.jacobian_norm * (s0.velocity - s0.desired_velocity)) <=
            1e-6 * (1.0 + std::abs(fd_level)));
}

/// Closed loop on a point mass (J = I, A = m I, gravity compensated): RK4 of the IF task through
/// the hierarchy. Returns f at each step.
std::vector<double> SimulatePointMass(const MovingSphere& sphere, bool has_motion,
                                      const ImplicitFunctionTaskLaw& law, Eigen::Vector3d x,
                                      Eigen::Vector3d v, double duration, double dt) {
  const double mass = 2.0;
  multibody::RobotDynamics d(3);
  d.mass_matrix = mass * Eigen::Matrix3d::Identity();
  d.gravity << 0, 0, mass * 9.81;
  d.tool_jacobian.setIdentity();
  const TaskHierarchySolver solver(3, {1});
  auto ws = solver.MakeWorkspace();
  TaskSpec task = law.MakeTaskSpec();
  auto accel = [&](const Eigen::Vector3d& xs, const Eigen::Vector3d& vs, double t) {
    d.tool_position = xs;
    d.tool_velocity = vs;
    law.Compute(sphere.Sample(xs, t, has_motion), d, &task);
    solver.Solve(d, std::span<const TaskSpec>(&task, 1), &ws);
    return Eigen::Vector3d(test::ForwardDynamics(d, ws.torque));
  };
  std::vector<double> levels;
  double t = 0.0;
  const int steps = static_cast<int>(std::round(duration / dt));
  for (int i = 0; i <= steps; ++i) {
    levels.push_back(sphere.Value(x, t));
    const Eigen::Vector3d k1x = v, k1v = accel(x, v, t);
    const Eigen::Vector3d k2x = v + 0.5 * dt * k1v,
                          k2v = accel(x + 0.5 * dt * k1x, k2x, t + 0.5 * dt);
    const Eigen::Vector3d k3x = v + 0.5 * dt * k2v,
                          k3v = accel(x + 0.5 * dt * k2x, k3x, t + 0.5 * dt);
    const Eigen::Vector3d k4x = v + dt * k3v, k4v = accel(x + dt * k3x, k4x, t + dt);
    x += dt / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    t += dt;
  }
  return levels;
}

RC_GTEST_PROP(ImplicitFunctionTaskLaw, CriticallyDampedLevelSetResponseOnPointMass, ()) {
  // Known motion (eq. 15) on a moving sphere, or a static one with eq. (17); Kd = 2√Kp.
  const bool moving = *rc::gen::arbitrary<bool>();
  MovingSphere sphere = RandomSphere();
  if (!moving) sphere.amplitude.setZero();
  const double f0 = (*rc::gen::inRange(1, 51)) * 1e-3 * (*rc::gen::arbitrary<bool>() ? 1 : -1);
  const double kp = 100.0, omega = std::sqrt(kp);
  const ImplicitFunctionTaskLaw law(3, {.kp = kp, .kd = 2.0 * omega});
  const Eigen::Vector3d x0 = PointAtLevel(sphere, 0.0, f0);
  const Eigen::Vector3d n0 = (x0 - sphere.Center(0.0)).normalized();
  // Start with f' = 0: normal velocity equal to the surface's, plus a random tangential part.
  Eigen::Vector3d tangential = 0.05 * RandomVector(3);
  tangential -= tangential.dot(n0) * n0;
  const Eigen::Vector3d v0 = n0 * n0.dot(sphere.CenterVelocity(0.0)) + tangential;
  const double dt = 1e-3;
  const auto f = SimulatePointMass(sphere, moving, law, x0, v0, 1.0, dt);
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double t = static_cast<double>(i) * dt;
    const double analytic = f0 * (1.0 + omega * t) * std::exp(-omega * t);
    RC_ASSERT(std::abs(f[i] - analytic) <= 1e-6 * std::abs(f0) + 1e-9);
    RC_ASSERT(f[i] * f0 >= -0.02 * f0 * f0);  // no overshoot beyond 2 %
  }
}

TEST(ImplicitFunctionTaskLaw, FeedForwardHoldsToolOnPaperLikeMovingSurface) {
  // §III.D: about 1 cm amplitude at about 0.45 Hz. Start on the surface moving with it.
  MovingSphere sphere;
  sphere.center0 = Eigen::Vector3d(0.0, 0.0, -0.1);
  sphere.amplitude = Eigen::Vector3d(0.0, 0.0, 0.01);
  sphere.omega = 2.0 * M_PI * 0.45;
  const Eigen::Vector3d x0(0.03, 0.02, 0.0);
  sphere.radius = (x0 - sphere.Center(0.0)).norm();
  const Eigen::Vector3d n0 = (x0 - sphere.Center(0.0)).normalized();
  const Eigen::Vector3d v0 = n0 * n0.dot(sphere.CenterVelocity(0.0));
  const ImplicitFunctionTaskLaw eq15(3, {.kp = 100.0, .kd = 20.0});
  const ImplicitFunctionTaskLaw eq17(3, {.kp = 100.0, .kd = 20.0, .use_feed_forward = false});
  auto max_abs = [](const std::vector<double>& f) {
    double m = 0.0;
    for (double v : f) m = std::max(m, std::abs(v));
    return m;
  };
  const double with_ff = max_abs(SimulatePointMass(sphere, true, eq15, x0, v0, 3.0, 1e-3));
  const double without_ff = max_abs(SimulatePointMass(sphere, true, eq17, x0, v0, 3.0, 1e-3));
  EXPECT_LT(with_ff, 1e-8);
  EXPECT_GT(without_ff, 1e-4);  // feedback alone lags the surface
}

TEST(ImplicitFunctionTaskLaw, InactiveWhereTheGradientVanishes) {
  const ImplicitFunctionTaskLaw law(2, {.kp = 1.0, .kd = 2.0});
  TaskSpec task = law.MakeTaskSpec();
  task.jacobian.setOnes();
  multibody::RobotDynamics d(2);
  d.tool_jacobian.setOnes();
  constraints::FieldSample far;  // f = T, ∇f = 0 far outside the support
  far.f = 0.3;
  const auto state = law.Compute(far, d, &task);
  EXPECT_FALSE(state.active);
  EXPECT_FALSE(task.active);
  EXPECT_EQ(task.jacobian.norm(), 0.0);
  EXPECT_EQ(task.reference_acceleration(0), 0.0);
  EXPECT_DOUBLE_EQ(state.level, 0.3);
  // ∇f orthogonal to the range of J: also no normal direction to control.
  constraints::FieldSample ortho;
  ortho.gradient = Eigen::Vector3d(1, -1, 0);
  EXPECT_FALSE(law.Compute(ortho, d, &task).active);
}

TEST(ImplicitFunctionTaskLaw, UnknownMotionUsesEq17AndIgnoresTimeDerivatives) {
  const ImplicitFunctionTaskLaw law(3, {.kp = 9.0, .kd = 6.0});
  multibody::RobotDynamics d(3);
  d.tool_jacobian.setIdentity();
  d.tool_velocity << 0.1, -0.2, 0.3;
  constraints::FieldSample f;
  f.f = 0.02;
  f.gradient << 0, 0, 2;
  f.has_motion = false;
  f.df_dt = 5.0;  // must be ignored
  f.dgradient_dt << 1, 2, 3;
  f.d2f_dt2 = 7.0;
  TaskSpec task = law.MakeTaskSpec();
  const auto s = law.Compute(f, d, &task);
  EXPECT_FALSE(s.feed_forward);
  EXPECT_DOUBLE_EQ(s.desired_velocity, 0.0);
  EXPECT_DOUBLE_EQ(s.velocity, 0.3);
  // eq. (17) with the error e = f/s (s = ‖J_f J‖ = 2)
  EXPECT_DOUBLE_EQ(task.reference_acceleration(0), -9.0 * 0.02 / 2.0 - 6.0 * 0.3);
  EXPECT_DOUBLE_EQ(task.bias_acceleration(0), 0.0);  // ∇²f = 0, J̇q̇ = 0, static field
  // The paper's literal form: e = f.
  const ImplicitFunctionTaskLaw literal(3, {.kp = 9.0, .kd = 6.0, .normalize_level = false});
  literal.Compute(f, d, &task);
  EXPECT_DOUBLE_EQ(task.reference_acceleration(0), -9.0 * 0.02 - 6.0 * 0.3);
  f.has_motion = true;
  const auto s15 = law.Compute(f, d, &task);
  EXPECT_TRUE(s15.feed_forward);
  EXPECT_DOUBLE_EQ(s15.desired_velocity, -5.0 / 2.0);  // eq. (11)
}

TEST(ImplicitFunctionTaskLaw, ComputeAllocatesNothing) {
  const int n = 7;
  const ImplicitFunctionTaskLaw law(n, {.kp = 100.0, .kd = 20.0});
  TaskSpec task = law.MakeTaskSpec();
  multibody::RobotDynamics d(n);
  d.tool_jacobian.setRandom();
  const Eigen::Matrix<double, 3, Eigen::Dynamic> jdot = Eigen::MatrixXd::Random(3, n);
  MovingSphere sphere;
  sphere.amplitude << 0, 0, 0.01;
  sphere.omega = 2.8;
  const constraints::FieldSample f = sphere.Sample(Eigen::Vector3d(0.1, 0.05, 0.02), 0.3);
  const long count = test::CountAllocations([&] {
    for (int i = 0; i < 10; ++i) {
      law.Compute(f, d, &task);
      law.Compute(f, d, &task, &jdot);
    }
  });
  EXPECT_EQ(count, 0);
  EXPECT_TRUE(task.active);
}

TEST(ImplicitFunctionTaskLaw, RejectsBadParametersAndSizes) {
  EXPECT_THROW(ImplicitFunctionTaskLaw(0, {}), std::invalid_argument);
  EXPECT_THROW(ImplicitFunctionTaskLaw(2, {.kp = -1.0}), std::invalid_argument);
  EXPECT_THROW(ImplicitFunctionTaskLaw(2, {.kd = NAN}), std::invalid_argument);
  EXPECT_THROW(ImplicitFunctionTaskLaw(2, {.min_jacobian_norm = 0.0}), std::invalid_argument);
  const ImplicitFunctionTaskLaw law(2, {});
  multibody::RobotDynamics d(2);
  TaskSpec wrong("if", 1, 3);
  EXPECT_THROW(law.Compute({}, d, &wrong), std::invalid_argument);
  EXPECT_THROW(law.Compute({}, d, nullptr), std::invalid_argument);
  TaskSpec task = law.MakeTaskSpec();
  const Eigen::Matrix<double, 3, Eigen::Dynamic> jdot = Eigen::MatrixXd::Zero(3, 4);
  EXPECT_THROW(law.Compute({}, d, &task, &jdot), std::invalid_argument);
  multibody::RobotDynamics d3(3);
  EXPECT_THROW(law.Compute({}, d3, &task), std::invalid_argument);
}

}  // namespace
}  // namespace dac::control
