// PerturbUrdfInertials: the perturbed URDF loads, every link's mass and inertia factor lie within
// the bounds and its CoM within the offset ball (rapidcheck over seeds and percentages), the
// inertias stay physically valid, the kinematics and everything else are kept, a zero
// perturbation gives the same model (A(q), g(q) equal to the bit), equal seeds the same text,
// and bad arguments are named.
#include "dac/systems/multibody/urdf_perturbation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "dac/systems/multibody/internal/urdf_spec.h"
#include "dac/systems/multibody/robot_model.h"
#include "support/text_file.h"

namespace dac::multibody {
namespace {

using test_support::ReadFile;

using ::testing::HasSubstr;

const std::string kModels = std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/";

const std::string& Lwr() {
  static const std::string text = ReadFile(kModels + "lwr4plus.urdf");
  return text;
}

std::map<std::string, internal::LinkSpec> Links(const std::string& urdf) {
  std::map<std::string, internal::LinkSpec> links;
  for (const auto& l : internal::ParseUrdf(urdf, "<test>").links) links[l.name] = l;
  return links;
}

RC_GTEST_PROP(PerturbUrdfInertials, MassesCentresAndInertiasWithinTheirBoundsAndValid, ()) {
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  InertialPerturbation p;
  p.mass_percent = *rc::gen::inRange(0, 9999) / 100.0;  // [0, 99.99]
  p.inertia_percent = *rc::gen::inRange(0, 9999) / 100.0;
  p.com_offset_m = *rc::gen::inRange(0, 1000) / 10000.0;  // [0, 0.1] m
  const std::string perturbed = PerturbUrdfInertials(Lwr(), p, seed);
  const auto nominal = Links(Lwr());
  const auto links = Links(perturbed);  // loads (ParseUrdf checks every inertia's validity)
  RC_ASSERT(links.size() == nominal.size());
  for (const auto& [name, l] : links) {
    const internal::LinkSpec& l0 = nominal.at(name);
    RC_ASSERT(l.has_mass == l0.has_mass);
    if (!l.has_mass) continue;
    const double tol = 1e-12;
    RC_ASSERT(l.mass > 0.0);
    RC_ASSERT(std::abs(l.mass / l0.mass - 1.0) <= p.mass_percent / 100.0 + tol);
    RC_ASSERT((l.com - l0.com).norm() <= p.com_offset_m + tol);
    // One factor for the whole inertia (about the CoM, link axes): I = s I0 with |s − 1| ≤ p.
    Eigen::Index r = 0, col = 0;
    l0.inertia.cwiseAbs().maxCoeff(&r, &col);
    const double s = l.inertia(r, col) / l0.inertia(r, col);
    RC_ASSERT(std::abs(s - 1.0) <= p.inertia_percent / 100.0 + tol);
    RC_ASSERT((l.inertia - s * l0.inertia).cwiseAbs().maxCoeff() <=
              1e-12 * l0.inertia.cwiseAbs().maxCoeff());
    RC_ASSERT(internal::CheckMassProperties(l.mass, l.inertia).empty());
  }
  // The loaded model keeps the kinematics: same tool position at a random q.
  const RobotModel m0 = RobotModel::FromUrdfString(Lwr());
  const RobotModel m1 = RobotModel::FromUrdfString(perturbed);
  auto w0 = m0.MakeWorkspace();
  auto w1 = m1.MakeWorkspace();
  const Eigen::VectorXd q = Eigen::VectorXd::Random(7);
  RC_ASSERT((m0.StationPosition(w0, q, m0.tool()) - m1.StationPosition(w1, q, m1.tool())).norm() <
            1e-15);
}

TEST(PerturbUrdfInertials, PerturbsEveryMovingLinkAtTenPercent) {
  const InertialPerturbation p{.mass_percent = 10.0, .com_offset_m = 0.01, .inertia_percent = 10.0};
  const auto nominal = Links(Lwr());
  const auto links = Links(PerturbUrdfInertials(Lwr(), p, 7));
  int changed = 0, with_mass = 0;
  for (const auto& [name, l] : links) {
    with_mass += l.has_mass;
    if (l.has_mass && l.mass != nominal.at(name).mass) ++changed;
  }
  EXPECT_EQ(with_mass, 8);  // the base and link_1 … link_7 (the tool frame has no <inertial>)
  EXPECT_EQ(changed, with_mass);
  EXPECT_NE(RobotModel::FromUrdfString(PerturbUrdfInertials(Lwr(), p, 7)).total_mass(),
            RobotModel::FromUrdfString(Lwr()).total_mass());
}

TEST(PerturbUrdfInertials, ZeroPerturbationGivesTheSameModel) {
  const RobotModel m0 = RobotModel::FromUrdfString(Lwr());
  const RobotModel m1 = RobotModel::FromUrdfString(PerturbUrdfInertials(Lwr(), {}, 123));
  auto w0 = m0.MakeWorkspace();
  auto w1 = m1.MakeWorkspace();
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = Eigen::VectorXd::Random(7) * 2.0;
    Eigen::MatrixXd a0(7, 7), a1(7, 7);
    Eigen::VectorXd g0(7), g1(7);
    m0.MassMatrix(w0, q, a0);
    m1.MassMatrix(w1, q, a1);
    m0.Gravity(w0, q, g0);
    m1.Gravity(w1, q, g1);
    EXPECT_EQ(a0, a1);  // exactly: the numbers are written back in round-trip form
    EXPECT_EQ(g0, g1);
  }
  EXPECT_EQ(m0.total_mass(), m1.total_mass());
}

TEST(PerturbUrdfInertials, DeterministicPerSeedAndKeepsTheRestOfTheDocument) {
  const InertialPerturbation p{.mass_percent = 5.0, .com_offset_m = 0.002, .inertia_percent = 5.0};
  const std::string a = PerturbUrdfInertials(Lwr(), p, 42);
  EXPECT_EQ(a, PerturbUrdfInertials(Lwr(), p, 42));
  EXPECT_NE(a, PerturbUrdfInertials(Lwr(), p, 43));
  // Joints, limits and comments are kept.
  EXPECT_THAT(a, HasSubstr("effort=\"176\""));
  EXPECT_THAT(a, HasSubstr("KUKA LWR 4+ (7 DOF)"));
  const RobotModel m0 = RobotModel::FromUrdfString(Lwr());
  const RobotModel m1 = RobotModel::FromUrdfString(a);
  EXPECT_EQ(m0.joint_names(), m1.joint_names());
  EXPECT_EQ(m0.effort_limits(), m1.effort_limits());
  EXPECT_EQ(m0.position_upper_limits(), m1.position_upper_limits());
}

TEST(PerturbUrdfInertials, TheDrawsOfALinkDoNotDependOnThePercentages) {
  // The same seed at 2 % and 20 %: each link's mass moves in the same direction, ten times as far.
  const auto nominal = Links(Lwr());
  const auto small = Links(PerturbUrdfInertials(Lwr(), {.mass_percent = 2.0}, 5));
  const auto large = Links(PerturbUrdfInertials(Lwr(), {.mass_percent = 20.0}, 5));
  for (const auto& [name, l0] : nominal) {
    if (!l0.has_mass) continue;
    const double ds = small.at(name).mass / l0.mass - 1.0;
    const double dl = large.at(name).mass / l0.mass - 1.0;
    EXPECT_NEAR(dl, 10.0 * ds, 1e-12) << name;
  }
}

TEST(PerturbUrdfInertials, AddsAnOriginWhereTheInertialHasNone) {
  const std::string urdf = R"(<robot name="r"><link name="base"/>
    <joint name="j" type="continuous"><parent link="base"/><child link="a"/></joint>
    <link name="a"><inertial><mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link></robot>)";
  const auto links = Links(PerturbUrdfInertials(urdf, {.com_offset_m = 0.05}, 3));
  EXPECT_GT(links.at("a").com.norm(), 0.0);
  EXPECT_LE(links.at("a").com.norm(), 0.05 + 1e-15);
}

TEST(PerturbUrdfInertials, RejectsBadArgumentsNamingThem) {
  EXPECT_THAT([] { PerturbUrdfInertials(Lwr(), {.mass_percent = 100.0}, 0); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("mass_percent")));
  EXPECT_THAT([] { PerturbUrdfInertials(Lwr(), {.inertia_percent = -1.0}, 0); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("inertia_percent")));
  EXPECT_THAT([] { PerturbUrdfInertials(Lwr(), {.com_offset_m = NAN}, 0); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("com_offset_m")));
  EXPECT_THROW(PerturbUrdfInertials("<robot name='r'><link", {}, 0), UrdfError);
}

}  // namespace
}  // namespace dac::multibody
