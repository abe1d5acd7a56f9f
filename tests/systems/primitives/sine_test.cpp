#include "dac/systems/primitives/sine.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

namespace dac::systems {
namespace {

using testing::ContainsRegex;
using testing::ThrowsMessage;

double Gen(int lo, int hi, double scale) { return *rc::gen::inRange(lo, hi + 1) * scale; }

struct Random {
  Eigen::VectorXd a, w, phi, b;
};

Random GenSine(int n) {
  Random r{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    r.a[i] = Gen(-1000, 1000, 0.01);  // |a| ≤ 10
    r.w[i] = Gen(-1000, 1000, 0.01);  // |ω| ≤ 10 rad/s
    r.phi[i] = Gen(-314, 314, 0.01);  // |φ| ≤ π
    r.b[i] = Gen(-1000, 1000, 0.01);
  }
  return r;
}

RC_GTEST_PROP(Sine, ValuesMatchStdSin, ()) {
  const int n = *rc::gen::inRange(1, 5);
  const Random r = GenSine(n);
  Sine sine(r.a, r.w, r.phi, r.b);
  auto context = sine.CreateDefaultContext();
  const double t = Gen(0, 100000, 1e-4);
  context->SetTime(t);
  const Eigen::VectorXd& y = sine.get_value_output_port().Eval(*context);
  const Eigen::VectorXd& yd = sine.get_first_derivative_output_port().Eval(*context);
  const Eigen::VectorXd& ydd = sine.get_second_derivative_output_port().Eval(*context);
  for (int i = 0; i < n; ++i) {
    const double arg = r.w[i] * t + r.phi[i];
    RC_ASSERT(y[i] == r.a[i] * std::sin(arg) + r.b[i]);
    RC_ASSERT(yd[i] == r.a[i] * r.w[i] * std::cos(arg));
    RC_ASSERT(std::abs(ydd[i] + r.a[i] * r.w[i] * r.w[i] * std::sin(arg)) <= 1e-12 * 1000);
  }
}

RC_GTEST_PROP(Sine, DerivativesMatchCentralDifferences, ()) {
  const int n = *rc::gen::inRange(1, 4);
  const Random r = GenSine(n);
  Sine sine(r.a, r.w, r.phi, r.b);
  auto context = sine.CreateDefaultContext();
  const double t = Gen(0, 100000, 1e-4);
  const double h = 1e-5;
  auto eval = [&](double time, int port) {
    context->SetTime(time);
    return Eigen::VectorXd(sine.get_output_port(port).Eval(*context));
  };
  const Eigen::VectorXd fd1 = (eval(t + h, 0) - eval(t - h, 0)) / (2 * h);
  const Eigen::VectorXd fd2 = (eval(t + h, 1) - eval(t - h, 1)) / (2 * h);
  const Eigen::VectorXd yd = eval(t, 1);
  const Eigen::VectorXd ydd = eval(t, 2);
  for (int i = 0; i < n; ++i) {
    // Truncation ≈ h²/6 |a| ω³ ≤ 2e-7 (ω ≤ 10), round-off ≈ ε |y| / h ≤ 1e-9.
    RC_ASSERT(std::abs(fd1[i] - yd[i]) <= 1e-5);
    RC_ASSERT(std::abs(fd2[i] - ydd[i]) <= 1e-4);
  }
}

TEST(Sine, ScalarFormRepeatsTheSinusoidAndDependsOnTimeOnly) {
  Sine sine(2.0, 3.0, 0.5, 3, 1.0);
  EXPECT_EQ(sine.num_output_ports(), 3);
  EXPECT_EQ(sine.num_input_ports(), 0);
  EXPECT_EQ(sine.GetOutputPort("ydot").get_index(), 1);
  EXPECT_EQ(sine.GetOutputPort("yddot").get_index(), 2);
  auto context = sine.CreateDefaultContext();
  context->SetTime(0.25);
  const Eigen::VectorXd& y = sine.get_value_output_port().Eval(*context);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(y[i], 2.0 * std::sin(3.0 * 0.25 + 0.5) + 1.0);
  context->SetTime(0.5);  // a new time invalidates the cached outputs
  EXPECT_EQ(sine.get_value_output_port().Eval(*context)[0], 2.0 * std::sin(3.0 * 0.5 + 0.5) + 1.0);
}

TEST(Sine, RejectsInvalidArgumentsNamingThem) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([] { Sine s(1, 1, 0, 0); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'size'")));
  EXPECT_THAT([&] { Sine s(1, nan, 0, 2); },
              ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'frequencies'.*nan")));
  EXPECT_THAT(
      [] { Sine s(Eigen::Vector2d(1, 1), Eigen::Vector3d(1, 1, 1), Eigen::Vector2d(0, 0)); },
      ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'frequencies' has size 3")));
  EXPECT_THAT(
      [] {
        Sine s(Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 0),
               Eigen::Vector3d(0, 0, 0));
      },
      ThrowsMessage<std::invalid_argument>(ContainsRegex("argument 'biases' has size 3")));
}

}  // namespace
}  // namespace dac::systems
