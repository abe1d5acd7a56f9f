// SampleFieldOnGrid: f at every node of a rectilinear grid equals ImplicitField::Value there (to
// the rounding of a sum in another order), with a frame motion and with a skin, i fastest; bad
// axes are refused naming the axis and the entry.
#include "dac/systems/constraints/field_grid.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Geometry>

#include "test_clouds.h"

namespace dac::constraints {
namespace {

using testing::GenRadius;
using testing::GenReal;

// Sorted coordinates over [−2R, 2R], some repeated.
std::vector<double> GenAxis(double radius) {
  const int n = *rc::gen::inRange(1, 9);
  std::vector<double> c(static_cast<std::size_t>(n));
  for (double& x : c) x = GenReal(-2.0, 2.0) * radius;
  std::sort(c.begin(), c.end());
  return c;
}

RC_GTEST_PROP(SampleFieldOnGrid, IsTheFieldsValueAtEveryNode, ()) {
  const double radius = GenRadius();
  const int n = *rc::gen::inRange(1, 40);
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) p(k, i) = GenReal(-1.5, 1.5) * radius;
  }
  ImplicitFieldOptions options;
  options.radius = radius;
  options.r_min = GenReal(0.1, 0.9) * radius;
  options.skin = *rc::gen::element(0.0, 0.5);
  ImplicitField field(PointCloud(p), options);
  if (options.skin > 0.0) {  // moved within the skin: the index is stale, the points current
    field.Rebuild(PointCloud(p.array() + 0.1 * options.skin * radius));
  }
  if (*rc::gen::arbitrary<bool>()) {
    FrameMotion motion;
    motion.rotation = Eigen::AngleAxisd(GenReal(-3.0, 3.0), Eigen::Vector3d(1, 2, 3).normalized())
                          .toRotationMatrix();
    motion.translation = Eigen::Vector3d(0.3, -0.2, 0.1) * radius;
    field.SetFrameMotion(motion);
  }
  const std::vector<double> xs = GenAxis(radius), ys = GenAxis(radius), zs = GenAxis(radius);
  const std::vector<double> f = SampleFieldOnGrid(field, xs, ys, zs);
  RC_ASSERT(f.size() == xs.size() * ys.size() * zs.size());
  const double tol = 1e-12 * field.threshold() * (1.0 + n);
  std::size_t at = 0;
  for (double z : zs) {
    for (double y : ys) {
      for (double x : xs) {
        const double expected = field.Value(Eigen::Vector3d(x, y, z));
        RC_ASSERT(std::abs(f[at++] - expected) <= tol);
      }
    }
  }
}

TEST(SampleFieldOnGrid, FarFromEveryPointTheFieldIsItsThreshold) {
  ImplicitFieldOptions options;
  options.radius = 0.01;
  options.r_min = 0.005;
  const ImplicitField field(PointCloud(Eigen::Matrix3Xd::Zero(3, 1)), options);
  const std::vector<double> far = {1.0, 2.0};
  for (double f : SampleFieldOnGrid(field, far, far, far)) EXPECT_EQ(f, field.threshold());
  const std::vector<double> origin = {0.0};
  EXPECT_EQ(SampleFieldOnGrid(field, origin, origin, origin)[0], field.Value({0, 0, 0}));
}

TEST(SampleFieldOnGrid, BadAxesAreNamed) {
  const ImplicitField field(PointCloud(Eigen::Matrix3Xd::Zero(3, 1)), ImplicitFieldOptions{});
  const std::vector<double> ok = {0.0, 1.0}, empty, down = {0.0, 1.0, 0.5},
                            nan = {0.0, std::numeric_limits<double>::quiet_NaN()};
  const auto message = [&](const std::vector<double>& xs, const std::vector<double>& ys,
                           const std::vector<double>& zs) {
    return testing::ThrowMessage([&] { SampleFieldOnGrid(field, xs, ys, zs); });
  };
  EXPECT_THAT(message(empty, ok, ok), ::testing::HasSubstr("xs has no coordinates"));
  EXPECT_THAT(message(ok, down, ok), ::testing::HasSubstr("ys decreases at [2]"));
  EXPECT_THAT(message(ok, ok, nan), ::testing::HasSubstr("zs[1] is not finite"));
  EXPECT_EQ(UniformCoordinates(0.5, 0.25, 3), (std::vector<double>{0.5, 0.75, 1.0}));
}

}  // namespace
}  // namespace dac::constraints
