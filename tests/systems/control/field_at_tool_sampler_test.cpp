// FieldAtToolSampler: ports as the header lists them (no state, no events, both outputs direct
// feedthrough of both inputs); the "field_at_tool" output is constraints::ImplicitField::Evaluate
// at the tool point, field by field, and "level_set" is its f (random clouds, static and moving,
// random tool points); one sample serves both outputs and repeated evaluations (cache validity;
// a counting field source is computed once), and exactly a new dynamics or field invalidates it;
// an empty field (the ports' model value) gives f = T and ∇f = 0; in a diagram with the metaball
// field block and a moving cloud the sample carries the motion; a tick allocates nothing; and
// missing or mistyped inputs name the port.
#include "dac/systems/control/field_at_tool_sampler.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "allocation_counter.h"
#include "block_test_support.h"
#include "control_test_support.h"
#include "dac/systems/constraints/metaball_field.h"
#include "dac/systems/framework/diagram_builder.h"

namespace dac::control {
namespace {

using multibody::RobotDynamics;
using systems::Context;

RobotDynamics ToolAt(int n, const Eigen::Vector3d& x) {
  RobotDynamics d(n);
  d.tool_position = x;
  return d;
}

void ExpectSameSample(const constraints::FieldSample& got, const constraints::FieldSample& want) {
  RC_ASSERT(got.f == want.f);
  RC_ASSERT(got.gradient == want.gradient);
  RC_ASSERT(got.hessian == want.hessian);
  RC_ASSERT(got.df_dt == want.df_dt);
  RC_ASSERT(got.dgradient_dt == want.dgradient_dt);
  RC_ASSERT(got.d2f_dt2 == want.d2f_dt2);
  RC_ASSERT(got.neighbours == want.neighbours);
  RC_ASSERT(got.nearest_distance == want.nearest_distance);
  RC_ASSERT(got.empty == want.empty);
  RC_ASSERT(got.has_motion == want.has_motion);
}

TEST(FieldAtToolSampler, PortsAreAsDocumented) {
  const FieldAtToolSampler block(7);
  ASSERT_EQ(block.num_input_ports(), 2);
  ASSERT_EQ(block.num_output_ports(), 3);
  EXPECT_EQ(block.get_dynamics_input_port().get_name(), "dynamics");
  EXPECT_EQ(block.get_dynamics_input_port()->type_info(), typeid(RobotDynamics));
  EXPECT_EQ(block.get_field_input_port().get_name(), "field");
  EXPECT_EQ(block.get_field_input_port()->type_info(), typeid(constraints::ImplicitField));
  EXPECT_EQ(block.get_field_at_tool_output_port().get_name(), "field_at_tool");
  EXPECT_EQ(block.get_field_at_tool_output_port()->type_info(), typeid(FieldAtTool));
  EXPECT_EQ(block.get_level_set_output_port().get_name(), "level_set");
  EXPECT_EQ(block.get_level_set_output_port().size(), 1);
  EXPECT_EQ(block.get_nominal_level_output_port().get_name(), "nominal_level");
  EXPECT_EQ(block.get_nominal_level_output_port().size(), 1);
  EXPECT_EQ(block.num_continuous_states(), 0);
  EXPECT_EQ(block.num_discrete_state_groups(), 0);
  EXPECT_EQ(block.num_abstract_states(), 0);
  EXPECT_TRUE(block.events().empty());
  EXPECT_TRUE(block.witnesses().empty());
  for (int i = 0; i < 2; ++i) {
    for (int o = 0; o < 3; ++o) EXPECT_TRUE(block.HasDirectFeedthrough(i, o)) << i << " " << o;
  }
  // The "field" model value is the empty field; the dynamics model is sized for n joints.
  const auto& model =
      block.get_field_input_port()->model_value().get_value<constraints::ImplicitField>();
  EXPECT_EQ(model.cloud().size(), 0u);
  EXPECT_EQ(block.get_dynamics_input_port()
                ->model_value()
                .get_value<RobotDynamics>()
                .tool_jacobian.cols(),
            7);
  test::ExpectThrowNaming<std::invalid_argument>([] { FieldAtToolSampler(0); },
                                                 {"FieldAtToolSampler", "num_joints", "0"});
}

RC_GTEST_PROP(FieldAtToolSampler, SampleIsTheFieldsEvaluateAtTheToolPoint, ()) {
  const int count = *rc::gen::inRange(1, 40);
  const Eigen::Matrix3Xd points = test::RandomMatrix(3, count) * 0.02;
  const bool moving = *rc::gen::arbitrary<bool>();
  constraints::ImplicitFieldOptions options;
  options.radius = 0.005 * *rc::gen::inRange(1, 5);
  options.r_min = options.radius / 2;
  const constraints::ImplicitField field =
      moving
          ? constraints::ImplicitField(constraints::PointCloud(points, test::RandomMatrix(3, count),
                                                               test::RandomMatrix(3, count)),
                                       options)
          : constraints::ImplicitField(constraints::PointCloud(points), options);
  const Eigen::Vector3d x = test::RandomVector(3) * 0.025;
  const int n = *rc::gen::inRange(1, 8);

  FieldAtToolSampler block(n);
  auto context = block.CreateDefaultContext();
  RobotDynamics d = test::RandomDynamics(n);
  d.tool_position = x;
  block.get_dynamics_input_port().FixValue(context.get(), d);
  block.get_field_input_port().FixValue(context.get(), field);
  const FieldAtTool& at = block.get_field_at_tool_output_port().Eval(*context);
  const double level = block.get_level_set_output_port().Eval(*context)(0);

  const constraints::FieldSample expected = field.Evaluate(x);
  RC_CLASSIFY(expected.neighbours > 0, "near the cloud");
  RC_CLASSIFY(moving);
  ExpectSameSample(at, expected);
  // The laws' form is the same sample, field by field (FieldAtTool's table).
  RC_ASSERT(at.f == expected.f);
  RC_ASSERT(at.gradient == expected.gradient);
  RC_ASSERT(at.hessian == expected.hessian);
  RC_ASSERT(at.has_motion == moving);
  RC_ASSERT(at.df_dt == expected.df_dt);
  RC_ASSERT(at.dgradient_dt == expected.dgradient_dt);
  RC_ASSERT(at.d2f_dt2 == expected.d2f_dt2);
  RC_ASSERT(level == expected.f);
  RC_ASSERT(level == field.Value(x));
}

/// A field source that counts its computations; its field changes with time.
class CountingFieldSource final : public systems::LeafSystem {
 public:
  explicit CountingFieldSource(Eigen::Matrix3Xd points) : points_(std::move(points)) {
    DeclareAbstractOutputPort<constraints::ImplicitField>(
        "field", MakeEmptyImplicitField(),
        [this](const Context& c, constraints::ImplicitField* out) {
          ++calls;
          Eigen::Matrix3Xd moved = points_;
          moved.row(0).array() += c.get_time();
          *out = test::MakeField(std::move(moved), 0.05, 0.025);
        },
        {systems::DependencyTicket::time()});
  }
  mutable int calls = 0;

 private:
  Eigen::Matrix3Xd points_;
};

TEST(FieldAtToolSampler, OneCachedSampleServesBothOutputsUntilAnInputChanges) {
  systems::DiagramBuilder b;
  auto* source = b.AddNamedSystem<CountingFieldSource>("source", Eigen::Matrix3Xd::Zero(3, 1));
  auto* sampler = b.AddNamedSystem<FieldAtToolSampler>("sampler", 3);
  b.Connect(source->get_output_port(0), sampler->get_field_input_port());
  const int dynamics = b.ExportInput(sampler->get_dynamics_input_port(), "dynamics");
  auto diagram = b.Build("sampling");
  auto context = diagram->CreateDefaultContext();
  const Context& sc = sampler->GetMyContextFromRoot(*context);
  const int sample_entry = sampler->get_field_at_tool_output_port()->cache_index();
  const int level_entry = sampler->get_level_set_output_port()->cache_index();
  const auto valid = [&](int entry) { return sc.is_cache_entry_valid(entry); };

  const Eigen::Vector3d x(0.01, 0.0, 0.02);
  diagram->get_input_port(dynamics).FixValue(context.get(), ToolAt(3, x));
  EXPECT_FALSE(valid(sample_entry));
  EXPECT_FALSE(valid(level_entry));
  // The level brings the sample up to date; the sample is then not recomputed.
  const double level = sampler->get_level_set_output_port().Eval(sc)(0);
  EXPECT_TRUE(valid(sample_entry));
  EXPECT_TRUE(valid(level_entry));
  const FieldAtTool* sample = &sampler->get_field_at_tool_output_port().Eval(sc);
  EXPECT_EQ(sample->f, level);
  EXPECT_EQ(&sampler->get_field_at_tool_output_port().Eval(sc), sample);
  sampler->get_level_set_output_port().Eval(sc);
  EXPECT_EQ(source->calls, 1);
  EXPECT_EQ(level, test::MakeField(Eigen::Matrix3Xd::Zero(3, 1), 0.05, 0.025).Value(x));

  // New dynamics (a new tool point): both outputs stale; the field is not recomputed.
  const Eigen::Vector3d x2(0.0, 0.01, 0.03);
  diagram->get_input_port(dynamics).FixValue(context.get(), ToolAt(3, x2));
  EXPECT_FALSE(valid(sample_entry));
  EXPECT_FALSE(valid(level_entry));
  EXPECT_EQ(sampler->get_level_set_output_port().Eval(sc)(0),
            test::MakeField(Eigen::Matrix3Xd::Zero(3, 1), 0.05, 0.025).Value(x2));
  EXPECT_EQ(source->calls, 1);
  // A new field (time moves the source's points): both stale, the field computed once more.
  context->SetTime(0.01);
  EXPECT_FALSE(valid(sample_entry));
  EXPECT_FALSE(valid(level_entry));
  Eigen::Matrix3Xd moved = Eigen::Matrix3Xd::Zero(3, 1);
  moved(0, 0) = 0.01;
  EXPECT_EQ(sampler->get_field_at_tool_output_port().Eval(sc).f,
            test::MakeField(moved, 0.05, 0.025).Value(x2));
  EXPECT_EQ(sampler->get_level_set_output_port().Eval(sc)(0),
            test::MakeField(moved, 0.05, 0.025).Value(x2));
  EXPECT_EQ(source->calls, 2);
}

RC_GTEST_PROP(FieldAtToolSampler, TheNominalLevelIsTheLevelAgainstTheNominalThreshold, ()) {
  // A margin lowers T by δ: f falls by δ everywhere, the nominal level f + T₀ − T does not move
  // (the mode switch's levels stay where they are in space); with no margin it is f, exactly.
  const Eigen::Vector3d x = test::RandomVector(3) * 0.03;
  constraints::ImplicitField field = test::MakeField(Eigen::Matrix3Xd::Zero(3, 1), 0.05, 0.025);
  FieldAtToolSampler block(3);
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), ToolAt(3, x));
  block.get_field_input_port().FixValue(context.get(), field);
  const double f0 = block.get_level_set_output_port().Eval(*context)(0);
  RC_ASSERT(block.get_nominal_level_output_port().Eval(*context)(0) == f0);
  const double delta = *rc::gen::inRange(1, 100) * 1e-3 * field.nominal_threshold();
  field.SetThresholdMotion(
      {.value = field.nominal_threshold() - delta, .rate = 0.0, .acceleration = 0.0});
  block.get_field_input_port().FixValue(context.get(), field);
  const double f = block.get_level_set_output_port().Eval(*context)(0);
  RC_ASSERT(std::abs(f - (f0 - delta)) <= 1e-12);
  RC_ASSERT(std::abs(block.get_nominal_level_output_port().Eval(*context)(0) - f0) <= 1e-12);
}

TEST(FieldAtToolSampler, AnEmptyFieldGivesTheThresholdAndNoGradient) {
  FieldAtToolSampler block(3);
  auto context = block.CreateDefaultContext();
  const constraints::ImplicitField empty = MakeEmptyImplicitField();
  block.get_field_input_port().FixValue(context.get(), empty);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d::Zero().eval(), Eigen::Vector3d(0.3, -2.0, 1.0),
                                   Eigen::Vector3d(1e-4, 0, 0)}) {
    block.get_dynamics_input_port().FixValue(context.get(), ToolAt(3, x));
    const FieldAtTool& at = block.get_field_at_tool_output_port().Eval(*context);
    EXPECT_TRUE(at.empty);
    EXPECT_EQ(at.neighbours, 0);
    EXPECT_EQ(at.f, empty.threshold());
    EXPECT_TRUE(at.gradient.isZero(0));
    EXPECT_TRUE(at.hessian.isZero(0));
    EXPECT_FALSE(at.has_motion);
    EXPECT_EQ(block.get_level_set_output_port().Eval(*context)(0), empty.threshold());
  }
  // Far from every point of a non-empty field: the same, T and no gradient.
  Eigen::Matrix3Xd points(3, 1);
  points.col(0) = Eigen::Vector3d::Zero();
  const auto field = test::MakeField(points, 0.01, 0.005);
  block.get_field_input_port().FixValue(context.get(), field);
  block.get_dynamics_input_port().FixValue(context.get(), ToolAt(3, Eigen::Vector3d(0.5, 0, 0)));
  const FieldAtTool& far = block.get_field_at_tool_output_port().Eval(*context);
  EXPECT_FALSE(far.empty);
  EXPECT_EQ(far.f, field.threshold());
  EXPECT_TRUE(far.gradient.isZero(0));
}

TEST(FieldAtToolSampler, SamplesTheMetaballFieldBlockWithItsMotion) {
  // A moving cloud (known point velocities) through the metaball field block: the sample has
  // motion and its time derivatives are the field's own at the tool point.
  const Eigen::Matrix3Xd points = test::PatchPoints(0.0, 0.0, 0.0, 0.02, 0.0025);
  const Eigen::Matrix3Xd velocities = Eigen::Matrix3Xd::Constant(3, points.cols(), 0.01);
  const constraints::PointCloud cloud(points, velocities, Eigen::Matrix3Xd::Zero(3, points.cols()));
  constraints::ImplicitFieldOptions options;  // R = 5 mm, r_min = 2.5 mm
  systems::DiagramBuilder b;
  auto* metaballs = b.AddNamedSystem<constraints::MetaballField>("metaballs", options);
  auto* sampler = b.AddNamedSystem<FieldAtToolSampler>("sampler", 3);
  b.FixInput(metaballs->get_cloud_input_port(), cloud);
  b.Connect(metaballs->get_field_output_port(), sampler->get_field_input_port());
  const int dynamics = b.ExportInput(sampler->get_dynamics_input_port(), "dynamics");
  const int level = b.ExportOutput(sampler->get_level_set_output_port(), "level_set");
  auto diagram = b.Build("metaball_sampling");
  auto context = diagram->CreateDefaultContext();
  const Eigen::Vector3d x(0.001, -0.002, 0.004);
  diagram->get_input_port(dynamics).FixValue(context.get(), ToolAt(3, x));
  const FieldAtTool& at =
      sampler->get_field_at_tool_output_port().Eval(sampler->GetMyContextFromRoot(*context));
  const constraints::ImplicitField reference(cloud, options);
  const constraints::FieldSample expected = reference.Evaluate(x);
  ASSERT_GT(expected.neighbours, 0);
  EXPECT_TRUE(at.has_motion);
  EXPECT_NE(at.df_dt, 0.0);
  EXPECT_NEAR(at.f, expected.f, 1e-15);
  EXPECT_NEAR(at.df_dt, expected.df_dt, 1e-12 * (1 + std::abs(expected.df_dt)));
  EXPECT_TRUE(at.gradient.isApprox(expected.gradient, 1e-13));
  EXPECT_EQ(diagram->get_output_port(level).Eval(*context)(0), at.f);
}

TEST(FieldAtToolSampler, SamplingANewToolPointAllocatesNothing) {
  FieldAtToolSampler block(7);
  auto context = block.CreateDefaultContext();
  const Eigen::Matrix3Xd points = test::PatchPoints(0.0, 0.0, 0.0, 0.05, 0.0025);
  block.get_field_input_port().FixValue(context.get(), test::MakeField(points, 0.005, 0.0025));
  systems::Value<RobotDynamics> dynamics(ToolAt(7, Eigen::Vector3d(0.0, 0.0, 0.004)));
  block.get_dynamics_input_port().port().FixValue(context.get(), dynamics);
  block.get_level_set_output_port().Eval(*context);  // warm-up
  double sum = 0.0;
  const long allocations = test::CountAllocations([&] {
    for (int k = 0; k < 200; ++k) {
      dynamics.get_mutable_value<RobotDynamics>().tool_position.x() = 1e-4 * k - 0.01;
      block.get_dynamics_input_port().port().FixValue(context.get(), dynamics);
      sum += block.get_level_set_output_port().Eval(*context)(0);
      sum += block.get_field_at_tool_output_port().Eval(*context).gradient.z();
    }
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(FieldAtToolSampler, MissingAndMistypedInputsNameThePort) {
  FieldAtToolSampler block(3);
  block.set_name("sampler");
  auto context = block.CreateDefaultContext();
  block.get_dynamics_input_port().FixValue(context.get(), ToolAt(3, Eigen::Vector3d::Zero()));
  test::ExpectThrowNaming<std::logic_error>(
      [&] { block.get_level_set_output_port().Eval(*context); }, {"field", "sampler"});
  FieldAtToolSampler no_dynamics(3);
  no_dynamics.set_name("blind");
  auto c2 = no_dynamics.CreateDefaultContext();
  no_dynamics.get_field_input_port().FixValue(c2.get(), MakeEmptyImplicitField());
  test::ExpectThrowNaming<std::logic_error>(
      [&] { no_dynamics.get_field_at_tool_output_port().Eval(*c2); }, {"dynamics", "blind"});
  // A point cloud, or a vector, is not a field.
  test::ExpectThrowNaming<std::logic_error>(
      [&] {
        block.get_field_input_port().port().FixValue(context.get(), constraints::PointCloud());
      },
      {"field", "sampler"});
  test::ExpectThrowNaming<std::logic_error>(
      [&] {
        block.get_dynamics_input_port().port().FixValue(context.get(), Eigen::VectorXd::Zero(3));
      },
      {"dynamics", "sampler"});
}

}  // namespace
}  // namespace dac::control
