// Properties of OperationalSpaceReference, the tests' single-task operational-space reference
// (eq. 12–14, 18): the torque gives the task its reference acceleration, Λ inverts J A⁻¹ Jᵀ,
// singular tasks stay finite, no allocation per tick, bad input is refused.
#include "operational_space_reference.h"

#include <stdexcept>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "allocation_counter.h"
#include "control_test_support.h"

namespace dac::control {
namespace {

using test::ForwardDynamics;
using test::OperationalSpaceReference;
using test::RandomDynamics;
using test::RandomMatrix;
using test::RandomVector;

RC_GTEST_PROP(OperationalSpaceReference, TorqueGivesTheTaskItsReferenceAcceleration, ()) {
  const int n = *rc::gen::inRange(1, 9);
  const int m = *rc::gen::inRange(1, n + 1);
  const auto d = RandomDynamics(n);
  const Eigen::MatrixXd j = RandomMatrix(m, n);
  const Eigen::VectorXd jdqd = RandomVector(m);
  const Eigen::VectorXd ref = RandomVector(m);
  OperationalSpaceReference osc(n, m);
  osc.FactorMassMatrix(d.mass_matrix);
  osc.Update(j, jdqd, d.coriolis, d.gravity);
  RC_PRE(osc.rank() == m);
  Eigen::VectorXd force(m), torque(n);
  osc.ComputeForce(ref, force);
  osc.ComputeTorque(force, torque);
  const Eigen::VectorXd qdd = ForwardDynamics(d, torque);
  const double scale = 1.0 + torque.norm() * d.mass_matrix.inverse().norm();
  RC_ASSERT((j * qdd + jdqd - ref).norm() <= 1e-8 * scale);
}

RC_GTEST_PROP(OperationalSpaceReference, InertiaInvertsMobilityAndJbarIsAGeneralisedInverse, ()) {
  const int n = *rc::gen::inRange(1, 9);
  const int m = *rc::gen::inRange(1, n + 1);
  const auto d = RandomDynamics(n);
  const Eigen::MatrixXd j = RandomMatrix(m, n);
  OperationalSpaceReference osc(n, m);
  osc.FactorMassMatrix(d.mass_matrix);
  osc.Update(j, Eigen::VectorXd::Zero(m), d.coriolis, d.gravity);
  RC_PRE(osc.rank() == m);
  const Eigen::MatrixXd mobility = j * d.mass_matrix.inverse() * j.transpose();
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(m, m);
  const double cond = osc.inertia().norm() * mobility.norm();
  RC_ASSERT((osc.inertia() * mobility - eye).norm() <= 1e-9 * cond);
  RC_ASSERT((j * osc.dynamically_consistent_inverse() - eye).norm() <= 1e-9 * cond);
  // μ = J̄ᵀ b (J̇q̇ = 0 here), p = J̄ᵀ g.
  const Eigen::MatrixXd& jbar = osc.dynamically_consistent_inverse();
  RC_ASSERT((osc.coriolis_force() - jbar.transpose() * d.coriolis).norm() <= 1e-12 * (1 + cond));
  RC_ASSERT((osc.gravity_force() - jbar.transpose() * d.gravity).norm() <= 1e-12 * (1 + cond));
}

RC_GTEST_PROP(OperationalSpaceReference, SingularTaskStaysFiniteAndIsExactInKeptDirections, ()) {
  const int n = *rc::gen::inRange(2, 9);
  const int m = *rc::gen::inRange(2, n + 2);  // may also exceed n
  const auto d = RandomDynamics(n);
  Eigen::MatrixXd j = RandomMatrix(m, n);
  j.row(m - 1) = j.row(0);  // a repeated row: J A⁻¹ Jᵀ is singular
  Eigen::VectorXd jdqd = RandomVector(m);
  jdqd(m - 1) = jdqd(0);
  // A reachable reference: ẍ_ref = J y + J̇q̇ for some y.
  const Eigen::VectorXd ref = j * RandomVector(n) + jdqd;
  OperationalSpaceReference osc(n, m);
  osc.FactorMassMatrix(d.mass_matrix);
  osc.Update(j, jdqd, d.coriolis, d.gravity);
  RC_ASSERT(osc.rank() <= std::min(m - 1, n));
  Eigen::VectorXd force(m), torque(n);
  osc.ComputeForce(ref, force);
  osc.ComputeTorque(force, torque);
  RC_ASSERT(torque.allFinite());
  RC_PRE(osc.rank() == std::min(m - 1, n));
  const Eigen::VectorXd qdd = ForwardDynamics(d, torque);
  const double scale = 1.0 + torque.norm() * d.mass_matrix.inverse().norm() + ref.norm();
  RC_ASSERT((j * qdd + jdqd - ref).norm() <= 1e-7 * scale);
}

TEST(OperationalSpaceReference, ZeroJacobianHasRankZeroAndZeroForce) {
  OperationalSpaceReference osc(3, 2);
  osc.FactorMassMatrix(Eigen::Matrix3d::Identity());
  osc.Update(Eigen::MatrixXd::Zero(2, 3), Eigen::Vector2d(1, 2), Eigen::Vector3d(1, 2, 3),
             Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(osc.rank(), 0);
  Eigen::VectorXd force(2);
  osc.ComputeForce(Eigen::Vector2d(7, 8), force);
  EXPECT_EQ(force.norm(), 0.0);
}

TEST(OperationalSpaceReference, TickAllocatesNothing) {
  const int n = 7, m = 3;
  OperationalSpaceReference osc(n, m);
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n);
  a = a * a.transpose() + Eigen::MatrixXd::Identity(n, n);
  const Eigen::Matrix<double, 3, Eigen::Dynamic> j = Eigen::MatrixXd::Random(m, n);
  const Eigen::VectorXd jdqd = Eigen::VectorXd::Random(m), b = Eigen::VectorXd::Random(n),
                        g = Eigen::VectorXd::Random(n), ref = Eigen::VectorXd::Random(m);
  Eigen::VectorXd force(m), torque(n);
  const long count = test::CountAllocations([&] {
    for (int i = 0; i < 10; ++i) {
      osc.FactorMassMatrix(a);
      osc.Update(j, jdqd, b, g);
      osc.ComputeForce(ref, force);
      osc.ComputeTorque(force, torque);
    }
  });
  EXPECT_EQ(count, 0);
  EXPECT_EQ(osc.rank(), 3);
}

TEST(OperationalSpaceReference, RejectsBadInput) {
  EXPECT_THROW(OperationalSpaceReference(0, 1), std::invalid_argument);
  EXPECT_THROW(OperationalSpaceReference(2, 0), std::invalid_argument);
  EXPECT_THROW(OperationalSpaceReference(2, 1, -1.0), std::invalid_argument);
  OperationalSpaceReference osc(2, 1);
  Eigen::VectorXd f(1), t(2);
  EXPECT_THROW(osc.Update(Eigen::MatrixXd::Zero(1, 2), Eigen::VectorXd::Zero(1),
                          Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)),
               std::invalid_argument);  // not factored yet
  EXPECT_THROW(osc.ComputeForce(Eigen::VectorXd::Zero(1), f), std::invalid_argument);
  EXPECT_THROW(osc.FactorMassMatrix(Eigen::MatrixXd::Identity(3, 3)), std::invalid_argument);
  EXPECT_THROW(osc.FactorMassMatrix(-Eigen::MatrixXd::Identity(2, 2)), std::invalid_argument);
  osc.FactorMassMatrix(Eigen::MatrixXd::Identity(2, 2));
  EXPECT_THROW(osc.Update(Eigen::MatrixXd::Zero(2, 2), Eigen::VectorXd::Zero(1),
                          Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)),
               std::invalid_argument);
  osc.Update(Eigen::MatrixXd::Ones(1, 2), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(2),
             Eigen::VectorXd::Zero(2));
  Eigen::VectorXd wrong(3);
  EXPECT_THROW(osc.ComputeTorque(f, wrong), std::invalid_argument);
}

}  // namespace
}  // namespace dac::control
