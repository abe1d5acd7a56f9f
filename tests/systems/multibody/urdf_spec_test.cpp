// Tests of internal::ParseUrdf / CheckMassProperties: the shipped models are physically valid,
// degenerate rigid bodies (a point mass, a thin rod) load and give the right dynamics, and
// malformed URDFs give errors that name the source, line, and the link or joint at fault.
#include "dac/systems/multibody/internal/urdf_spec.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "dac/systems/multibody/robot_model.h"
#include "support/text_file.h"

namespace dac::multibody::internal {
namespace {

using test_support::ReadFile;

template <typename F>
void ExpectUrdfError(F f, const std::string& pattern) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one matching /" << pattern << "/";
  } catch (const UrdfError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern)))
        << "message: " << e.what() << "\npattern: " << pattern;
  }
}

// A two-link robot whose second link's inertial and joint can be replaced.
std::string Robot(const std::string& inertial, const std::string& joint_type = "revolute",
                  const std::string& parent = "base") {
  return R"(<?xml version="1.0"?>
<robot name="r">
  <link name="base"/>
  <joint name="j1" type=")" +
         joint_type + R"(">
    <parent link=")" +
         parent + R"("/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="arm">
)" + inertial +
         R"(
  </link>
</robot>)";
}

std::string Inertial(const std::string& mass, const std::string& ixx, const std::string& iyy,
                     const std::string& izz, const std::string& ixy = "0",
                     const std::string& ixz = "0", const std::string& iyz = "0") {
  return R"(    <inertial><mass value=")" + mass + R"("/><inertia ixx=")" + ixx + R"(" iyy=")" +
         iyy + R"(" izz=")" + izz + R"(" ixy=")" + ixy + R"(" ixz=")" + ixz + R"(" iyz=")" + iyz +
         R"("/></inertial>)";
}

// A planar arm of two point masses (zero rotational inertia, as in Drake's Cassie model): joints
// about z, m1 = 2 kg at 0.3 m along link 1 (0.5 m long), m2 = 1.5 kg at 0.25 m along link 2.
constexpr const char* kPointMassArm = R"(<?xml version="1.0"?>
<robot name="point_masses">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <link name="l1"><inertial><origin xyz="0.3 0 0"/><mass value="2"/>
    <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <link name="l2"><inertial><origin xyz="0.25 0 0"/><mass value="1.5"/>
    <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>)";

TEST(UrdfSpec, EveryShippedUrdfHasPhysicallyValidInertias) {
  const std::filesystem::path dir =
      std::filesystem::path(DAC_SOURCE_DIR) / "systems/multibody/models";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".urdf") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const UrdfSpec spec = ParseUrdf(ReadFile(entry.path()), entry.path().string());
    int massive = 0;
    for (const LinkSpec& l : spec.links) {
      if (!l.has_mass) continue;
      ++massive;
      SCOPED_TRACE(l.name);
      EXPECT_GT(l.mass, 0.0);
      // Checked here independently of CheckMassProperties.
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(l.inertia);
      const Eigen::Vector3d p = eig.eigenvalues();
      EXPECT_GT(p.minCoeff(), 0.0);
      EXPECT_GE(p[0] + p[1], p[2]);
      EXPECT_GE(p[0] + p[2], p[1]);
      EXPECT_GE(p[1] + p[2], p[0]);
      EXPECT_EQ(CheckMassProperties(l.mass, l.inertia), "");
    }
    EXPECT_GT(massive, 0);
  }
  EXPECT_GE(files, 3);  // lwr4plus, planar2, planar3
}

TEST(UrdfSpec, LinksAreDepthFirstWithJointFrames) {
  const std::string xml =
      ReadFile(std::filesystem::path(DAC_SOURCE_DIR) / "systems/multibody/models/lwr4plus.urdf");
  const UrdfSpec spec = ParseUrdf(xml, "lwr4plus.urdf");
  ASSERT_EQ(spec.links.size(), 9u);
  EXPECT_EQ(spec.links[0].name, "base");
  EXPECT_EQ(spec.links[0].parent_joint, -1);
  for (std::size_t i = 1; i < spec.links.size(); ++i) {
    const JointSpec& j = spec.joints[spec.links[i].parent_joint];
    EXPECT_EQ(j.child_link, static_cast<int>(i));
    EXPECT_EQ(j.parent_link, static_cast<int>(i) - 1);
  }
  EXPECT_FALSE(spec.links.back().has_mass);  // the tool frame
  EXPECT_NEAR(spec.joints[spec.links[5].parent_joint].origin.translation().z(), 0.20, 1e-15);
}

TEST(UrdfSpec, AcceptsAValidRobot) {
  const UrdfSpec spec = ParseUrdf(Robot(Inertial("1", "0.01", "0.01", "0.01")), "ok.urdf");
  EXPECT_EQ(spec.name, "r");
  EXPECT_EQ(spec.links.size(), 2u);
}

TEST(UrdfSpec, RejectsMissingParentNamingJointAndLink) {
  ExpectUrdfError(
      [] {
        ParseUrdf(Robot(Inertial("1", "0.01", "0.01", "0.01"), "revolute", "torso"), "m.urdf");
      },
      R"(^m\.urdf:4: URDF rejected: .*parent link \[torso\] of joint \[j1\] not found)");
}

TEST(UrdfSpec, RejectsNonPositiveMassNamingLink) {
  ExpectUrdfError([] { ParseUrdf(Robot(Inertial("0", "0.01", "0.01", "0.01")), "m.urdf"); },
                  R"(^m\.urdf:10: link 'arm': non-positive mass 0 kg)");
  ExpectUrdfError([] { ParseUrdf(Robot(Inertial("-1.5", "0.01", "0.01", "0.01")), "m.urdf"); },
                  R"(link 'arm': non-positive mass -1\.5 kg)");
}

TEST(UrdfSpec, RejectsANegativePrincipalMomentNamingLinkAndMoments) {
  ExpectUrdfError(
      [] { ParseUrdf(Robot(Inertial("1", "0.01", "0.01", "0.01", "0.02")), "m.urdf"); },
      R"(^m\.urdf:10: link 'arm': inertia is not physically valid \(negative principal moment: principal moments -0\.01, 0\.01, 0\.03\))");
  ExpectUrdfError(
      [] { ParseUrdf(Robot(Inertial("1", "-0.01", "0.02", "0.02")), "m.urdf"); },
      R"(link 'arm': .*negative principal moment: principal moments -0\.01, 0\.02, 0\.02)");
}

TEST(UrdfSpec, AcceptsAPointMass) {
  const UrdfSpec spec = ParseUrdf(Robot(Inertial("1.2", "0", "0", "0")), "point.urdf");
  ASSERT_EQ(spec.links.size(), 2u);
  EXPECT_TRUE(spec.links[1].has_mass);
  EXPECT_EQ(spec.links[1].mass, 1.2);
  EXPECT_EQ(spec.links[1].inertia, Eigen::Matrix3d::Zero());
  EXPECT_EQ(CheckMassProperties(1.2, Eigen::Matrix3d::Zero()), "");
}

TEST(UrdfSpec, AcceptsAThinRodAlongAnyAxis) {
  // m = 0.6 kg, L = 0.5 m: m L² / 12 = 0.0125 about the two axes across the rod, 0 along it.
  EXPECT_NO_THROW(ParseUrdf(Robot(Inertial("0.6", "0.0125", "0.0125", "0")), "rod.urdf"));
  EXPECT_NO_THROW(ParseUrdf(Robot(Inertial("0.6", "0", "0.0125", "0.0125")), "rod.urdf"));
  // Along (1, 1, 0)/√2: I = m L²/12 (1 − d dᵀ) has products of inertia and one zero moment.
  EXPECT_NO_THROW(
      ParseUrdf(Robot(Inertial("0.6", "0.00625", "0.00625", "0.0125", "-0.00625")), "rod.urdf"));
}

// The mass matrix of two point masses on a planar two-link arm (q2 the relative angle):
//   A11 = m1 c1² + m2 (l1² + c2² + 2 l1 c2 cos q2),  A12 = m2 (c2² + l1 c2 cos q2),  A22 = m2 c2².
TEST(UrdfSpec, PointMassArmHasTheAnalyticMassMatrix) {
  const RobotModel model = RobotModel::FromUrdfString(kPointMassArm, {}, "point_masses.urdf");
  ASSERT_EQ(model.num_joints(), 2);
  EXPECT_EQ(model.total_mass(), 3.5);
  RobotWorkspace ws = model.MakeWorkspace();
  const double m1 = 2.0, c1 = 0.3, l1 = 0.5, m2 = 1.5, c2 = 0.25;
  for (const double q2 : {0.0, 0.7, -2.1, 3.0}) {
    SCOPED_TRACE(q2);
    const Eigen::Vector2d q(0.4, q2);
    Eigen::Matrix2d expected;
    expected(0, 0) = m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * std::cos(q2));
    expected(0, 1) = expected(1, 0) = m2 * (c2 * c2 + l1 * c2 * std::cos(q2));
    expected(1, 1) = m2 * c2 * c2;
    Eigen::MatrixXd a(2, 2);
    model.MassMatrix(ws, q, a);
    EXPECT_LT((a - expected).cwiseAbs().maxCoeff(), 1e-14) << a;
    // Positive definite (each joint moves a mass off its axis): the forward dynamics solve
    // A q̈ + b = τ (g = 0: gravity is along the joint axes).
    const Eigen::Vector2d v(0.3, -0.2), tau(1.0, 0.5);
    Eigen::VectorXd qdd(2), b(2);
    model.ForwardDynamics(ws, q, v, tau, Vector6d::Zero(), qdd);
    model.Coriolis(ws, q, v, b);
    EXPECT_LT((expected * qdd + b - tau).norm(), 1e-12) << qdd.transpose();
  }
}

// A point mass on its own joint's axis loads (it is valid physics), but that joint moves no
// inertia: A is singular and the forward dynamics say so.
TEST(UrdfSpec, PointMassOnItsJointAxisGivesASingularMassMatrixThatIsReported) {
  const RobotModel model =
      RobotModel::FromUrdfString(Robot(Inertial("1", "0", "0", "0")), {}, "on_axis.urdf");
  RobotWorkspace ws = model.MakeWorkspace();
  Eigen::VectorXd qdd(1);
  try {
    model.ForwardDynamics(ws, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1),
                          Eigen::VectorXd::Ones(1), Vector6d::Zero(), qdd);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(std::string(e.what()).find("not positive definite") != std::string::npos)
        << e.what();
  }
}

TEST(UrdfSpec, RejectsInertiaBreakingTriangleInequalityNamingMoments) {
  ExpectUrdfError(
      [] { ParseUrdf(Robot(Inertial("1", "0.01", "0.01", "0.03")), "lwr4plus.urdf"); },
      R"(^lwr4plus\.urdf:10: link 'arm': inertia is not physically valid \(principal moments 0\.01, 0\.01, 0\.03 break the triangle inequality\))");
}

TEST(UrdfSpec, RejectsUnknownJointType) {
  ExpectUrdfError([] { ParseUrdf(Robot(Inertial("1", "0.01", "0.01", "0.01"), "ball"), "m.urdf"); },
                  R"(^m\.urdf:4: URDF rejected: .*[Jj]oint \[j1\] has no known type \[ball\])");
}

TEST(UrdfSpec, RejectsUnsupportedJointTypeNamingIt) {
  ExpectUrdfError(
      [] { ParseUrdf(Robot(Inertial("1", "0.01", "0.01", "0.01"), "floating"), "m.urdf"); },
      R"(^m\.urdf:4: joint 'j1': joint type 'floating' is not supported \(supported: revolute, continuous, prismatic, fixed\))");
  ExpectUrdfError(
      [] { ParseUrdf(Robot(Inertial("1", "0.01", "0.01", "0.01"), "planar"), "m.urdf"); },
      R"(joint 'j1': joint type 'planar' is not supported)");
}

TEST(UrdfSpec, RejectsMovableJointWithoutMass) {
  ExpectUrdfError([] { ParseUrdf(Robot(""), "m.urdf"); }, R"(joint 'j1': moves no link with mass)");
}

TEST(UrdfSpec, RejectsTextThatIsNotUrdf) {
  ExpectUrdfError([] { ParseUrdf("<robot name='x'><link name='a'", "bad.urdf"); },
                  R"(^bad\.urdf: URDF rejected: )");
  ExpectUrdfError([] { ParseUrdf("", "empty.urdf"); }, R"(^empty\.urdf: URDF rejected: )");
}

RC_GTEST_PROP(UrdfSpec, CheckMassPropertiesAcceptsEveryRealBody, ()) {
  // Any positive point masses make a valid inertia about their centre; on one line (a rod) it has
  // a zero moment, all at one place (a point mass) it is zero.
  const int shape = *rc::gen::inRange(0, 3);  // 0: anywhere, 1: on a line, 2: at one place
  const int n = *rc::gen::inRange(4, 10);
  Eigen::Matrix3Xd p(3, n);
  Eigen::VectorXd m(n);
  Eigen::Vector3d direction;
  for (int k = 0; k < 3; ++k) direction[k] = *rc::gen::inRange(-1000, 1001) * 1e-3;
  RC_PRE(direction.norm() > 0.1);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) p(k, i) = *rc::gen::inRange(-1000, 1001) * 1e-3;
    if (shape == 1) p.col(i) = p(0, i) * direction;
    if (shape == 2) p.col(i) = direction;
    m[i] = *rc::gen::inRange(1, 1001) * 1e-3;
  }
  const Eigen::Vector3d c = p * m / m.sum();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d r = p.col(i) - c;
    inertia += m[i] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  RC_ASSERT(CheckMassProperties(m.sum(), inertia) == "");
}

}  // namespace
}  // namespace dac::multibody::internal
