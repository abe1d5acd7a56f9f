// Tests of RobotModel: closed forms (planar 2-link arm), the DH table (LWR), finite differences,
// Simbody's own operators (dac::simbody's SimbodyModel, the Simbody tree built from the same
// parsed URDF), energy conservation, gravity compensation, and input errors.
#include "dac/systems/multibody/robot_model.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <regex>

#include "dac/systems/multibody/simbody/simbody_model.h"

namespace dac::multibody {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

std::string ModelPath(const std::string& file) {
  return std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/" + file;
}

const RobotModel& Lwr() {
  static const RobotModel model = RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"));
  return model;
}

RobotModelOptions PlanarOptions() {
  RobotModelOptions o;
  o.gravity = Vector3d(0, -9.81, 0);
  return o;
}

const RobotModel& Planar2() {
  static const RobotModel model =
      RobotModel::FromUrdfFile(ModelPath("planar2.urdf"), PlanarOptions());
  return model;
}

const RobotModel& Planar3() {
  static const RobotModel model =
      RobotModel::FromUrdfFile(ModelPath("planar3.urdf"), PlanarOptions());
  return model;
}

// Simbody's operators on the Simbody tree of a model, with a workspace of its own.
struct SimbodyReference {
  explicit SimbodyReference(const RobotModel& m) : model(m), ws(model.MakeWorkspace()) {}
  simbody::SimbodyModel model;
  simbody::SimbodyWorkspace ws;
};

// A random vector with entries uniform in [-scale, scale] (rapidcheck, 1e-5 resolution).
VectorXd GenVector(int n, double scale) {
  VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = *rc::gen::inRange(-100000, 100001) * 1e-5 * scale;
  return x;
}

// Error-message matcher: the thrown message must match `pattern` (ECMAScript regex).
template <typename Exception, typename F>
void ExpectThrowMatching(F f, const std::string& pattern) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one matching /" << pattern << "/";
  } catch (const Exception& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern)))
        << "message: " << e.what() << "\npattern: " << pattern;
  }
}

// ---------------------------------------------------------------------------------------------
TEST(RobotModel, LwrJointTableMatchesReference) {
  const RobotModel& m = Lwr();
  EXPECT_EQ(m.name(), "lwr4plus");
  ASSERT_EQ(m.num_joints(), 7);
  EXPECT_EQ(m.joint_names(), (std::vector<std::string>{"A1", "A2", "E1", "A3", "A4", "A5", "A6"}));
  const double d170 = 170.0 * M_PI / 180.0, d120 = 120.0 * M_PI / 180.0;
  VectorXd upper(7), effort(7), velocity(7);
  upper << d170, d120, d170, d120, d170, d120, d170;
  effort << 176, 176, 100, 100, 100, 38, 38;
  velocity << 110, 110, 128, 128, 204, 184, 184;
  velocity *= M_PI / 180.0;
  EXPECT_LT((m.position_upper_limits() - upper).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((m.position_lower_limits() + upper).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((m.effort_limits() - effort).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((m.velocity_limits() - velocity).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_EQ(m.joint_damping(), VectorXd::Zero(7));
  EXPECT_EQ(m.link_names().front(), "base");
  EXPECT_EQ(m.link_names().back(), "tool");
  EXPECT_EQ(m.tool().link, m.FindLink("tool"));
  EXPECT_NEAR(m.total_mass(), 4 * 2.303 + 1.601 + 1.493 + 0.109, 1e-12);
  EXPECT_EQ(m.joints()[1].axis, Vector3d(0, -1, 0));
  EXPECT_EQ(m.joints()[1].parent_link, "link_1");
  EXPECT_EQ(m.joints()[1].type, JointType::kRevolute);
}

TEST(RobotModel, LwrToolIsAtTheDhFlangeAtZero) {
  RobotWorkspace ws = Lwr().MakeWorkspace();
  const Eigen::Isometry3d x = Lwr().LinkPose(ws, VectorXd::Zero(7), Lwr().FindLink("tool"));
  EXPECT_LT((x.translation() - Vector3d(0, 0, 0.31 + 0.40 + 0.39 + 0.078)).norm(), 1e-12);
  EXPECT_LT((x.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

// Standard DH forward kinematics of the LWR 4+ (reference §Kinematics), flange 0.078 past joint 7.
Eigen::Isometry3d DhFlange(const VectorXd& q) {
  const double d[7] = {0.31, 0, 0.40, 0, 0.39, 0, 0};
  const double alpha[7] = {M_PI / 2, -M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, 0};
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    t = t * Eigen::AngleAxisd(q[i], Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, d[i]) *
        Eigen::AngleAxisd(alpha[i], Vector3d::UnitX());
  }
  return t * Eigen::Translation3d(0, 0, 0.078);
}

RC_GTEST_PROP(RobotModel, LwrToolPoseMatchesDhTable, ()) {
  const VectorXd q = GenVector(7, M_PI);
  RobotWorkspace ws = Lwr().MakeWorkspace();
  const Eigen::Isometry3d x = Lwr().LinkPose(ws, q, Lwr().FindLink("tool"));
  const Eigen::Isometry3d dh = DhFlange(q);
  RC_ASSERT((x.translation() - dh.translation()).norm() < 1e-12);
  RC_ASSERT((x.linear() - dh.linear()).norm() < 1e-12);
}

// Closed form of the planar 2-link arm (planar2.urdf's figures), gravity along −y.
RC_GTEST_PROP(RobotModel, Planar2MatchesClosedFormMassCoriolisGravity, ()) {
  const VectorXd q = GenVector(2, M_PI), v = GenVector(2, 5.0);
  const double m1 = 1.5, lc1 = 0.25, i1 = 0.031484375, l1 = 0.5;
  const double m2 = 1.0, lc2 = 0.2, i2 = 0.0134895833, g0 = 9.81;
  const double c1 = std::cos(q[0]), c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double c12 = std::cos(q[0] + q[1]);
  Eigen::Matrix2d a;
  a(0, 0) = i1 + i2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2);
  a(0, 1) = a(1, 0) = i2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
  a(1, 1) = i2 + m2 * lc2 * lc2;
  const double h = m2 * l1 * lc2 * s2;
  const Eigen::Vector2d b(-h * (2 * v[0] * v[1] + v[1] * v[1]), h * v[0] * v[0]);
  const Eigen::Vector2d g((m1 * lc1 + m2 * l1) * g0 * c1 + m2 * lc2 * g0 * c12,
                          m2 * lc2 * g0 * c12);

  RobotWorkspace ws = Planar2().MakeWorkspace();
  RobotDynamics out(2);
  Planar2().ComputeDynamics(ws, q, v, out);
  RC_ASSERT((out.mass_matrix - a).cwiseAbs().maxCoeff() < 1e-9);
  RC_ASSERT((out.coriolis - b).cwiseAbs().maxCoeff() < 1e-9);
  RC_ASSERT((out.gravity - g).cwiseAbs().maxCoeff() < 1e-9);
  // End effector at the tip, and its closed-form Jacobian.
  const double s1 = std::sin(q[0]), s12 = std::sin(q[0] + q[1]);
  const double l2 = 0.4;
  RC_ASSERT((out.tool_position - Vector3d(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0)).norm() <
            1e-12);
  Eigen::Matrix<double, 3, 2> j;
  j << -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12, 0, 0;
  RC_ASSERT((out.tool_jacobian - j).cwiseAbs().maxCoeff() < 1e-12);
}

RC_GTEST_PROP(RobotModel, StationJacobianMatchesCentralDifference, ()) {
  const RobotModel& m = Lwr();
  const VectorXd q = GenVector(7, 2.0);
  const Station s{*rc::gen::inRange(1, static_cast<int>(m.link_names().size())), GenVector(3, 0.1)};
  RobotWorkspace ws = m.MakeWorkspace();
  MatrixXd j(3, 7);
  m.StationJacobian(ws, q, s, j);
  const double h = 1e-6;
  for (int k = 0; k < 7; ++k) {
    VectorXd qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    const Vector3d fd = (m.StationPosition(ws, qp, s) - m.StationPosition(ws, qm, s)) / (2 * h);
    RC_ASSERT((fd - j.col(k)).norm() < 1e-8);
  }
}

RC_GTEST_PROP(RobotModel, SpatialJacobianMatchesCentralDifference, ()) {
  const RobotModel& m = Lwr();
  const VectorXd q = GenVector(7, 2.0);
  const Station s{m.tool().link, GenVector(3, 0.1)};
  RobotWorkspace ws = m.MakeWorkspace();
  MatrixXd j(6, 7), jt(3, 7);
  m.SpatialJacobian(ws, q, s, j);
  m.StationJacobian(ws, q, s, jt);
  RC_ASSERT((j.bottomRows(3) - jt).cwiseAbs().maxCoeff() < 1e-15);
  const double h = 1e-6;
  for (int k = 0; k < 7; ++k) {
    VectorXd qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    const Eigen::Matrix3d dr =
        m.LinkPose(ws, qp, s.link).linear() * m.LinkPose(ws, qm, s.link).linear().transpose();
    const Eigen::AngleAxisd aa(dr);
    const Vector3d w = aa.axis() * aa.angle() / (2 * h);
    RC_ASSERT((w - j.col(k).head<3>()).norm() < 1e-8);
  }
}

RC_GTEST_PROP(RobotModel, BiasAccelerationMatchesCentralDifference, ()) {
  const RobotModel& m = Lwr();
  const VectorXd q = GenVector(7, 2.0), v = GenVector(7, 2.0);
  const Station s{m.tool().link, GenVector(3, 0.1)};
  RobotWorkspace ws = m.MakeWorkspace();
  const Vector3d bias = m.StationBiasAcceleration(ws, q, v, s);
  // J̇ q̇ = d/dt (J(q) q̇) along q(t) = q + t q̇.
  const double h = 1e-6;
  MatrixXd jp(3, 7), jm(3, 7);
  m.StationJacobian(ws, q + h * v, s, jp);
  m.StationJacobian(ws, q - h * v, s, jm);
  const Vector3d fd = (jp - jm) * v / (2 * h);
  RC_ASSERT((fd - bias).norm() < 1e-6 * (1 + bias.norm()));
  // And the velocity is J q̇.
  MatrixXd j(3, 7);
  m.StationJacobian(ws, q, s, j);
  RC_ASSERT((m.StationVelocity(ws, q, v, s) - j * v).norm() < 1e-12);
}

RC_GTEST_PROP(RobotModel, LwrMassMatrixIsSymmetricPositiveDefinite, ()) {
  const VectorXd q = GenVector(7, M_PI);
  RobotWorkspace ws = Lwr().MakeWorkspace();
  MatrixXd a(7, 7);
  Lwr().MassMatrix(ws, q, a);
  RC_ASSERT((a - a.transpose()).cwiseAbs().maxCoeff() == 0.0);
  Eigen::SelfAdjointEigenSolver<MatrixXd> eig(a);
  // The smallest eigenvalue is bounded by A(7,7) = link 7's Izz = 8.72e-5 kg m².
  RC_ASSERT(eig.eigenvalues().minCoeff() > 1e-6);
}

RC_GTEST_PROP(RobotModel, CoriolisIsQuadraticInVelocity, ()) {
  const VectorXd q = GenVector(7, M_PI), v = GenVector(7, 2.0);
  RobotWorkspace ws = Lwr().MakeWorkspace();
  VectorXd b1(7), b2(7), b0(7);
  Lwr().Coriolis(ws, q, v, b1);
  Lwr().Coriolis(ws, q, 2.0 * v, b2);
  Lwr().Coriolis(ws, q, VectorXd::Zero(7), b0);
  RC_ASSERT((b2 - 4.0 * b1).cwiseAbs().maxCoeff() < 1e-10);
  RC_ASSERT(b0.cwiseAbs().maxCoeff() == 0.0);
}

// Every quantity against Simbody's own (allocating) operators on the same Simbody tree.
RC_GTEST_PROP(RobotModel, LwrDynamicsMatchSimbodyOperators, ()) {
  const RobotModel& m = Lwr();
  const VectorXd q = GenVector(7, M_PI), v = GenVector(7, 2.0);
  const Station s{*rc::gen::inRange(1, static_cast<int>(m.link_names().size())), GenVector(3, 0.1)};
  RobotWorkspace ws = m.MakeWorkspace();
  static SimbodyReference reference(m);
  RobotDynamics ours(7), simbody(7);
  m.ComputeDynamics(ws, q, v, s, ours);
  reference.model.ComputeDynamics(reference.ws, q, v, s, simbody);
  RC_ASSERT((ours.mass_matrix - simbody.mass_matrix).cwiseAbs().maxCoeff() < 1e-12);
  RC_ASSERT((ours.coriolis - simbody.coriolis).cwiseAbs().maxCoeff() < 1e-11);
  RC_ASSERT((ours.gravity - simbody.gravity).cwiseAbs().maxCoeff() < 1e-11);
  RC_ASSERT((ours.tool_position - simbody.tool_position).norm() < 1e-14);
  RC_ASSERT((ours.tool_velocity - simbody.tool_velocity).norm() < 1e-13);
  RC_ASSERT((ours.tool_jacobian - simbody.tool_jacobian).cwiseAbs().maxCoeff() < 1e-14);
  RC_ASSERT((ours.tool_bias_acceleration - simbody.tool_bias_acceleration).norm() < 1e-12);
  // The separate queries give the same as the one-call version.
  MatrixXd a(7, 7);
  VectorXd b(7), g(7);
  m.MassMatrix(ws, q, a);
  m.Coriolis(ws, q, v, b);
  m.Gravity(ws, q, g);
  RC_ASSERT(a == ours.mass_matrix && b == ours.coriolis && g == ours.gravity);
}

// A tree with every joint kind the loader takes: revolute and continuous about skew axes,
// prismatic along a skew axis, a fixed joint, rotated joint origins, and a branch (two children
// of one link), so the own forward kinematics meets each case Simbody's mobilizers handle.
constexpr const char* kMixedTreeUrdf = R"(<?xml version="1.0"?>
<robot name="mixed">
  <link name="base"/>
  <link name="a"><inertial><mass value="2.0"/><origin xyz="0.05 0.01 0.2"/>
    <inertia ixx="0.03" iyy="0.04" izz="0.02" ixy="0.001" ixz="0.002" iyz="-0.001"/></inertial></link>
  <link name="b"><inertial><mass value="1.5"/><origin xyz="0.1 -0.02 0.03"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0.001" iyz="0"/></inertial></link>
  <link name="c"><inertial><mass value="0.8"/><origin xyz="0 0.04 0.1"/>
    <inertia ixx="0.004" iyy="0.005" izz="0.003" ixy="0" ixz="0" iyz="0.0005"/></inertial></link>
  <link name="d"><inertial><mass value="0.5"/><origin xyz="0.02 0 0.05"/>
    <inertia ixx="0.002" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="e"><inertial><mass value="0.3"/><origin xyz="0.01 0.02 0.03"/>
    <inertia ixx="0.001" iyy="0.0012" izz="0.0008" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.5"/><axis xyz="0.3 0.4 0.866"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0 0.05 0.4" rpy="-0.4 0.1 0.2"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/></joint>
  <joint name="weld" type="fixed"><parent link="b"/><child link="c"/>
    <origin xyz="0.2 0 0.1" rpy="0.7 0 -0.3"/></joint>
  <joint name="j3" type="continuous"><parent link="c"/><child link="d"/>
    <origin xyz="0 0.1 0.2" rpy="0 0.5 0"/><axis xyz="1 0 0"/></joint>
  <joint name="j4" type="revolute"><parent link="b"/><child link="e"/>
    <origin xyz="-0.1 0.2 0" rpy="0.2 0.2 0.2"/><axis xyz="0 -0.6 0.8"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
</robot>)";

RC_GTEST_PROP(RobotModel, MixedTreeKinematicsAndDynamicsMatchSimbody, ()) {
  RobotModelOptions options;
  options.gravity = Vector3d(0.5, -1.0, -9.81);
  static const RobotModel m = RobotModel::FromUrdfString(kMixedTreeUrdf, options, "mixed.urdf");
  const int n = m.num_joints();
  RC_ASSERT(n == 4);
  VectorXd q = GenVector(n, M_PI), v = GenVector(n, 2.0);
  q[1] *= 0.1;  // the slider, metres
  const Station s{*rc::gen::inRange(1, static_cast<int>(m.link_names().size())), GenVector(3, 0.1)};
  RobotWorkspace ws = m.MakeWorkspace();
  static SimbodyReference reference(m);
  RobotDynamics ours(n), simbody(n);
  m.ComputeDynamics(ws, q, v, s, ours);
  reference.model.ComputeDynamics(reference.ws, q, v, s, simbody);
  RC_ASSERT((ours.tool_position - simbody.tool_position).norm() < 1e-13);
  RC_ASSERT((ours.tool_velocity - simbody.tool_velocity).norm() < 1e-12);
  RC_ASSERT((ours.tool_jacobian - simbody.tool_jacobian).cwiseAbs().maxCoeff() < 1e-13);
  RC_ASSERT((ours.tool_bias_acceleration - simbody.tool_bias_acceleration).norm() < 1e-11);
  RC_ASSERT((ours.mass_matrix - simbody.mass_matrix).cwiseAbs().maxCoeff() < 1e-12);
  RC_ASSERT((ours.coriolis - simbody.coriolis).cwiseAbs().maxCoeff() < 1e-11);
  RC_ASSERT((ours.gravity - simbody.gravity).cwiseAbs().maxCoeff() < 1e-11);
  VectorXd qdd(n), qdd_simbody(n);
  const VectorXd tau = GenVector(n, 10.0);
  m.ForwardDynamics(ws, q, v, tau, Vector6d::Zero(), qdd);
  reference.model.ForwardDynamics(reference.ws, q, v, tau, Vector6d::Zero(), qdd_simbody);
  RC_ASSERT((qdd - qdd_simbody).cwiseAbs().maxCoeff() < 1e-8 * (1 + qdd.cwiseAbs().maxCoeff()));
  // Every link's pose: the station's world position is the pose applied to the point.
  for (int link = 1; link < static_cast<int>(m.link_names().size()); ++link) {
    const Station at{link, s.point};
    m.ComputeDynamics(ws, q, v, at, ours);
    RC_ASSERT((m.LinkPose(ws, q, link) * s.point - ours.tool_position).norm() < 1e-14);
    reference.model.ComputeDynamics(reference.ws, q, v, at, simbody);
    RC_ASSERT((ours.tool_position - simbody.tool_position).norm() < 1e-13);
    RC_ASSERT((ours.tool_velocity - simbody.tool_velocity).norm() < 1e-12);
  }
}

RC_GTEST_PROP(RobotModel, ForwardDynamicsMatchesSimbodyAndInvertsEquationOfMotion, ()) {
  RobotModelOptions options;
  options.joint_damping = GenVector(7, 1.0).cwiseAbs();
  options.tool_point = GenVector(3, 0.1);
  const RobotModel m = RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"), options);
  const VectorXd q = GenVector(7, M_PI), v = GenVector(7, 2.0), tau = GenVector(7, 20.0);
  Vector6d w;
  w << GenVector(3, 2.0), GenVector(3, 20.0);
  RobotWorkspace ws = m.MakeWorkspace();
  SimbodyReference reference(m);
  VectorXd qdd(7), qdd_simbody(7);
  m.ForwardDynamics(ws, q, v, tau, w, qdd);
  reference.model.ForwardDynamics(reference.ws, q, v, tau, w, qdd_simbody);
  RC_ASSERT((qdd - qdd_simbody).cwiseAbs().maxCoeff() < 1e-8 * (1 + qdd.cwiseAbs().maxCoeff()));
  // A q̈ + b + g = τ + J_toolᵀ w − D q̇, eq. (12).
  RobotDynamics d(7);
  m.ComputeDynamics(ws, q, v, d);
  MatrixXd j(6, 7);
  m.SpatialJacobian(ws, q, m.tool(), j);
  const VectorXd lhs = d.mass_matrix * qdd + d.coriolis + d.gravity;
  const VectorXd rhs = tau + j.transpose() * w - options.joint_damping.cwiseProduct(v);
  RC_ASSERT((lhs - rhs).cwiseAbs().maxCoeff() < 1e-9 * (1 + rhs.cwiseAbs().maxCoeff()));
}

RC_GTEST_PROP(RobotModel, GravityCompensationHoldsLwrStill, ()) {
  const RobotModel& m = Lwr();
  const VectorXd q = GenVector(7, 2.0);
  RobotWorkspace ws = m.MakeWorkspace();
  VectorXd g(7), qdd(7);
  m.Gravity(ws, q, g);
  m.ForwardDynamics(ws, q, VectorXd::Zero(7), g, Vector6d::Zero(), qdd);
  RC_ASSERT(qdd.cwiseAbs().maxCoeff() < 1e-10);
  // Without the compensation it falls.
  m.ForwardDynamics(ws, q, VectorXd::Zero(7), VectorXd::Zero(7), Vector6d::Zero(), qdd);
  RC_ASSERT(qdd.cwiseAbs().maxCoeff() > 0.1);
}

RC_GTEST_PROP(RobotModel, EnergyMatchesSimbody, ()) {
  const RobotModel& m = Lwr();
  const VectorXd q = GenVector(7, M_PI), v = GenVector(7, 2.0);
  RobotWorkspace ws = m.MakeWorkspace();
  static SimbodyReference reference(m);
  const double e = m.KineticEnergy(ws, q, v) + m.PotentialEnergy(ws, q);
  const double e_simbody = reference.model.KineticEnergy(reference.ws, q, v) +
                           reference.model.PotentialEnergy(reference.ws, q);
  RC_ASSERT(std::abs(e - e_simbody) < 1e-10);
}

// The passive model (no torque, no damping) conserves energy. Integrated with a fixed-step RK4
// written here, because the framework's simulator does not exist yet; the CVODE version of this
// test comes with the plant block.
double EnergyDriftRk4(const RobotModel& m, VectorXd q, VectorXd v, double t_end, double dt) {
  RobotWorkspace ws = m.MakeWorkspace();
  const int n = m.num_joints();
  const VectorXd zero = VectorXd::Zero(n);
  auto accel = [&](const VectorXd& qq, const VectorXd& vv) {
    VectorXd a(n);
    m.ForwardDynamics(ws, qq, vv, zero, Vector6d::Zero(), a);
    return a;
  };
  const double e0 = m.KineticEnergy(ws, q, v) + m.PotentialEnergy(ws, q);
  double worst = 0.0;
  for (double t = 0; t < t_end; t += dt) {
    const VectorXd k1q = v, k1v = accel(q, v);
    const VectorXd k2q = v + 0.5 * dt * k1v, k2v = accel(q + 0.5 * dt * k1q, k2q);
    const VectorXd k3q = v + 0.5 * dt * k2v, k3v = accel(q + 0.5 * dt * k2q, k3q);
    const VectorXd k4q = v + dt * k3v, k4v = accel(q + dt * k3q, k4q);
    q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    const double e = m.KineticEnergy(ws, q, v) + m.PotentialEnergy(ws, q);
    worst = std::max(worst, std::abs(e - e0));
  }
  return worst;
}

TEST(RobotModel, PassiveLwrConservesEnergy) {
  VectorXd q(7), v(7);
  q << 0.3, 0.8, -0.5, -1.2, 0.4, 0.9, -0.2;
  v << 0.5, -0.4, 0.8, 0.3, -1.0, 0.6, 1.5;
  // The arm falls through about 1 m: energy swings of tens of J; drift must stay below 1 mJ.
  EXPECT_LT(EnergyDriftRk4(Lwr(), q, v, 1.0, 1e-3), 1e-3);
}

TEST(RobotModel, PassivePlanar3ConservesEnergy) {
  VectorXd q(3), v(3);
  q << 0.2, -0.4, 0.7;
  v << 1.0, -2.0, 1.5;
  EXPECT_LT(EnergyDriftRk4(Planar3(), q, v, 1.0, 1e-3), 1e-4);
}

TEST(RobotModel, Planar3MovesInTheXyPlane) {
  const RobotModel& m = Planar3();
  ASSERT_EQ(m.num_joints(), 3);
  RobotWorkspace ws = m.MakeWorkspace();
  const Vector3d p = m.StationPosition(ws, VectorXd::Zero(3), m.tool());
  EXPECT_LT((p - Vector3d(1.0, 0, 0)).norm(), 1e-12);
  VectorXd g(3);
  m.Gravity(ws, VectorXd::Zero(3), g);
  // Stretched out along x under gravity −y: every joint carries the links outboard of it.
  const double g0 = 9.81;
  EXPECT_NEAR(g[2], 1.0 * 0.125 * g0, 1e-12);
  EXPECT_NEAR(g[1], (1.5 * 0.175 + 1.0 * (0.35 + 0.125)) * g0, 1e-12);
  EXPECT_NEAR(g[0], (2.0 * 0.2 + 1.5 * (0.4 + 0.175) + 1.0 * (0.75 + 0.125)) * g0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Input errors.
TEST(RobotModel, RejectsUnknownFrameNamingIt) {
  ExpectThrowMatching<std::invalid_argument>([] { Lwr().FindLink("link_9"); },
                                             "unknown frame 'link_9'.*links: base, link_1");
  RobotModelOptions o;
  o.tool_link = "flange";
  ExpectThrowMatching<std::invalid_argument>(
      [&] { RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"), o); }, "unknown frame 'flange'");
}

TEST(RobotModel, RejectsWrongLengthQWithSizes) {
  RobotWorkspace ws = Lwr().MakeWorkspace();
  MatrixXd a(7, 7);
  ExpectThrowMatching<std::invalid_argument>(
      [&] { Lwr().MassMatrix(ws, VectorXd::Zero(3), a); },
      R"(MassMatrix: q has size 3, model 'lwr4plus' has 7 joints)");
  RobotDynamics d(7);
  ExpectThrowMatching<std::invalid_argument>(
      [&] { Lwr().ComputeDynamics(ws, VectorXd::Zero(7), VectorXd::Zero(6), d); },
      R"(ComputeDynamics: v has size 6)");
  RobotDynamics wrong(6);
  ExpectThrowMatching<std::invalid_argument>(
      [&] { Lwr().ComputeDynamics(ws, VectorXd::Zero(7), VectorXd::Zero(7), wrong); },
      R"(out.mass_matrix is 6x6, needs 7x7)");
  VectorXd q = VectorXd::Zero(7);
  q[4] = std::nan("");
  ExpectThrowMatching<std::invalid_argument>([&] { Lwr().MassMatrix(ws, q, a); },
                                             R"(q\[4\] is not finite)");
}

TEST(RobotModel, RejectsWorkspaceOfAnotherModel) {
  RobotWorkspace ws = Planar2().MakeWorkspace();
  MatrixXd a(7, 7);
  ExpectThrowMatching<std::invalid_argument>([&] { Lwr().MassMatrix(ws, VectorXd::Zero(7), a); },
                                             "workspace was made by another");
}

TEST(RobotModel, RejectsMissingFileNamingIt) {
  ExpectThrowMatching<std::runtime_error>(
      [] { RobotModel::FromUrdfFile("/nonexistent/robot.urdf"); },
      "cannot open '/nonexistent/robot.urdf'");
}

TEST(RobotModel, MalformedUrdfErrorNamesSourceLineAndLink) {
  const std::string xml = R"(<robot name="r">
  <link name="base"/>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="arm">
    <inertial><mass value="-2"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>)";
  ExpectThrowMatching<UrdfError>([&] { RobotModel::FromUrdfString(xml, {}, "arm.urdf"); },
                                 R"(^arm\.urdf:7: link 'arm': non-positive mass -2 kg)");
}

TEST(RobotModel, CopiesShareOneModel) {
  const RobotModel copy = Lwr();  // NOLINT: a cheap handle copy
  RobotWorkspace ws = copy.MakeWorkspace();
  MatrixXd a(7, 7);
  EXPECT_NO_THROW(Lwr().MassMatrix(ws, VectorXd::Zero(7), a));
}

// The armature adds to A's diagonal only: b, g and the kinematics are unchanged, ForwardDynamics
// and KineticEnergy use the augmented A.
TEST(RobotModel, ArmatureAddsToTheMassMatrixDiagonalOnly) {
  RobotModelOptions options;
  options.armature = Lwr4PlusArmatureEstimate();
  const RobotModel geared = RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"), options);
  EXPECT_EQ(geared.armature(), options.armature);
  EXPECT_EQ(Lwr().armature(), VectorXd::Zero(7));
  RobotWorkspace ws0 = Lwr().MakeWorkspace(), ws1 = geared.MakeWorkspace();
  const VectorXd q = VectorXd::LinSpaced(7, -1.0, 1.2), v = VectorXd::LinSpaced(7, 0.8, -0.5);
  RobotDynamics d0(7), d1(7);
  Lwr().ComputeDynamics(ws0, q, v, d0);
  geared.ComputeDynamics(ws1, q, v, d1);
  const MatrixXd expected = d0.mass_matrix + MatrixXd(options.armature.asDiagonal());
  EXPECT_TRUE(d1.mass_matrix.isApprox(expected, 1e-14));
  EXPECT_TRUE(d1.coriolis.isApprox(d0.coriolis, 1e-14));
  EXPECT_TRUE(d1.gravity.isApprox(d0.gravity, 1e-14));
  EXPECT_TRUE(d1.tool_jacobian.isApprox(d0.tool_jacobian, 1e-14));
  MatrixXd a(7, 7);
  geared.MassMatrix(ws1, q, a);
  EXPECT_TRUE(a.isApprox(expected, 1e-14));
  EXPECT_NEAR(geared.KineticEnergy(ws1, q, v), 0.5 * v.dot(expected * v), 1e-12);
  const VectorXd tau = VectorXd::LinSpaced(7, 5.0, -3.0);
  VectorXd qdd(7);
  geared.ForwardDynamics(ws1, q, v, tau, Vector6d::Zero(), qdd);
  EXPECT_LT((expected * qdd + d1.coriolis + d1.gravity - tau).norm(), 1e-10);
}

TEST(RobotModel, RejectsBadArmatureNamingTheJoint) {
  RobotModelOptions options;
  options.armature = VectorXd::Constant(7, 0.1);
  options.armature[5] = -0.1;
  ExpectThrowMatching<std::invalid_argument>(
      [&] { RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"), options); },
      R"(options\.armature\[5\] = -0\.1.*joint 'A5'.*>= 0)");
  options.armature = VectorXd::Constant(3, 0.1);
  ExpectThrowMatching<std::invalid_argument>(
      [&] { RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"), options); },
      "options\\.armature has size 3, model 'lwr4plus' has 7 joints");
}

}  // namespace
}  // namespace dac::multibody
