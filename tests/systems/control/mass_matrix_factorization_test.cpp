// Properties of MassMatrixFactorization: the solves invert A (eq. 12) and bad A is rejected.
#include "dac/systems/control/mass_matrix_factorization.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "control_test_support.h"

namespace dac::control {
namespace {

RC_GTEST_PROP(MassMatrixFactorization, SolvesInvertTheMassMatrix, ()) {
  const int n = *rc::gen::inRange(1, 10);
  const Eigen::MatrixXd a = test::RandomSpd(n);
  MassMatrixFactorization f(n);
  f.Factor(a, "test");
  Eigen::VectorXd x = test::RandomVector(n);
  const Eigen::VectorXd rhs = x;
  f.SolveInPlace(x);
  RC_ASSERT((a * x - rhs).norm() <= 1e-10 * (1.0 + a.norm() * x.norm()));
  // L reproduces A, and inverse_diagonal holds 1 / L_kk.
  RC_ASSERT((f.lower() * f.lower().transpose() - a).norm() <= 1e-12 * (1.0 + a.norm()));
  for (int k = 0; k < n; ++k) RC_ASSERT(f.inverse_diagonal()(k) == 1.0 / f.lower()(k, k));
  Eigen::MatrixXd y = test::RandomMatrix(n, 2);
  const Eigen::MatrixXd y0 = y;
  f.SolveLowerInPlace(y);
  f.SolveUpperInPlace(y);
  RC_ASSERT((a * y - y0).norm() <= 1e-10 * (1.0 + a.norm() * y.norm()));
}

// For n = 2 and for n = 7 (the joint count the factor's loops are also compiled for).
TEST(MassMatrixFactorization, RejectsBadMassMatrixNamingTheCaller) {
  for (const int n : {2, 7}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    MassMatrixFactorization f(n);
    auto message = [&](const Eigen::MatrixXd& a) {
      try {
        f.Factor(a, "Caller");
      } catch (const std::invalid_argument& e) {
        return std::string(e.what());
      }
      return std::string();
    };
    const std::string dims = std::to_string(n) + "x" + std::to_string(n);
    EXPECT_NE(message(Eigen::MatrixXd::Identity(n + 1, n + 1))
                  .find("Caller: mass_matrix must be " + dims),
              std::string::npos);
    EXPECT_NE(message(-Eigen::MatrixXd::Identity(n, n)).find("not positive definite"),
              std::string::npos);
    Eigen::MatrixXd indefinite = Eigen::MatrixXd::Identity(n, n);
    indefinite(n - 1, n - 1) = -1e-3;  // the last pivot fails
    EXPECT_NE(message(indefinite).find("not positive definite"), std::string::npos);
    Eigen::MatrixXd asym = Eigen::MatrixXd::Identity(n, n);
    asym(0, n - 1) = 0.3;
    EXPECT_NE(message(asym).find("not symmetric"), std::string::npos);
    Eigen::MatrixXd nan = Eigen::MatrixXd::Identity(n, n);
    nan(n - 1, 0) = std::nan("");
    EXPECT_NE(message(nan).find("mass_matrix(" + std::to_string(n - 1) + ",0) is not finite"),
              std::string::npos);
    EXPECT_FALSE(f.factored());
    f.Factor(Eigen::MatrixXd::Identity(n, n), "Caller");
    EXPECT_TRUE(f.factored());
    EXPECT_EQ(f.lower(), Eigen::MatrixXd::Identity(n, n));
  }
  EXPECT_THROW(MassMatrixFactorization(0), std::invalid_argument);
}

}  // namespace
}  // namespace dac::control
