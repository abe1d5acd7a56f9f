// ClearanceSensor: its output is the brute-force nearest distance from the tool to the true
// points (in the world, through the field's frame motion), signed by the side of the surface
// normal: the sign flips when the tool crosses the surface; no events of its own.
#include "dac/systems/constraints/clearance_sensor.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <Eigen/Geometry>

#include "test_clouds.h"

namespace dac::constraints {
namespace {

using testing::GenUnitVector;

ImplicitFieldOptions Options() {
  ImplicitFieldOptions o;
  o.radius = 0.005;
  o.r_min = 0.0025;
  return o;
}

// A rotation and translation, often the identity at rest.
FrameMotion GenFrameMotion() {
  FrameMotion m;
  if (*rc::gen::inRange(0, 3) == 0) return m;
  const Eigen::Vector3d axis = GenUnitVector();
  const double angle = *rc::gen::inRange(-3141, 3142) / 1000.0;
  m.rotation = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  for (int i = 0; i < 3; ++i) m.translation[i] = *rc::gen::inRange(-1000, 1001) * 1e-4;
  return m;
}

double BruteForceNearest(const Eigen::Matrix3Xd& world, const Eigen::Vector3d& x) {
  double d = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < world.cols(); ++i) d = std::min(d, (world.col(i) - x).norm());
  return d;
}

// The sensor's output for a field and a tool point, through its ports.
double Sense(const ClearanceSensor& sensor, const ImplicitField& field, const Eigen::Vector3d& x) {
  auto context = sensor.CreateDefaultContext();
  sensor.get_true_field_input_port().FixValue(context.get(), field);
  sensor.get_tool_position_input_port().FixValue(context.get(), Eigen::VectorXd(x));
  return sensor.get_clearance_output_port().Eval(*context)[0];
}

RC_GTEST_PROP(ClearanceSensor, UnsignedClearanceIsTheBruteForceNearestDistance, ()) {
  const double spread = 0.02;
  const int n = *rc::gen::inRange(1, 200);
  Eigen::Matrix3Xd points(3, n);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) points(a, i) = *rc::gen::inRange(-10000, 10001) * spread * 1e-4;
  }
  ImplicitField field(PointCloud(points), Options());
  field.SetFrameMotion(GenFrameMotion());
  // Near the cloud or far from it (beyond R, where the index searches wider).
  const double reach = *rc::gen::element(0.005, 0.05, 1.0);
  Eigen::Vector3d x;
  for (int a = 0; a < 3; ++a) x[a] = *rc::gen::inRange(-10000, 10001) * reach * 1e-4;
  const ClearanceSensor sensor;
  RC_ASSERT(!sensor.is_signed());
  const double expected = BruteForceNearest(field.WorldPositions(), x);
  RC_ASSERT(std::abs(Sense(sensor, field, x) - expected) <= 1e-12);
  RC_ASSERT(std::abs(MeasureClearance(field, x, Eigen::Vector3d::Zero()).distance - expected) <=
            1e-12);
}

RC_GTEST_PROP(ClearanceSensor, SignedClearanceFlipsSignAcrossTheSurface, ()) {
  // A square grid of spacing s in the plane through the origin normal to n (in the body frame),
  // moved into the world by a frame motion: the world normal is R n.
  const double s = 0.001;
  const int half = 10;
  const Eigen::Vector3d n = GenUnitVector();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  Eigen::Matrix3Xd points(3, (2 * half + 1) * (2 * half + 1));
  int k = 0;
  for (int i = -half; i <= half; ++i) {
    for (int j = -half; j <= half; ++j) points.col(k++) = s * (i * u + j * v);
  }
  ImplicitField field(PointCloud(points), Options());
  const FrameMotion motion = GenFrameMotion();
  field.SetFrameMotion(motion);
  const Eigen::Vector3d world_n = motion.rotation * n;
  // A normal of any length: the sensor normalises it.
  const ClearanceSensor sensor(world_n * *rc::gen::element(1.0, 0.01, 250.0));
  RC_ASSERT(sensor.is_signed());

  // Over the grid's inner half, at a height h on either side (never on the plane).
  const double a = *rc::gen::inRange(-5000, 5001) * half * s * 1e-4;
  const double b = *rc::gen::inRange(-5000, 5001) * half * s * 1e-4;
  const double h = *rc::gen::inRange(1, 3001) * s * 1e-3;
  auto world = [&](double height) {
    return Eigen::Vector3d(motion.rotation * (a * u + b * v + height * n) + motion.translation);
  };
  const Eigen::Vector3d above = world(h), below = world(-h);
  const double c_above = Sense(sensor, field, above);
  const double c_below = Sense(sensor, field, below);
  RC_ASSERT(c_above > 0.0);
  RC_ASSERT(c_below < 0.0);
  RC_ASSERT(std::abs(c_above - BruteForceNearest(field.WorldPositions(), above)) <= 1e-12);
  RC_ASSERT(std::abs(-c_below - BruteForceNearest(field.WorldPositions(), below)) <= 1e-12);
  // Mirror images through the plane: equal distances, opposite signs.
  RC_ASSERT(std::abs(c_above + c_below) <= 1e-12);
  const Clearance m = MeasureClearance(field, above, world_n);
  RC_ASSERT(m.signed_distance == c_above);
  RC_ASSERT(m.distance == c_above);
}

TEST(ClearanceSensor, AnEmptyCloudIsInfinitelyFarAndOnNoSide) {
  const ImplicitField empty(Options());
  const Eigen::Vector3d x(0.1, 0.2, 0.3);
  EXPECT_EQ(Sense(ClearanceSensor(), empty, x), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(Sense(ClearanceSensor(Eigen::Vector3d::UnitZ()), empty, x)));
}

TEST(ClearanceSensor, ANonFiniteToolGivesNaN) {
  const ImplicitField field(PointCloud(Eigen::Matrix3Xd::Zero(3, 4)), Options());
  const Eigen::Vector3d x(std::nan(""), 0.0, 0.0);
  EXPECT_TRUE(std::isnan(Sense(ClearanceSensor(), field, x)));
  EXPECT_TRUE(std::isnan(Sense(ClearanceSensor(Eigen::Vector3d::UnitZ()), field, x)));
}

TEST(ClearanceSensor, AZeroOrNonFiniteNormalGivesTheUnsignedDistance) {
  EXPECT_FALSE(ClearanceSensor(Eigen::Vector3d::Zero()).is_signed());
  EXPECT_FALSE(ClearanceSensor(Eigen::Vector3d(std::nan(""), 0.0, 1.0)).is_signed());
  const ImplicitField field(PointCloud(Eigen::Matrix3Xd::Zero(3, 1)), Options());
  EXPECT_DOUBLE_EQ(Sense(ClearanceSensor(), field, Eigen::Vector3d(0.0, 0.0, -0.003)), 0.003);
  EXPECT_DOUBLE_EQ(Sense(ClearanceSensor(Eigen::Vector3d(0.0, 0.0, 2.0)), field,
                         Eigen::Vector3d(0.0, 0.0, -0.003)),
                   -0.003);
}

TEST(ClearanceSensor, HasNoEventsSoItAddsNoIntegratorStop) {
  const ClearanceSensor sensor(Eigen::Vector3d::UnitZ());
  auto context = sensor.CreateDefaultContext();
  EXPECT_EQ(sensor.CalcNextUpdateTime(*context), std::numeric_limits<double>::infinity());
  EXPECT_EQ(sensor.num_continuous_states(), 0);
  EXPECT_EQ(sensor.num_discrete_state_groups(), 0);
}

}  // namespace
}  // namespace dac::constraints
