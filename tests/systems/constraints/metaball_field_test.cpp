#include "dac/systems/constraints/metaball_field.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <Eigen/Geometry>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/constraints/phantom_dynamics.h"
#include "dac/systems/constraints/point_cloud_source.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/sine.h"
#include "test_clouds.h"

namespace dac::constraints {
namespace {

using systems::Context;
using systems::DiagramBuilder;
using systems::Simulator;
using systems::SimulatorConfig;
using testing::GenReal;

PointCloud Grid(double spacing, int n, double z = 0.0) {
  Eigen::Matrix3Xd p(3, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) p.col(i * n + j) << i * spacing, j * spacing, z;
  return PointCloud(p);
}

using testing::ThrowMessage;

TEST(MetaballField, RebuildsOnlyWhenTheCloudChanges) {
  const MetaballField block;
  auto context = block.CreateDefaultContext();
  block.get_cloud_input_port().FixValue(context.get(), Grid(0.002, 5));
  EXPECT_EQ(block.num_rebuilds(*context), 0);
  const auto& field = block.get_field_output_port().Eval(*context);
  EXPECT_EQ(field.cloud().size(), 25u);
  EXPECT_EQ(block.num_rebuilds(*context), 1);
  // Time does not matter: the output depends on the cloud only.
  for (int k = 1; k <= 5; ++k) {
    context->SetTime(0.1 * k);
    block.get_field_output_port().Eval(*context);
  }
  EXPECT_EQ(block.num_rebuilds(*context), 1);
  block.get_cloud_input_port().FixValue(context.get(), Grid(0.002, 4));
  EXPECT_EQ(block.num_rebuilds(*context), 1);  // lazily: nothing asked yet
  EXPECT_EQ(block.get_field_output_port().Eval(*context).cloud().size(), 16u);
  block.get_field_output_port().Eval(*context);
  EXPECT_EQ(block.num_rebuilds(*context), 2);
}

// With a frame_motion input a new motion moves the field without a rebuild; a new cloud
// (template) rebuilds it once; the field is the moved cloud's.
TEST(MetaballField, FrameMotionMovesTheFieldWithoutRebuilding) {
  const ImplicitFieldOptions options{.radius = 0.005, .r_min = 0.0025};
  const MetaballField block(options, /*with_frame_motion_input=*/true);
  auto context = block.CreateDefaultContext();
  const PointCloud body = Grid(0.002, 5);
  block.get_cloud_input_port().FixValue(context.get(), body);
  FrameMotion motion;
  const Eigen::Vector3d query(0.004, 0.003, 0.001);
  for (int k = 0; k < 5; ++k) {
    motion.rotation = Eigen::AngleAxisd(0.2 * k, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    motion.translation = Eigen::Vector3d(0.001 * k, -0.0005 * k, 0.0002 * k);
    block.get_frame_motion_input_port().FixValue(context.get(), motion);
    const auto& field = block.get_field_output_port().Eval(*context);
    Eigen::Matrix3Xd moved = motion.rotation * body.positions();
    moved.colwise() += motion.translation;
    const ImplicitField expected(PointCloud(moved), options);
    EXPECT_NEAR(field.Value(query), expected.Value(query), 1e-12) << "motion " << k;
  }
  EXPECT_EQ(block.num_rebuilds(*context), 1);
  block.get_cloud_input_port().FixValue(context.get(), Grid(0.002, 4));
  EXPECT_EQ(block.get_field_output_port().Eval(*context).cloud().size(), 16u);
  EXPECT_EQ(block.num_rebuilds(*context), 2);
  // A copy of the context starts from its own (unbuilt) field.
  auto copy = context->Clone();
  EXPECT_EQ(block.get_field_output_port().Eval(*copy).cloud().size(), 16u);
  EXPECT_EQ(block.num_rebuilds(*copy), 1);
}

TEST(MetaballField, ThresholdInputMovesTheLevelWithoutRebuilding) {
  const ImplicitFieldOptions options{.radius = 0.005, .r_min = 0.0025};
  const MetaballField block(options, MetaballFieldInputs{.threshold = true});
  EXPECT_THROW(block.get_frame_motion_input_port(), std::logic_error);
  auto context = block.CreateDefaultContext();
  block.get_cloud_input_port().FixValue(context.get(), Grid(0.002, 5));
  const Eigen::Vector3d query(0.004, 0.003, 0.001);
  const ImplicitField nominal(Grid(0.002, 5), options);
  for (int k = 1; k <= 4; ++k) {
    const double t = nominal.nominal_threshold() * (1.0 - 0.1 * k);
    block.get_threshold_input_port().FixValue(context.get(), Eigen::Vector3d(t, -0.5 * k, 0.25));
    const ImplicitField& field = block.get_field_output_port().Eval(*context);
    EXPECT_DOUBLE_EQ(field.Value(query), nominal.Value(query) - nominal.nominal_threshold() + t);
    EXPECT_EQ(field.Evaluate(query).df_dt, -0.5 * k);
    EXPECT_EQ(field.Evaluate(query).d2f_dt2, 0.25);
  }
  EXPECT_EQ(block.num_rebuilds(*context), 1);
  block.get_threshold_input_port().FixValue(context.get(), Eigen::Vector3d(-1.0, 0.0, 0.0));
  EXPECT_THAT(ThrowMessage([&] { block.get_field_output_port().Eval(*context); }),
              ::testing::HasSubstr("input 'threshold': ImplicitField::SetThresholdMotion: value"));
}

TEST(MetaballField, FixedSourceInADiagramBuildsOnce) {
  DiagramBuilder b;
  auto* source = b.AddNamedSystem<PointCloudSource>("source", Grid(0.002, 6));
  auto* field = b.AddNamedSystem<MetaballField>("field");
  b.Connect(source->get_cloud_output_port(), field->get_cloud_input_port());
  b.ExportOutput(field->get_field_output_port(), "field");
  auto diagram = b.Build();
  auto root = diagram->CreateDefaultContext();
  for (int k = 0; k < 10; ++k) {
    root->SetTime(0.01 * k);
    diagram->get_output_port(0).Eval<ImplicitField>(*root);
  }
  EXPECT_EQ(field->num_rebuilds(field->GetMyContextFromRoot(*root)), 1);
}

RC_GTEST_PROP(MetaballField, FieldEqualsImplicitFieldDirectly, ()) {
  const double R = GenReal(0.002, 0.02);
  ImplicitFieldOptions options;
  options.radius = R;
  options.r_min = GenReal(0.1, 0.9) * R;
  options.index =
      *rc::gen::element(IndexKind::kHashGrid, IndexKind::kKdTree, IndexKind::kBruteForce);
  const int n = *rc::gen::inRange(0, 40);
  Eigen::Matrix3Xd p(3, n), v(3, n), a(3, n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      p(k, i) = GenReal(-2, 2) * R;
      v(k, i) = GenReal(-1, 1);
      a(k, i) = GenReal(-1, 1);
    }
  const PointCloud cloud(p, v, a);
  const MetaballField block(options);
  auto context = block.CreateDefaultContext();
  block.get_cloud_input_port().FixValue(context.get(), cloud);
  const auto& from_block = block.get_field_output_port().Eval(*context);
  const ImplicitField direct(cloud, options);
  for (int q = 0; q < 5; ++q) {
    const Eigen::Vector3d x(GenReal(-2, 2) * R, GenReal(-2, 2) * R, GenReal(-2, 2) * R);
    const FieldSample s1 = from_block.Evaluate(x);
    const FieldSample s2 = direct.Evaluate(x);
    RC_ASSERT(s1.f == s2.f);
    RC_ASSERT(s1.gradient == s2.gradient);
    RC_ASSERT(s1.hessian == s2.hessian);
    RC_ASSERT(s1.df_dt == s2.df_dt);
    RC_ASSERT(s1.dgradient_dt == s2.dgradient_dt);
    RC_ASSERT(s1.d2f_dt2 == s2.d2f_dt2);
    RC_ASSERT(s1.neighbours == s2.neighbours);
    RC_ASSERT(s1.empty == (n == 0));
  }
  RC_ASSERT(from_block.threshold() == direct.threshold());
}

TEST(MetaballField, EmptyCloudGivesEmptyField) {
  const MetaballField block;
  auto context = block.CreateDefaultContext();
  block.get_cloud_input_port().FixValue(context.get(), PointCloud());
  const auto& field = block.get_field_output_port().Eval(*context);
  const FieldSample s = field.Evaluate(Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_TRUE(s.empty);
  EXPECT_EQ(s.f, field.threshold());
  EXPECT_EQ(s.neighbours, 0);
}

TEST(MetaballField, BadOptionsNameTheParameterAndValue) {
  ImplicitFieldOptions o;
  o.radius = -0.5;
  EXPECT_NE(ThrowMessage([&] { MetaballField b(o); }).find("radius"), std::string::npos);
  EXPECT_THROW(MetaballField{o}, std::invalid_argument);
  o.radius = 0.01;
  o.r_min = 0.02;
  const std::string msg = ThrowMessage([&] { MetaballField b(o); });
  EXPECT_NE(msg.find("r_min"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0.02"), std::string::npos) << msg;
  o.r_min = 0.0;
  EXPECT_THROW(MetaballField{o}, std::invalid_argument);
}

TEST(MetaballField, TooManyPointsThrowsLengthErrorAtEvaluation) {
  ImplicitFieldOptions o;
  o.max_points = 10;
  const MetaballField block(o);
  auto context = block.CreateDefaultContext();
  block.get_cloud_input_port().FixValue(context.get(), Grid(0.002, 4));
  EXPECT_THROW(block.get_field_output_port().Eval(*context), std::length_error);
}

// Known motion (§III.C): with the phantom's true point velocities and accelerations, the field's
// ∂f/∂t and ∂²f/∂t² at a fixed point equal finite differences of f over simulated time.
TEST(MetaballField, WithPhantomTimeDerivativesMatchFiniteDifferences) {
  DiagramBuilder b;
  const double omega = 2.0 * std::numbers::pi * 0.45;
  auto* sine = b.AddNamedSystem<systems::Sine>("actuator", 0.01, omega, 0.0, 1);
  auto* phantom = b.AddNamedSystem<PhantomDynamics>("phantom");
  auto* field = b.AddNamedSystem<MetaballField>("field");
  b.Connect(sine->get_value_output_port(), phantom->get_actuator_input_port());
  b.Connect(phantom->get_cloud_output_port(), field->get_cloud_input_port());
  auto diagram = b.Build();
  SimulatorConfig config;
  config.relative_tolerance = 1e-11;
  config.absolute_tolerance = 1e-13;
  config.progress_bar = false;
  Simulator sim(*diagram, nullptr, config);

  auto field_at = [&](const Eigen::Vector3d& x) {
    const Context& ctx = field->GetMyContextFromRoot(sim.get_context());
    return field->get_field_output_port().Eval(ctx).Evaluate(x);
  };
  auto surface_centre = [&] {
    const Context& ctx = phantom->GetMyContextFromRoot(sim.get_context());
    return Eigen::Vector3d(0, 0, phantom->get_displacement_output_port().Eval(ctx)[0]);
  };
  for (const double t1 : {0.3, 1.1, 2.0}) {
    const double h = 2e-4;
    sim.AdvanceTo(t1 - h);
    // A point 2.5 mm above the moving surface centre, fixed from now on.
    const Eigen::Vector3d x = surface_centre() + Eigen::Vector3d(0.0005, -0.0003, 0.0025);
    const double f_minus = field_at(x).f;
    sim.AdvanceTo(t1);
    const FieldSample s = field_at(x);
    ASSERT_TRUE(s.has_motion);
    ASSERT_GT(s.neighbours, 5);
    sim.AdvanceTo(t1 + h);
    const double f_plus = field_at(x).f;
    const double fd = (f_plus - f_minus) / (2 * h);
    const double fdd = (f_plus - 2 * s.f + f_minus) / (h * h);
    EXPECT_NEAR(s.df_dt, fd, 1e-4 * std::abs(fd) + 1e-6) << "t = " << t1;
    EXPECT_NEAR(s.d2f_dt2, fdd, 2e-2 * std::abs(fdd) + 2e-2) << "t = " << t1;
    EXPECT_GT(std::abs(s.df_dt), 0.1);  // the surface really moves here
  }
  // The field was rebuilt as the state changed (at least once per query time).
  EXPECT_GE(field->num_rebuilds(field->GetMyContextFromRoot(sim.get_context())), 9);
}

}  // namespace
}  // namespace dac::constraints
