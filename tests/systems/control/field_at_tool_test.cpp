// FieldAtTool: SampleFieldAt is ImplicitField::Evaluate into the one sample type the laws read
// (random clouds, static and moving, random query points, overwriting whatever the sample held),
// far from every point and for an empty cloud the sample is f = T with no gradient (the tasks go
// inactive), the empty model field of the "field" ports is that, and sampling allocates nothing.
#include "dac/systems/control/field_at_tool.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "allocation_counter.h"
#include "block_test_support.h"
#include "control_test_support.h"

namespace dac::control {
namespace {

RC_GTEST_PROP(FieldAtTool, SampleIsTheFieldsEvaluate, ()) {
  const int count = *rc::gen::inRange(1, 40);
  const Eigen::Matrix3Xd points = test::RandomMatrix(3, count) * 0.02;
  const bool moving = *rc::gen::arbitrary<bool>();
  constraints::ImplicitFieldOptions options;
  options.radius = 0.01;
  options.r_min = 0.005;
  const constraints::ImplicitField field =
      moving
          ? constraints::ImplicitField(constraints::PointCloud(points, test::RandomMatrix(3, count),
                                                               test::RandomMatrix(3, count)),
                                       options)
          : constraints::ImplicitField(constraints::PointCloud(points), options);
  const Eigen::Vector3d x = test::RandomVector(3) * 0.025;

  FieldAtTool at;  // what a previous query left
  at.f = 42.0;
  at.has_motion = !moving;
  at.hessian.setConstant(7.0);
  at.neighbours = 99;
  SampleFieldAt(field, x, &at);
  const constraints::FieldSample expected = field.Evaluate(x);
  RC_CLASSIFY(expected.neighbours > 0, "near the cloud");
  RC_CLASSIFY(moving);
  RC_ASSERT(at.f == expected.f);
  RC_ASSERT(at.gradient == expected.gradient);
  RC_ASSERT(at.hessian == expected.hessian);
  RC_ASSERT(at.df_dt == expected.df_dt);
  RC_ASSERT(at.dgradient_dt == expected.dgradient_dt);
  RC_ASSERT(at.d2f_dt2 == expected.d2f_dt2);
  RC_ASSERT(at.neighbours == expected.neighbours);
  RC_ASSERT(at.nearest_distance == expected.nearest_distance);
  RC_ASSERT(at.has_motion == moving);
}

TEST(FieldAtTool, FarFromThePointsTheSampleHasNoGradient) {
  Eigen::Matrix3Xd points(3, 2);
  points << 0.0, 0.001, 0.0, 0.0, 0.0, 0.0;
  const auto field = test::MakeField(points, 0.01, 0.005);
  FieldAtTool at;
  SampleFieldAt(field, Eigen::Vector3d(0.5, 0.0, 0.0), &at);
  EXPECT_EQ(at.f, field.threshold());
  EXPECT_TRUE(at.gradient.isZero(0));
  EXPECT_TRUE(at.hessian.isZero(0));
  EXPECT_FALSE(at.has_motion);
  EXPECT_EQ(at.neighbours, 0);
  EXPECT_FALSE(at.empty);
  // Close to a point f < 0 (inside r_min), and the gradient points away from the cloud.
  SampleFieldAt(field, Eigen::Vector3d(-0.002, 0.0, 0.0), &at);
  EXPECT_LT(at.f, 0.0);
  EXPECT_LT(at.gradient.x(), 0.0);
}

TEST(FieldAtTool, TheEmptyModelFieldIsTheThresholdEverywhere) {
  const constraints::ImplicitField empty = MakeEmptyImplicitField();
  EXPECT_EQ(empty.cloud().size(), 0u);
  const constraints::ImplicitFieldOptions defaults;
  EXPECT_EQ(empty.options().radius, defaults.radius);
  EXPECT_EQ(empty.options().r_min, defaults.r_min);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d::Zero().eval(), Eigen::Vector3d(0.3, -2.0, 1.0),
                                   Eigen::Vector3d(1e-4, 0, 0)}) {
    FieldAtTool at;
    SampleFieldAt(empty, x, &at);
    EXPECT_TRUE(at.empty);
    EXPECT_EQ(at.f, empty.threshold());
    EXPECT_TRUE(at.gradient.isZero(0));
    EXPECT_FALSE(at.has_motion);
  }
}

TEST(FieldAtTool, SamplingAllocatesNothing) {
  const Eigen::Matrix3Xd points = test::PatchPoints(0.0, 0.0, 0.0, 0.05, 0.0025);
  constraints::ImplicitFieldOptions options;
  const Eigen::Matrix3Xd velocities = Eigen::Matrix3Xd::Constant(3, points.cols(), 0.01);
  const constraints::ImplicitField field(
      constraints::PointCloud(points, velocities, Eigen::Matrix3Xd::Zero(3, points.cols())),
      options);
  FieldAtTool at;
  SampleFieldAt(field, Eigen::Vector3d(0.0, 0.0, 0.004), &at);  // warm-up
  double sum = 0.0;
  const long allocations = test::CountAllocations([&] {
    for (int k = 0; k < 200; ++k) {
      SampleFieldAt(field, Eigen::Vector3d(1e-4 * k - 0.01, 0.0, 0.004), &at);
      sum += at.f + at.df_dt;
    }
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_GT(at.neighbours, 0);
  EXPECT_TRUE(at.has_motion);
}

}  // namespace
}  // namespace dac::control
