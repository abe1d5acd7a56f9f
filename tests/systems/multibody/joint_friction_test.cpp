// JointFriction: friction opposes the velocity and never exceeds τ_c + b|q̇|, is odd in q̇,
// smooth at rest (finite slope τ_c/v_s + b, the central difference agrees), tends to the Coulomb
// level above a few v_s, the block's output is its formula, with feedthrough from "v" only; bad
// arguments are named.
#include "dac/systems/multibody/joint_friction.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <vector>

namespace dac::multibody {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

Eigen::VectorXd Gen(int n, int lo, int hi, double scale) {
  const auto v =
      *rc::gen::container<std::vector<int>>(static_cast<size_t>(n), rc::gen::inRange(lo, hi));
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = v[static_cast<size_t>(i)] * scale;
  return x;
}

RC_GTEST_PROP(JointFriction, OpposesVelocityBoundedAndOdd, ()) {
  const int n = *rc::gen::inRange(1, 8);
  const Eigen::VectorXd tau_c = Gen(n, 0, 2000, 0.01);  // [0, 20) N m
  const Eigen::VectorXd b = Gen(n, 0, 1000, 0.01);      // [0, 10) N m s/rad
  const double v_s = *rc::gen::inRange(1, 1000) * 1e-3;
  const Eigen::VectorXd v = Gen(n, -100000, 100001, 1e-4);  // ±10 rad/s
  const JointFriction friction(tau_c, b, v_s);
  const Eigen::VectorXd f = friction.CalcFriction(v);
  const Eigen::VectorXd f_minus = friction.CalcFriction(-v);
  for (int i = 0; i < n; ++i) {
    RC_ASSERT(f[i] * v[i] <= 0.0);                                          // dissipative
    RC_ASSERT(std::abs(f[i]) <= tau_c[i] + b[i] * std::abs(v[i]) + 1e-12);  // bounded
    RC_ASSERT(f_minus[i] == -f[i]);                                         // odd
  }
  // The block's output is the same.
  auto context = friction.CreateDefaultContext();
  friction.get_velocity_input_port().FixValue(context.get(), v);
  RC_ASSERT(friction.get_torque_output_port().Eval(*context) == f);
}

TEST(JointFriction, SmoothAtRestWithTheSlopeOfTheRegularisation) {
  const double tau_c = 3.0, b = 0.5, v_s = 0.02;
  const JointFriction friction(Eigen::VectorXd::Constant(1, tau_c), Eigen::VectorXd::Constant(1, b),
                               v_s);
  auto at = [&](double v) { return friction.CalcFriction(Eigen::VectorXd::Constant(1, v))[0]; };
  EXPECT_EQ(at(0.0), 0.0);
  // Derivative at 0 finite and equal to −(τ_c/v_s + b), from both sides: no kink, no jump.
  const double slope = -(tau_c / v_s + b);
  for (double h : {1e-5, 1e-6, 1e-7}) {
    EXPECT_NEAR((at(h) - at(-h)) / (2 * h), slope, 1e-6 * std::abs(slope)) << h;
    EXPECT_NEAR((at(h) - at(0.0)) / h, slope, 1e-3 * std::abs(slope)) << h;
  }
  // Above 3 v_s the Coulomb part is within 0.5 % of τ_c.
  EXPECT_NEAR(at(3.0 * v_s) + b * 3.0 * v_s, -tau_c, 0.005 * tau_c);
  EXPECT_NEAR(at(-1.0) - b, tau_c, 1e-12 * tau_c);
}

TEST(JointFriction, PortsAndFeedthrough) {
  const JointFriction friction(Eigen::VectorXd::Ones(7), Eigen::VectorXd::Zero(7), 0.01);
  EXPECT_EQ(friction.num_joints(), 7);
  EXPECT_EQ(friction.GetInputPort("v").size(), 7);
  EXPECT_EQ(friction.GetOutputPort("torque").size(), 7);
  EXPECT_TRUE(friction.HasDirectFeedthrough(0, 0));
}

TEST(JointFriction, RejectsBadArgumentsNamingThem) {
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(2);
  EXPECT_THAT([&] { JointFriction f(-ones, ones, 0.01); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("'coulomb[0]'")));
  EXPECT_THAT([&] { JointFriction f(ones, Eigen::VectorXd::Ones(3), 0.01); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("'viscous' has 3 entries")));
  EXPECT_THAT([&] { JointFriction f(ones, ones, 0.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("'velocity_scale'")));
  EXPECT_THAT([&] { JointFriction f(Eigen::VectorXd(), Eigen::VectorXd(), 0.01); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("'coulomb' is empty")));
}

}  // namespace
}  // namespace dac::multibody
