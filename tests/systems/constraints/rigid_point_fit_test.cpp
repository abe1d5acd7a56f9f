// Properties of RigidPointFit: the fit recovers a rigid motion of the reference exactly (M = 1
// translation, M = 2 the minimal rotation, M ≥ 3 Kabsch), invalid measurements are refused
// without touching the output, and a bad reference is named with its owner.
#include "dac/systems/constraints/rigid_point_fit.h"

#include <cmath>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <Eigen/Geometry>

#include "test_clouds.h"

namespace dac::constraints {
namespace {

using testing::GenReal;
using testing::GenUnitVector;
using testing::ThrowMessage;

Eigen::Matrix3d GenRotation() {
  return Eigen::AngleAxisd(GenReal(-3.0, 3.0), GenUnitVector()).toRotationMatrix();
}

Eigen::VectorXd Flat(const Eigen::Matrix3Xd& m) {
  return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
}

RC_GTEST_PROP(RigidPointFit, KabschRecoversARigidMotionOfThreeOrMorePoints, ()) {
  const int m = *rc::gen::inRange(3, 40);
  Eigen::Matrix3Xd reference(3, m);
  reference.col(0) << 0.1, 0.0, 0.0;
  reference.col(1) << -0.05, 0.087, 0.0;
  reference.col(2) << -0.05, -0.087, 0.02;
  for (int k = 3; k < m; ++k) {
    reference.col(k) = Eigen::Vector3d(GenReal(-0.1, 0.1), GenReal(-0.1, 0.1), GenReal(-0.1, 0.1));
  }
  const RigidPointFit fit(reference, "test");
  const Eigen::Matrix3d rotation = GenRotation();
  const Eigen::Vector3d c(GenReal(-1, 1), GenReal(-1, 1), GenReal(-1, 1));
  Eigen::Matrix3Xd measured = rotation * (reference.colwise() - fit.reference_centroid());
  measured.colwise() += c;
  MarkerTransform out;
  RC_ASSERT(fit.Fit(Flat(measured), Eigen::VectorXd(), Eigen::VectorXd(), &out));
  RC_ASSERT(out.valid);
  RC_ASSERT((out.rotation - rotation).cwiseAbs().maxCoeff() <= 1e-9);
  RC_ASSERT((out.centroid - c).cwiseAbs().maxCoeff() <= 1e-12);
}

RC_GTEST_PROP(RigidPointFit, TwoPointsGiveTheMinimalRotationOfTheirAxis, ()) {
  const Eigen::Matrix3Xd reference = (Eigen::Matrix3Xd(3, 2) << 0, 0.1, 0, 0, 0, 0.05).finished();
  const RigidPointFit fit(reference, "test");
  const Eigen::Vector3d axis = GenUnitVector();
  Eigen::Matrix3Xd measured(3, 2);
  const Eigen::Vector3d c(GenReal(-1, 1), GenReal(-1, 1), GenReal(-1, 1));
  const double half = 0.5 * (reference.col(1) - reference.col(0)).norm();
  measured.col(0) = c - half * axis;
  measured.col(1) = c + half * axis;
  MarkerTransform out;
  RC_PRE(axis.dot((reference.col(1) - reference.col(0)).normalized()) > -0.999);
  RC_ASSERT(fit.Fit(Flat(measured), Eigen::VectorXd(), Eigen::VectorXd(), &out));
  const Eigen::Vector3d moved = out.rotation * (reference.col(1) - reference.col(0)).normalized();
  RC_ASSERT((moved - axis).norm() <= 1e-9);
  RC_ASSERT((out.centroid - c).norm() <= 1e-12);
  // minimal: the rotation's axis is perpendicular to both directions
  const Eigen::AngleAxisd aa(out.rotation);
  if (aa.angle() > 1e-6) {
    RC_ASSERT(std::abs(aa.axis().dot(axis)) <= 1e-6);
  }
}

TEST(RigidPointFit, OnePointIsATranslation) {
  const RigidPointFit fit(Eigen::Vector3d(1, 2, 3), "test");
  MarkerTransform out;
  ASSERT_TRUE(fit.Fit(Eigen::Vector3d(2, 2, 2), Eigen::VectorXd(), Eigen::VectorXd(), &out));
  EXPECT_EQ(out.rotation, Eigen::Matrix3d::Identity());
  EXPECT_EQ(out.centroid, Eigen::Vector3d(2, 2, 2));
}

TEST(RigidPointFit, NonFiniteOrCoincidentMeasurementsAreRefusedAndTheOutputKept) {
  const Eigen::Matrix3Xd reference = (Eigen::Matrix3Xd(3, 2) << 0, 0.1, 0, 0, 0, 0).finished();
  const RigidPointFit fit(reference, "test");
  MarkerTransform out;
  out.centroid = Eigen::Vector3d(7, 7, 7);
  Eigen::VectorXd nan = Flat(reference);
  nan[4] = std::nan("");
  EXPECT_FALSE(fit.Fit(nan, Eigen::VectorXd(), Eigen::VectorXd(), &out));
  const Eigen::VectorXd same = Eigen::VectorXd::Zero(6);
  EXPECT_FALSE(fit.Fit(same, Eigen::VectorXd(), Eigen::VectorXd(), &out));
  EXPECT_EQ(out.centroid, Eigen::Vector3d(7, 7, 7));
  EXPECT_FALSE(out.valid);
  EXPECT_THAT(ThrowMessage([&] {
                fit.Fit(Eigen::VectorXd::Zero(3), Eigen::VectorXd(), Eigen::VectorXd(), &out);
              }),
              ::testing::HasSubstr("markers has 3 entries"));
}

TEST(RigidPointFit, BadReferencesNameTheOwner) {
  EXPECT_THAT(ThrowMessage([] { RigidPointFit(Eigen::Matrix3Xd(3, 0), "Owner"); }),
              ::testing::HasSubstr("Owner: reference_markers has 0 markers"));
  EXPECT_THAT(ThrowMessage([] { RigidPointFit(Eigen::Matrix3Xd::Zero(3, 2), "Owner"); }),
              ::testing::HasSubstr("Owner: the 2 reference markers coincide"));
  Eigen::Matrix3Xd line(3, 3);
  line << 0, 1, 2, 0, 0, 0, 0, 0, 0;
  EXPECT_THAT(ThrowMessage([&] { RigidPointFit(line, "Owner"); }),
              ::testing::HasSubstr("collinear"));
  Eigen::Matrix3Xd bad = Eigen::Matrix3Xd::Zero(3, 1);
  bad(1, 0) = std::nan("");
  EXPECT_THAT(ThrowMessage([&] { RigidPointFit(bad, "Owner"); }),
              ::testing::HasSubstr("not finite"));
}

}  // namespace
}  // namespace dac::constraints
