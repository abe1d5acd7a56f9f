#include "dac/systems/constraints/phantom_dynamics.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <new>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/sine.h"
#include "test_clouds.h"

// The replaced operator new/delete below pair malloc with free on purpose.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Counts heap allocations so that a test can check that evaluations allocate nothing. This
// replaces the global operator new of this test binary only (instrumentation, not a mock).
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace dac::constraints {
namespace {

using systems::Context;
using systems::DiagramBuilder;
using systems::Simulator;
using systems::SimulatorConfig;
using testing::GenReal;
using testing::GenUnitVector;

const double kOmega = 2.0 * std::numbers::pi * 0.45;

using testing::ThrowMessage;

struct Rig {
  std::unique_ptr<systems::Diagram> diagram;
  PhantomDynamics* phantom = nullptr;
  std::unique_ptr<Simulator> sim;

  explicit Rig(const PhantomOptions& options = {}, double rtol = 1e-8) {
    DiagramBuilder b;
    auto* sine = b.AddNamedSystem<systems::Sine>("actuator", 0.01, kOmega, 0.0, 1);
    phantom = b.AddNamedSystem<PhantomDynamics>("phantom", options);
    b.Connect(sine->get_value_output_port(), phantom->get_actuator_input_port());
    diagram = b.Build();
    SimulatorConfig config;
    config.relative_tolerance = rtol;
    config.absolute_tolerance = rtol * 1e-2;
    config.progress_bar = false;
    sim = std::make_unique<Simulator>(*diagram, nullptr, config);
  }
  const Context& ctx() const { return phantom->GetMyContextFromRoot(sim->get_context()); }
  const PointCloud& cloud() const { return phantom->get_cloud_output_port().Eval(ctx()); }
  Eigen::VectorXd markers() const { return phantom->get_markers_output_port().Eval(ctx()); }
  Eigen::VectorXd displacement() const {
    return phantom->get_displacement_output_port().Eval(ctx());
  }
};

// §III.D: a 1 cm, 0.45 Hz actuator sinusoid moves the gel surface about 1 cm.
TEST(PhantomDynamics, SineActuatorGivesAboutOneCentimetreSurfaceMotion) {
  Rig rig;
  const PhantomDynamics& p = *rig.phantom;
  // The centre point of the default (odd) grid.
  Eigen::Index centre = 0;
  (p.rest_positions().colwise().norm()).minCoeff(&centre);
  ASSERT_NEAR(p.rest_positions().col(centre).norm(), 0.0, 1e-15);
  rig.sim->AdvanceTo(5.0);  // transients decay like exp(−ζω t) = exp(−22 t)
  double zmin = 1, zmax = -1, cmin = 1, cmax = -1, rim_max = 0;
  const double period = 1.0 / 0.45;
  for (double t = 5.0; t <= 5.0 + 2 * period; t += 0.002) {
    rig.sim->AdvanceTo(t);
    const double z = rig.displacement()[0];
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
    const double c = rig.cloud().position(static_cast<std::size_t>(centre)).z();
    cmin = std::min(cmin, c);
    cmax = std::max(cmax, c);
    rim_max = std::max(rim_max, std::abs(rig.cloud().position(0).z()));  // a corner
  }
  EXPECT_NEAR(0.5 * (zmax - zmin), 0.01, 2e-4);
  EXPECT_NEAR(0.5 * (cmax - cmin), 0.01, 2e-4);
  EXPECT_NEAR(rim_max, 0.01 * p.options().rim_fraction, 3e-4);  // the rim moves less
}

// The known-motion output: velocities and accelerations are the time derivatives of positions.
TEST(PhantomDynamics, CloudVelocitiesAndAccelerationsMatchFiniteDifferences) {
  Rig rig({}, 1e-11);
  for (const double t1 : {0.05, 0.7, 3.0}) {
    const double h = 1e-3;
    rig.sim->AdvanceTo(t1 - h);
    const Eigen::Matrix3Xd p_minus = rig.cloud().positions();
    rig.sim->AdvanceTo(t1);
    const PointCloud now = rig.cloud();
    ASSERT_TRUE(now.has_velocities());
    ASSERT_TRUE(now.has_accelerations());
    EXPECT_DOUBLE_EQ(now.timestamp(), t1);
    rig.sim->AdvanceTo(t1 + h);
    const Eigen::Matrix3Xd p_plus = rig.cloud().positions();
    const Eigen::Matrix3Xd fd_v = (p_plus - p_minus) / (2 * h);
    const Eigen::Matrix3Xd fd_a = (p_plus - 2 * now.positions() + p_minus) / (h * h);
    const double vscale = now.velocities().cwiseAbs().maxCoeff();
    const double ascale = now.accelerations().cwiseAbs().maxCoeff();
    ASSERT_GT(vscale, 1e-4);
    ASSERT_GT(ascale, 1e-3);
    EXPECT_LT((fd_v - now.velocities()).cwiseAbs().maxCoeff(), 1e-3 * vscale + 1e-9) << t1;
    EXPECT_LT((fd_a - now.accelerations()).cwiseAbs().maxCoeff(), 1e-2 * ascale + 1e-6) << t1;
  }
}

TEST(PhantomDynamics, DefaultMarkersAreSurfacePoints) {
  Rig rig;
  for (const double t : {0.0, 0.4, 1.3}) {
    rig.sim->AdvanceTo(t);
    const Eigen::VectorXd m = rig.markers();
    ASSERT_EQ(m.size(), 6);
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d mk = m.segment<3>(3 * k);
      const double nearest = (rig.cloud().positions().colwise() - mk).colwise().norm().minCoeff();
      EXPECT_LT(nearest, 1e-12) << "marker " << k << " at t = " << t;
    }
  }
}

// Markers anywhere on the patch (rectangle or dome, any pose) lie on the displaced surface:
// each is within the grid spacing of the cloud and displaced along n by exactly z·w(u, v).
RC_GTEST_PROP(PhantomDynamics, MarkersLieOnTheSurface, ()) {
  PhantomOptions o;
  o.shape = *rc::gen::element(PhantomShape::kRectangle, PhantomShape::kDome);
  o.half_width = GenReal(0.01, 0.03);
  o.half_length = GenReal(0.01, 0.03);
  o.dome_radius = o.half_width * GenReal(1.0, 3.0);
  o.spacing = GenReal(0.0015, 0.003);
  o.centre = Eigen::Vector3d(GenReal(-0.5, 0.5), GenReal(-0.5, 0.5), GenReal(-0.5, 0.5));
  o.normal = GenUnitVector() * GenReal(0.5, 2.0);
  o.marker_offsets.clear();
  const int m = *rc::gen::inRange(1, 5);
  for (int k = 0; k < m; ++k) {
    const double r = GenReal(0.0, 0.9);
    const double phi = GenReal(0.0, 2.0 * std::numbers::pi);
    o.marker_offsets.emplace_back(
        r * o.half_width * std::cos(phi),
        r * (o.shape == PhantomShape::kDome ? o.half_width : o.half_length) * std::sin(phi));
  }
  const PhantomDynamics phantom(o);
  auto context = phantom.CreateDefaultContext();
  const double z = GenReal(-0.01, 0.01);
  context->SetContinuousState(Eigen::Vector2d(z, 0.0));
  phantom.get_actuator_input_port().FixValue(context.get(), Eigen::VectorXd::Constant(1, z));
  const PointCloud& cloud = phantom.get_cloud_output_port().Eval(*context);
  const Eigen::VectorXd markers = phantom.get_markers_output_port().Eval(*context);
  RC_ASSERT(markers.size() == 3 * m);
  const Eigen::Vector3d n = o.normal.normalized();
  for (int k = 0; k < m; ++k) {
    const Eigen::Vector3d mk = markers.segment<3>(3 * k);
    const Eigen::Vector2d uv = o.marker_offsets[static_cast<std::size_t>(k)];
    const Eigen::Vector3d rest = phantom.RestPoint(uv.x(), uv.y());
    RC_ASSERT((mk - rest - z * phantom.Weight(uv.x(), uv.y()) * n).norm() < 1e-12);
    const double nearest = (cloud.positions().colwise() - mk).colwise().norm().minCoeff();
    // Within half a grid diagonal, plus the height change of the surface across it.
    RC_ASSERT(nearest < o.spacing * (0.75 + o.half_width / o.dome_radius) + 0.01 * 0.1);
  }
}

TEST(PhantomDynamics, ShapeIsOneAtTheCentreAndRimFractionAtTheRim) {
  PhantomOptions o;
  o.rim_fraction = 0.3;
  const PhantomDynamics p(o);
  EXPECT_DOUBLE_EQ(p.Weight(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(p.Weight(o.half_width, 0), 0.3);
  EXPECT_DOUBLE_EQ(p.Weight(0, -o.half_length), 0.3);
  EXPECT_DOUBLE_EQ(p.Weight(o.half_width, o.half_length), 0.3);
  EXPECT_GE(p.weights().minCoeff(), 0.3 - 1e-15);
  EXPECT_LE(p.weights().maxCoeff(), 1.0);
  // 2 mm spacing over ±2 cm: 21 × 21 points.
  EXPECT_EQ(p.num_points(), 21 * 21);
}

TEST(PhantomDynamics, DomeRestPointsLieOnTheSphereWithApexAtTheCentre) {
  PhantomOptions o;
  o.shape = PhantomShape::kDome;
  o.centre = Eigen::Vector3d(0.1, 0.2, 0.3);
  o.normal = Eigen::Vector3d(0, 1, 1);
  const PhantomDynamics p(o);
  const Eigen::Vector3d n = o.normal.normalized();
  const Eigen::Vector3d sphere_centre = o.centre - o.dome_radius * n;
  for (Eigen::Index i = 0; i < p.rest_positions().cols(); ++i) {
    EXPECT_NEAR((p.rest_positions().col(i) - sphere_centre).norm(), o.dome_radius, 1e-12);
  }
  EXPECT_GT(p.num_points(), 250);  // about π (20/2)² points
  EXPECT_NEAR(p.tangent_u().dot(n), 0.0, 1e-15);
  EXPECT_NEAR(p.tangent_v().dot(n), 0.0, 1e-15);
}

TEST(PhantomDynamics, OnlyTheCloudHasDirectFeedthrough) {
  const PhantomDynamics p;
  EXPECT_TRUE(p.HasDirectFeedthrough(0, 0));   // accelerations use z̈(u)
  EXPECT_FALSE(p.HasDirectFeedthrough(0, 1));  // markers: xc only
  EXPECT_FALSE(p.HasDirectFeedthrough(0, 2));  // displacement: xc only
}

TEST(PhantomDynamics, DerivativesAreTheGelDynamics) {
  PhantomOptions o;
  o.natural_frequency = 10.0;
  o.damping_ratio = 0.3;
  const PhantomDynamics p(o);
  auto context = p.CreateDefaultContext();
  context->SetContinuousState(Eigen::Vector2d(0.002, -0.01));
  p.get_actuator_input_port().FixValue(context.get(), Eigen::VectorXd::Constant(1, 0.005));
  Eigen::VectorXd xdot(2);
  p.CalcTimeDerivatives(*context, xdot);
  EXPECT_DOUBLE_EQ(xdot[0], -0.01);
  EXPECT_DOUBLE_EQ(xdot[1], 100.0 * (0.005 - 0.002) - 2 * 0.3 * 10.0 * (-0.01));
}

TEST(PhantomDynamics, EvaluationAllocatesNothingOnceSized) {
  const PhantomDynamics p;
  auto context = p.CreateDefaultContext();
  p.get_actuator_input_port().FixValue(context.get(), Eigen::VectorXd::Constant(1, 0.003));
  p.get_cloud_output_port().Eval(*context);
  p.get_markers_output_port().Eval(*context);
  p.get_displacement_output_port().Eval(*context);
  long total = 0;
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector2d x(0.001 * k, -0.002 * k);
    const long before = g_allocations.load();
    context->SetContinuousState(x);
    context->SetTime(0.01 * k);
    const PointCloud& c = p.get_cloud_output_port().Eval(*context);
    p.get_markers_output_port().Eval(*context);
    p.get_displacement_output_port().Eval(*context);
    total += g_allocations.load() - before;
    ASSERT_DOUBLE_EQ(c.timestamp(), 0.01 * k);
  }
  EXPECT_EQ(total, 0);
}

TEST(PhantomDynamics, BadOptionsNameTheParameterAndValue) {
  auto message = [](auto mutate) {
    PhantomOptions o;
    mutate(o);
    return ThrowMessage([&] { PhantomDynamics p(o); });
  };
  EXPECT_NE(
      message([](PhantomOptions& o) { o.natural_frequency = -1; }).find("natural_frequency = -1"),
      std::string::npos);
  EXPECT_NE(message([](PhantomOptions& o) { o.damping_ratio = -0.5; }).find("damping_ratio"),
            std::string::npos);
  EXPECT_NE(message([](PhantomOptions& o) { o.spacing = 0; }).find("spacing = 0"),
            std::string::npos);
  EXPECT_NE(message([](PhantomOptions& o) { o.spacing = 1e-6; }).find("spacing"),
            std::string::npos);
  EXPECT_NE(message([](PhantomOptions& o) { o.rim_fraction = 1.5; }).find("rim_fraction = 1.5"),
            std::string::npos);
  EXPECT_NE(message([](PhantomOptions& o) { o.normal.setZero(); }).find("normal"),
            std::string::npos);
  EXPECT_NE(message([](PhantomOptions& o) { o.marker_offsets.clear(); }).find("marker_offsets"),
            std::string::npos);
  EXPECT_NE(message([](PhantomOptions& o) {
              o.marker_offsets[1] = {0.5, 0};
            }).find("marker_offsets[1]"),
            std::string::npos);
  EXPECT_NE(message([](PhantomOptions& o) {
              o.shape = PhantomShape::kDome;
              o.dome_radius = 0.01;
            }).find("dome_radius = 0.01"),
            std::string::npos);
  EXPECT_NE(message([](PhantomOptions& o) { o.half_width = -1; }).find("half_width = -1"),
            std::string::npos);
}

}  // namespace
}  // namespace dac::constraints
