// Tests of SimbodyModel (the Simbody tree of a RobotModel) beyond the comparisons in
// robot_model_test.cpp: Simbody's forward dynamics with armature and damping against RobotModel's
// on every shipped model, a point-mass link in Simbody, the gravity option, energy, input errors.
#include "dac/systems/multibody/simbody/simbody_model.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <regex>
#include <string>

namespace dac::simbody {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using multibody::RobotDynamics;
using multibody::RobotModel;
using multibody::RobotModelOptions;
using multibody::RobotWorkspace;
using multibody::Station;
using multibody::Vector6d;

std::string ModelPath(const std::string& file) {
  return std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/" + file;
}

// A random vector with entries uniform in [-scale, scale] (rapidcheck, 1e-5 resolution).
VectorXd GenVector(int n, double scale) {
  VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = *rc::gen::inRange(-100000, 100001) * 1e-5 * scale;
  return x;
}

template <typename F>
void ExpectInvalidArgument(F f, const std::string& pattern) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one matching /" << pattern << "/";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern)))
        << "message: " << e.what() << "\npattern: " << pattern;
  }
}

// One of the shipped models (LWR, planar 2- and 3-link), with random damping, armature and tool
// point: Simbody's q̈ is RobotModel's, and both satisfy eq. (12) with Simbody's A, b, g.
RC_GTEST_PROP(SimbodyModel, ForwardDynamicsWithArmatureAndDampingMatchesRobotModel, ()) {
  const int which = *rc::gen::inRange(0, 3);
  const char* files[] = {"lwr4plus.urdf", "planar2.urdf", "planar3.urdf"};
  const int joints[] = {7, 2, 3};
  const int n = joints[which];
  RobotModelOptions options;
  if (which != 0) options.gravity = Vector3d(0, -9.81, 0);
  options.joint_damping = GenVector(n, 1.0).cwiseAbs();
  if (*rc::gen::arbitrary<bool>()) options.armature = GenVector(n, 0.3).cwiseAbs();
  options.tool_point = GenVector(3, 0.1);
  const RobotModel model = RobotModel::FromUrdfFile(ModelPath(files[which]), options);
  const SimbodyModel simbody(model);
  RobotWorkspace ws = model.MakeWorkspace();
  SimbodyWorkspace sws = simbody.MakeWorkspace();
  const VectorXd q = GenVector(n, M_PI), v = GenVector(n, 2.0), tau = GenVector(n, 20.0);
  Vector6d w;
  w << GenVector(3, 2.0), GenVector(3, 20.0);
  VectorXd qdd(n), qdd_simbody(n);
  model.ForwardDynamics(ws, q, v, tau, w, qdd);
  simbody.ForwardDynamics(sws, q, v, tau, w, qdd_simbody);
  RC_ASSERT((qdd - qdd_simbody).cwiseAbs().maxCoeff() < 1e-8 * (1 + qdd.cwiseAbs().maxCoeff()));
  // A q̈ + b + g = τ + J_toolᵀ w − D q̇ with Simbody's terms (A includes the armature).
  RobotDynamics d(n);
  simbody.ComputeDynamics(sws, q, v, d);
  MatrixXd j(6, n);
  model.SpatialJacobian(ws, q, model.tool(), j);
  const VectorXd lhs = d.mass_matrix * qdd_simbody + d.coriolis + d.gravity;
  const VectorXd rhs = tau + j.transpose() * w - options.joint_damping.cwiseProduct(v);
  RC_ASSERT((lhs - rhs).cwiseAbs().maxCoeff() < 1e-9 * (1 + rhs.cwiseAbs().maxCoeff()));
  // An explicit damping argument replaces the model's.
  const VectorXd other_damping = VectorXd::Constant(n, 0.7);
  simbody.ForwardDynamics(sws, q, v, tau, other_damping, w, qdd_simbody);
  RC_ASSERT(
      (d.mass_matrix * qdd_simbody + d.coriolis + d.gravity - (tau + j.transpose() * w - 0.7 * v))
          .cwiseAbs()
          .maxCoeff() < 1e-9 * (1 + rhs.cwiseAbs().maxCoeff()));
}

TEST(SimbodyModel, ArmatureIsOnTheMassMatrixDiagonalAndInTheKineticEnergy) {
  RobotModelOptions options;
  options.armature = multibody::Lwr4PlusArmatureEstimate();
  const SimbodyModel plain(RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf")));
  const SimbodyModel geared(RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"), options));
  SimbodyWorkspace ws0 = plain.MakeWorkspace(), ws1 = geared.MakeWorkspace();
  const VectorXd q = VectorXd::LinSpaced(7, -1.0, 1.2), v = VectorXd::LinSpaced(7, 0.8, -0.5);
  RobotDynamics d0(7), d1(7);
  plain.ComputeDynamics(ws0, q, v, d0);
  geared.ComputeDynamics(ws1, q, v, d1);
  const MatrixXd expected = d0.mass_matrix + MatrixXd(options.armature.asDiagonal());
  EXPECT_TRUE(d1.mass_matrix.isApprox(expected, 1e-14));
  EXPECT_TRUE(d1.coriolis.isApprox(d0.coriolis, 1e-14));
  EXPECT_TRUE(d1.gravity.isApprox(d0.gravity, 1e-14));
  EXPECT_NEAR(geared.KineticEnergy(ws1, q, v), 0.5 * v.dot(expected * v), 1e-12);
  EXPECT_NEAR(plain.KineticEnergy(ws0, q, v), 0.5 * v.dot(d0.mass_matrix * v), 1e-12);
}

// A link with mass and zero rotational inertia (a point mass) is a valid Simbody body: the tree
// gives the same A, b, g and q̈ as RobotModel.
constexpr const char* kPointMassArm = R"(<?xml version="1.0"?>
<robot name="point_masses">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <link name="l1"><inertial><origin xyz="0.3 0 0"/><mass value="2"/>
    <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <link name="l2"><inertial><origin xyz="0.25 0.1 0"/><mass value="1.5"/>
    <inertia ixx="0.01" iyy="0.01" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>)";

RC_GTEST_PROP(SimbodyModel, PointMassAndThinRodLinksMatchRobotModel, ()) {
  static const RobotModel model = RobotModel::FromUrdfString(kPointMassArm, {}, "point.urdf");
  static const SimbodyModel simbody(model);
  RobotWorkspace ws = model.MakeWorkspace();
  SimbodyWorkspace sws = simbody.MakeWorkspace();
  const VectorXd q = GenVector(2, M_PI), v = GenVector(2, 2.0), tau = GenVector(2, 5.0);
  RobotDynamics ours(2), theirs(2);
  model.ComputeDynamics(ws, q, v, ours);
  simbody.ComputeDynamics(sws, q, v, theirs);
  RC_ASSERT((ours.mass_matrix - theirs.mass_matrix).cwiseAbs().maxCoeff() < 1e-13);
  RC_ASSERT((ours.coriolis - theirs.coriolis).cwiseAbs().maxCoeff() < 1e-12);
  RC_ASSERT((ours.gravity - theirs.gravity).cwiseAbs().maxCoeff() < 1e-12);
  VectorXd qdd(2), qdd_simbody(2);
  model.ForwardDynamics(ws, q, v, tau, Vector6d::Zero(), qdd);
  simbody.ForwardDynamics(sws, q, v, tau, Vector6d::Zero(), qdd_simbody);
  RC_ASSERT((qdd - qdd_simbody).cwiseAbs().maxCoeff() < 1e-9 * (1 + qdd.cwiseAbs().maxCoeff()));
}

TEST(SimbodyModel, GravityOptionReplacesTheModelsGravity) {
  const RobotModel model = RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"));
  SimbodyModelOptions weightless;
  weightless.gravity = Vector3d::Zero();
  const SimbodyModel simbody(model, weightless), earth(model);
  EXPECT_EQ(simbody.gravity(), Vector3d::Zero());
  EXPECT_EQ(earth.gravity(), model.gravity());
  SimbodyWorkspace ws = simbody.MakeWorkspace(), ws_earth = earth.MakeWorkspace();
  const VectorXd q = VectorXd::LinSpaced(7, -1.0, 1.0);
  RobotDynamics d(7), d_earth(7);
  simbody.ComputeDynamics(ws, q, VectorXd::Zero(7), d);
  earth.ComputeDynamics(ws_earth, q, VectorXd::Zero(7), d_earth);
  EXPECT_EQ(d.gravity, VectorXd::Zero(7));
  EXPECT_GT(d_earth.gravity.norm(), 1.0);
  VectorXd qdd(7);
  simbody.ForwardDynamics(ws, q, VectorXd::Zero(7), VectorXd::Zero(7), Vector6d::Zero(), qdd);
  EXPECT_EQ(qdd, VectorXd::Zero(7));  // nothing moves it
  EXPECT_EQ(simbody.PotentialEnergy(ws, q), 0.0);
  RobotWorkspace rws = model.MakeWorkspace();
  EXPECT_NEAR(earth.PotentialEnergy(ws_earth, q), model.PotentialEnergy(rws, q), 1e-12);
}

TEST(SimbodyModel, StationPositionIsTheForwardKinematics) {
  const RobotModel model = RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"));
  const SimbodyModel simbody(model);
  SimbodyWorkspace ws = simbody.MakeWorkspace();
  RobotWorkspace rws = model.MakeWorkspace();
  const VectorXd q = VectorXd::LinSpaced(7, 1.0, -0.6);
  for (int link = 0; link < static_cast<int>(model.link_names().size()); ++link) {
    const Station s{link, Vector3d(0.01, -0.02, 0.03)};
    EXPECT_LT((simbody.StationPosition(ws, q, s) - model.StationPosition(rws, q, s)).norm(), 1e-14)
        << model.link_names()[static_cast<std::size_t>(link)];
  }
}

TEST(SimbodyModel, RejectsBadArgumentsNamingTheCall) {
  const RobotModel model = RobotModel::FromUrdfFile(ModelPath("lwr4plus.urdf"));
  const SimbodyModel simbody(model);
  SimbodyWorkspace ws = simbody.MakeWorkspace();
  RobotDynamics d(7);
  ExpectInvalidArgument(
      [&] { simbody.ComputeDynamics(ws, VectorXd::Zero(6), VectorXd::Zero(7), d); },
      R"(SimbodyModel::ComputeDynamics: q has size 6, model 'lwr4plus' has 7)");
  VectorXd q = VectorXd::Zero(7), qdd(7);
  q[2] = std::nan("");
  ExpectInvalidArgument(
      [&] {
        simbody.ForwardDynamics(ws, q, VectorXd::Zero(7), VectorXd::Zero(7), Vector6d::Zero(), qdd);
      },
      R"(ForwardDynamics: q\[2\] is not finite)");
  ExpectInvalidArgument(
      [&] {
        simbody.StationPosition(ws, VectorXd::Zero(7), Station{42, Vector3d::Zero()});
      },
      R"(StationPosition: station link index 42 out of range)");
  const SimbodyModel other(model);
  ExpectInvalidArgument([&] { other.PotentialEnergy(ws, VectorXd::Zero(7)); },
                        "workspace was made by another SimbodyModel");
  SimbodyModelOptions bad;
  bad.gravity = Vector3d(0, 0, std::nan(""));
  ExpectInvalidArgument([&] { SimbodyModel unused(model, bad); }, "options.gravity is not finite");
}

}  // namespace
}  // namespace dac::simbody
