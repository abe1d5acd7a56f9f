#include "dac/systems/constraints/marker_template_source.h"

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <Eigen/Geometry>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "test_clouds.h"

namespace dac::constraints {
namespace {

using systems::Context;
using systems::DiagramBuilder;
using systems::Simulator;
using testing::GenReal;
using testing::GenUnitVector;

using testing::ThrowMessage;

Eigen::Vector3d GenVector(double scale) {
  return Eigen::Vector3d(GenReal(-1, 1), GenReal(-1, 1), GenReal(-1, 1)) * scale;
}

Eigen::Matrix3Xd GenPoints(int n, double scale) {
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) = GenVector(scale);
  return p;
}

// M markers; for M ≥ 3 far from collinear: a fixed spread triangle (plus further points) moved
// by a generated perturbation no larger than a third of its sides, so every draw qualifies
// (a rejection loop would never end at rapidcheck's size 0, where every draw is the same).
Eigen::Matrix3Xd GenMarkers(int m) {
  Eigen::Matrix3Xd r = GenPoints(m, 0.1);
  if (m < 3) return r;
  Eigen::Matrix3Xd base = Eigen::Matrix3Xd::Zero(3, m);
  base.col(0) << 0.1, 0.0, 0.0;
  base.col(1) << -0.05, 0.087, 0.0;
  base.col(2) << -0.05, -0.087, 0.02;
  return base + r * 0.3;
}

Eigen::VectorXd Flat(const Eigen::Matrix3Xd& m) {
  return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
}

// Evaluates the block's cloud for markers (and velocities if the block has the input).
PointCloud CloudFor(const MarkerTemplateSource& block, const Eigen::Matrix3Xd& markers,
                    const Eigen::Matrix3Xd* velocities = nullptr, double t = 0.0) {
  auto context = block.CreateDefaultContext();
  context->SetTime(t);
  block.get_markers_input_port().FixValue(context.get(), Flat(markers));
  if (velocities != nullptr) {
    block.get_marker_velocities_input_port().FixValue(context.get(), Flat(*velocities));
  }
  return block.get_cloud_output_port().Eval(*context);
}

Eigen::Matrix3Xd Apply(const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                       const Eigen::Matrix3Xd& p) {
  return (r * p).colwise() + t;
}

RC_GTEST_PROP(MarkerTemplateSource, OneMarkerRecoversTranslation, ()) {
  const PointCloud tmpl(GenPoints(*rc::gen::inRange(1, 30), 0.05));
  const Eigen::Matrix3Xd ref = GenPoints(1, 0.1);
  const MarkerTemplateSource block(tmpl, ref);
  const Eigen::Vector3d t = GenVector(0.2);
  const PointCloud out = CloudFor(block, Apply(Eigen::Matrix3d::Identity(), t, ref));
  RC_ASSERT((out.positions() - (tmpl.positions().colwise() + t)).cwiseAbs().maxCoeff() < 1e-14);
  RC_ASSERT(!out.has_velocities());
}

// With two markers only the rotation that moves the marker axis is observable; a motion whose
// rotation is the minimal one (no twist about the axis) is recovered exactly.
RC_GTEST_PROP(MarkerTemplateSource, TwoMarkersRecoverMinimalRotationMotion, ()) {
  const PointCloud tmpl(GenPoints(*rc::gen::inRange(1, 30), 0.05));
  const Eigen::Matrix3Xd ref = GenMarkers(2);
  RC_PRE((ref.col(1) - ref.col(0)).norm() > 0.01);
  const Eigen::Vector3d a = (ref.col(1) - ref.col(0)).normalized();
  const Eigen::Vector3d b = GenUnitVector();
  RC_PRE(a.dot(b) > -0.99);
  const Eigen::Matrix3d r = Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
  const Eigen::Vector3d t = GenVector(0.2);
  const MarkerTemplateSource block(tmpl, ref);
  const PointCloud out = CloudFor(block, Apply(r, t, ref));
  RC_ASSERT((out.positions() - Apply(r, t, tmpl.positions())).cwiseAbs().maxCoeff() < 1e-12);
}

RC_GTEST_PROP(MarkerTemplateSource, ThreeOrMoreMarkersRecoverAnyRigidMotion, ()) {
  const PointCloud tmpl(GenPoints(*rc::gen::inRange(1, 30), 0.05));
  const int m = *rc::gen::inRange(3, 7);
  const Eigen::Matrix3Xd ref = GenMarkers(m);
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(GenReal(0.0, 3.1), GenUnitVector()).toRotationMatrix();
  const Eigen::Vector3d t = GenVector(0.2);
  const MarkerTemplateSource block(tmpl, ref);
  const PointCloud out = CloudFor(block, Apply(r, t, ref));
  RC_ASSERT((out.positions() - Apply(r, t, tmpl.positions())).cwiseAbs().maxCoeff() < 1e-12);
}

// A smooth motion x(t) = R(t) p + T(t): the cloud's velocities equal the central difference of
// its positions, for M = 1 (translation), 2 (minimal rotation) and ≥ 3 (any rotation).
RC_GTEST_PROP(MarkerTemplateSource, VelocitiesMatchFiniteDifferencesOfRigidMotion, ()) {
  const int m = *rc::gen::inRange(1, 6);
  const PointCloud tmpl(GenPoints(*rc::gen::inRange(1, 20), 0.05));
  const Eigen::Matrix3Xd ref = GenMarkers(m);
  if (m == 2) RC_PRE((ref.col(1) - ref.col(0)).norm() > 0.01);
  const Eigen::Vector3d t0 = GenVector(0.2), v = GenVector(0.3);
  const Eigen::Vector3d axis = GenUnitVector();
  const double w = GenReal(-2.0, 2.0);
  const Eigen::Vector3d a = m == 2 ? (ref.col(1) - ref.col(0)).normalized() : Eigen::Vector3d();
  const Eigen::Vector3d b0 = GenUnitVector(), b1 = GenVector(1.0);
  auto rotation = [&](double t) -> Eigen::Matrix3d {
    if (m == 1) return Eigen::Matrix3d::Identity();
    if (m == 2)
      return Eigen::Quaterniond::FromTwoVectors(a, (b0 + t * b1).normalized()).toRotationMatrix();
    return Eigen::AngleAxisd(w * t + 0.3, axis).toRotationMatrix();
  };
  auto markers = [&](double t) { return Apply(rotation(t), t0 + t * v, ref); };
  const double t = GenReal(0.0, 0.5);
  if (m == 2) RC_PRE(a.dot((b0 + t * b1).normalized()) > -0.9);
  const double h = 1e-6;
  const Eigen::Matrix3Xd mdot = (markers(t + h) - markers(t - h)) / (2 * h);
  MarkerTemplateOptions options;
  options.velocity_input = true;
  const MarkerTemplateSource block(tmpl, ref, options);
  const Eigen::Matrix3Xd mt = markers(t);
  const PointCloud out = CloudFor(block, mt, &mdot, t);
  RC_ASSERT(out.has_velocities());
  const Eigen::Matrix3Xd fd = (Apply(rotation(t + h), t0 + (t + h) * v, tmpl.positions()) -
                               Apply(rotation(t - h), t0 + (t - h) * v, tmpl.positions())) /
                              (2 * h);
  const double scale = fd.cwiseAbs().maxCoeff() + 1e-3;
  RC_ASSERT((out.velocities() - fd).cwiseAbs().maxCoeff() < 1e-6 * scale);
}

// Known motion (eq. 15-16 needs ẍᵢ): for M = 1 and M ≥ 3 markers on a smooth rigid motion with
// angular acceleration, the cloud's accelerations equal the central difference of the exact
// point velocities.
RC_GTEST_PROP(MarkerTemplateSource, AccelerationsMatchFiniteDifferencesOfRigidMotion, ()) {
  const int m = *rc::gen::element(1, 3, 4, 6);
  const PointCloud tmpl(GenPoints(*rc::gen::inRange(1, 20), 0.05));
  const Eigen::Matrix3Xd ref = GenMarkers(m);
  const Eigen::Vector3d t0 = GenVector(0.2), v = GenVector(0.3), acc = GenVector(0.5);
  const Eigen::Vector3d axis = GenUnitVector();
  const double w = GenReal(-2.0, 2.0), dw = GenReal(-3.0, 3.0);
  auto rotation = [&](double t) -> Eigen::Matrix3d {
    if (m == 1) return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(w * t + 0.5 * dw * t * t + 0.3, axis).toRotationMatrix();
  };
  auto translation = [&](double t) -> Eigen::Vector3d { return t0 + t * v + 0.5 * t * t * acc; };
  auto markers = [&](double t) { return Apply(rotation(t), translation(t), ref); };
  auto points = [&](double t) { return Apply(rotation(t), translation(t), tmpl.positions()); };
  const double t = GenReal(0.0, 0.5), h = 1e-4;
  auto deriv = [&](auto f, double at) { return ((f(at + h) - f(at - h)) / (2 * h)).eval(); };
  auto second = [&](auto f, double at) {
    return ((f(at + h) - 2.0 * f(at) + f(at - h)) / (h * h)).eval();
  };
  const Eigen::Matrix3Xd mt = markers(t), mdot = deriv(markers, t), mddot = second(markers, t);
  MarkerTemplateOptions options;
  options.velocity_input = true;
  options.acceleration_input = true;
  const MarkerTemplateSource block(tmpl, ref, options);
  auto context = block.CreateDefaultContext();
  context->SetTime(t);
  block.get_markers_input_port().FixValue(context.get(), Flat(mt));
  block.get_marker_velocities_input_port().FixValue(context.get(), Flat(mdot));
  block.get_marker_accelerations_input_port().FixValue(context.get(), Flat(mddot));
  const PointCloud& out = block.get_cloud_output_port().Eval(*context);
  RC_ASSERT(out.has_accelerations());
  const Eigen::Matrix3Xd fd = second(points, t);
  const double scale = fd.cwiseAbs().maxCoeff() + 1e-2;
  RC_ASSERT((out.accelerations() - fd).cwiseAbs().maxCoeff() < 1e-4 * scale);
}

// The template and frame_motion outputs describe the same cloud: xᵢ = R qᵢ + c with the same
// velocities and accelerations, while tracking and while holding (frozen: zero rates).
RC_GTEST_PROP(MarkerTemplateSource, TemplateAndFrameMotionReproduceTheCloud, ()) {
  const int m = *rc::gen::element(1, 2, 3, 4);
  const PointCloud tmpl(GenPoints(*rc::gen::inRange(1, 20), 0.05));
  const Eigen::Matrix3Xd ref = GenMarkers(m);
  if (m == 2) RC_PRE((ref.col(1) - ref.col(0)).norm() > 0.01);
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(GenReal(-3.0, 3.0), GenUnitVector()).toRotationMatrix();
  const Eigen::Matrix3Xd markers = Apply(rot, GenVector(0.2), ref);
  MarkerTemplateOptions options;
  options.velocity_input = true;
  options.acceleration_input = m != 2;
  const MarkerTemplateSource block(tmpl, ref, options);
  auto context = block.CreateDefaultContext();
  block.get_markers_input_port().FixValue(context.get(), Flat(markers));
  block.get_marker_velocities_input_port().FixValue(context.get(), Flat(GenPoints(m, 0.3)));
  if (options.acceleration_input) {
    block.get_marker_accelerations_input_port().FixValue(context.get(), Flat(GenPoints(m, 0.5)));
  }
  const bool hold = *rc::gen::arbitrary<bool>();
  if (hold) {  // latch the transform, then lose a marker
    systems::Simulator simulator(block, std::move(context));
    simulator.AdvanceTo(0.0);
    context = simulator.get_context().Clone();
    Eigen::VectorXd lost = Flat(markers);
    lost[0] = std::nan("");
    block.get_markers_input_port().FixValue(context.get(), lost);
  }
  const PointCloud& cloud = block.get_cloud_output_port().Eval(*context);
  const auto& q = block.get_template_output_port().Eval(*context).positions();
  const auto& f = block.get_frame_motion_output_port().Eval(*context);
  RC_ASSERT(f.has_rates);
  RC_ASSERT((Apply(f.rotation, f.translation, q) - cloud.positions()).cwiseAbs().maxCoeff() <
            1e-14);
  RC_ASSERT(
      (Apply(f.rotation_rate, f.translation_rate, q) - cloud.velocities()).cwiseAbs().maxCoeff() <
      1e-13);
  if (hold) RC_ASSERT(f.rotation_rate.isZero(0.0) && f.translation_rate.isZero(0.0));
  if (options.acceleration_input) {
    RC_ASSERT(
        (Apply(f.rotation_acceleration, f.translation_acceleration, q) - cloud.accelerations())
            .cwiseAbs()
            .maxCoeff() < 1e-13);
  }
}

TEST(MarkerTemplateSource, AccelerationInputNeedsVelocitiesAndNotTwoMarkers) {
  const PointCloud tmpl(Eigen::Matrix3Xd::Zero(3, 2));
  Eigen::Matrix3Xd two(3, 2);
  two << 0, 0.1, 0, 0, 0, 0;
  MarkerTemplateOptions options;
  options.acceleration_input = true;
  EXPECT_NE(ThrowMessage([&] {
              MarkerTemplateSource(tmpl, two.leftCols(1), options);
            }).find("acceleration_input needs options.velocity_input"),
            std::string::npos);
  options.velocity_input = true;
  EXPECT_NE(
      ThrowMessage([&] { MarkerTemplateSource(tmpl, two, options); }).find("not offered for M = 2"),
      std::string::npos);
  EXPECT_NO_THROW(MarkerTemplateSource(tmpl, two.leftCols(1), options));
}

TEST(MarkerTemplateSource, InvisibleMarkersHoldTheLastValidTransform) {
  Eigen::Matrix3Xd p(3, 4);
  p << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  const PointCloud tmpl(p * 0.01);
  Eigen::Matrix3Xd ref(3, 3);
  ref << 0, 0.05, 0, 0, 0, 0.05, 0, 0, 0;
  MarkerTemplateOptions options;
  options.velocity_input = true;
  DiagramBuilder b;
  auto* block = b.AddNamedSystem<MarkerTemplateSource>("markers", tmpl, ref, options);
  b.ExportInput(block->get_markers_input_port(), "markers");
  b.ExportInput(block->get_marker_velocities_input_port(), "marker_velocities");
  auto diagram = b.Build();
  systems::SimulatorConfig config;
  config.progress_bar = false;
  Simulator sim(*diagram, nullptr, config);
  Context& root = sim.get_mutable_context();
  const Context& ctx = block->GetMyContextFromRoot(root);
  auto cloud = [&]() -> const PointCloud& { return block->get_cloud_output_port().Eval(ctx); };
  auto status = [&]() { return Eigen::Vector2d(block->get_status_output_port().Eval(ctx)); };
  const Eigen::VectorXd nan = Eigen::VectorXd::Constant(9, std::nan(""));
  const Eigen::VectorXd vel = Eigen::VectorXd::Constant(9, 0.1);

  // Never seen: the template at the reference pose, flagged, age +inf.
  diagram->get_input_port(0).FixValue(&root, nan);
  diagram->get_input_port(1).FixValue(&root, vel);
  EXPECT_EQ((cloud().positions() - tmpl.positions()).norm(), 0.0);
  EXPECT_EQ(status()[0], 0.0);
  EXPECT_EQ(status()[1], std::numeric_limits<double>::infinity());

  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t(0.01, 0.02, 0.03);
  diagram->get_input_port(0).FixValue(&root, Flat(Apply(r, t, ref)));
  sim.AdvanceTo(0.05);  // latched at 0, 0.01, …, 0.05
  EXPECT_LT((cloud().positions() - Apply(r, t, tmpl.positions())).norm(), 1e-14);
  EXPECT_EQ(status(), Eigen::Vector2d(1.0, 0.0));
  EXPECT_GT(cloud().velocities().norm(), 0.0);

  // One marker lost (a NaN coordinate): hold, frozen, flagged with the age of the transform.
  Eigen::VectorXd lost = Flat(Apply(r, t, ref));
  lost[4] = std::nan("");
  diagram->get_input_port(0).FixValue(&root, lost);
  sim.AdvanceTo(0.083);
  EXPECT_LT((cloud().positions() - Apply(r, t, tmpl.positions())).norm(), 1e-14);
  EXPECT_EQ(cloud().velocities().norm(), 0.0);
  EXPECT_EQ(status()[0], 0.0);
  EXPECT_NEAR(status()[1], 0.083 - 0.05, 1e-12);

  // Back in view: follows the markers at once.
  diagram->get_input_port(0).FixValue(&root, Flat(Apply(r.transpose(), -t, ref)));
  EXPECT_LT((cloud().positions() - Apply(r.transpose(), -t, tmpl.positions())).norm(), 1e-14);
  EXPECT_EQ(status(), Eigen::Vector2d(1.0, 0.0));
}

TEST(MarkerTemplateSource, BadReferenceMarkersAreRejectedWithTheReason) {
  const PointCloud tmpl(Eigen::Matrix3Xd::Zero(3, 2));
  EXPECT_NE(
      ThrowMessage([&] { MarkerTemplateSource s(tmpl, Eigen::Matrix3Xd(3, 0)); }).find("0 markers"),
      std::string::npos);
  Eigen::Matrix3Xd two(3, 2);
  two << 1, 1, 2, 2, 3, 3;
  EXPECT_NE(ThrowMessage([&] { MarkerTemplateSource s(tmpl, two); }).find("coincide"),
            std::string::npos);
  Eigen::Matrix3Xd line(3, 3);
  line << 0, 1, 2, 0, 1, 2, 0, 1, 2;
  EXPECT_NE(ThrowMessage([&] { MarkerTemplateSource s(tmpl, line); }).find("collinear"),
            std::string::npos);
  Eigen::Matrix3Xd bad = Eigen::Matrix3Xd::Zero(3, 1);
  bad(1, 0) = std::nan("");
  EXPECT_NE(ThrowMessage([&] { MarkerTemplateSource s(tmpl, bad); }).find("not finite"),
            std::string::npos);
  MarkerTemplateOptions o;
  o.hold_period = -1;
  EXPECT_NE(ThrowMessage([&] {
              MarkerTemplateSource s(tmpl, Eigen::Matrix3Xd::Zero(3, 1), o);
            }).find("hold_period = -1"),
            std::string::npos);
  const MarkerTemplateSource ok(tmpl, Eigen::Matrix3Xd::Zero(3, 1));
  MarkerTransform tf;
  EXPECT_NE(ThrowMessage([&] {
              ok.Fit(Eigen::VectorXd::Zero(6), Eigen::VectorXd(), &tf);
            }).find("markers has 6 entries"),
            std::string::npos);
}

}  // namespace
}  // namespace dac::constraints
