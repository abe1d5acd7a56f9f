// Properties of CloudMotionPredictor: a deforming surface (its middle moving more than its rim)
// whose points follow constant-acceleration paths is predicted exactly through a 150 ms lag, a
// sinusoidal one within a stated bound (and far better than the last frame); the output's
// velocities and accelerations are the time derivatives of its points and σ's rates those of σ
// (finite differences); sensor noise gives a bounded σ; a gap in the frames grows σ; bad frames
// (wrong size, from the future, older than the last) are counted and never move the surface; a
// restarted sender restarts the filter; the real SampledCloudSensor feeds it.
#include "dac/systems/constraints/cloud_motion_predictor.h"

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/constraints/sampled_cloud_sensor.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"
#include "test_clouds.h"

namespace dac::constraints {
namespace {

using systems::Context;
using systems::DependencyTicket;
using systems::DiagramBuilder;
using systems::Simulator;
using testing::GenReal;
using testing::ThrowMessage;

using Displacement = std::function<double(double)>;

// A row of 21 points along x (−10 … 10 cm), moving along +y by shape(x) d(t): the middle by d,
// the rim by 0.3 d (the phantoms' deformation). Not rigid: a rigid fit cannot follow it.
Eigen::Matrix3Xd Row() {
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Zero(3, 21);
  for (int i = 0; i < 21; ++i) p(0, i) = 0.01 * (i - 10);
  return p;
}
double Shape(double x) { return 1.0 - 0.7 * (x / 0.1) * (x / 0.1); }

Eigen::Matrix3Xd Surface(const Displacement& d, double t) {
  Eigen::Matrix3Xd x = Row();
  for (Eigen::Index i = 0; i < x.cols(); ++i) x(1, i) += Shape(x(0, i)) * d(t);
  return x;
}

// Test source (not a mock): a sensor that captures the surface at 40 Hz and delivers each
// frame `latency` later, stamped with its capture time; optional faults by frame index.
class CloudTracker final : public systems::LeafSystem {
 public:
  CloudTracker(Displacement d, double latency)
      : d_(std::move(d)),
        latency_(latency),
        cloud_(DeclareAbstractOutputPort<PointCloud>(
            "cloud", PointCloud(),
            [this](const Context& context, PointCloud* out) { Calc(context.get_time(), out); },
            {DependencyTicket::time()})) {}
  const systems::OutputPortOf<PointCloud>& get_cloud_output_port() const { return cloud_; }

  std::function<bool(long)> drop = [](long) { return false; };         // frame lost
  std::function<int(long)> truncate = [](long) { return 0; };          // points missing
  std::function<double(long)> stamp_shift = [](long) { return 0.0; };  // stamp error

 private:
  void Calc(double t, PointCloud* out) const {
    long k = static_cast<long>(std::floor((t - latency_) * 40.0 + 1e-9));
    while (k >= 0 && drop(k)) --k;
    if (k < 0) {
      *out = PointCloud();
      return;
    }
    const double tk = k / 40.0;
    const Eigen::Matrix3Xd x = Surface(d_, tk);
    *out = PointCloud(Eigen::Matrix3Xd(x.leftCols(x.cols() - truncate(k))));
    out->set_timestamp(tk + stamp_shift(k));
  }

  Displacement d_;
  double latency_;
  systems::OutputPortOf<PointCloud> cloud_;
};

struct Rig {
  std::unique_ptr<systems::Diagram> diagram;
  CloudTracker* tracker = nullptr;
  CloudMotionPredictor* predictor = nullptr;
  std::unique_ptr<Simulator> sim;
  Displacement d;

  Rig(Displacement displacement, double latency, const SurfaceMotionPredictorOptions& options = {},
      const std::function<void(CloudTracker*)>& faults = {})
      : d(std::move(displacement)) {
    DiagramBuilder b;
    tracker = b.AddNamedSystem<CloudTracker>("tracker", d, latency);
    if (faults) faults(tracker);
    predictor = b.AddNamedSystem<CloudMotionPredictor>("predictor", PointCloud(Row()), options);
    b.Connect(tracker->get_cloud_output_port(), predictor->get_measured_input_port());
    diagram = b.Build();
    systems::SimulatorConfig config;
    config.progress_bar = false;
    sim = std::make_unique<Simulator>(*diagram, nullptr, config);
  }
  const Context& ctx() const { return predictor->GetMyContextFromRoot(sim->get_context()); }
  const PointCloud& cloud() const { return predictor->get_cloud_output_port().Eval(ctx()); }
  Eigen::Vector3d sigma() const { return predictor->get_uncertainty_output_port().Eval(ctx()); }
  Eigen::VectorXd status() const { return predictor->get_status_output_port().Eval(ctx()); }
  double Error() const {
    return (cloud().positions() - Surface(d, sim->get_context().get_time()))
        .colwise()
        .norm()
        .maxCoeff();
  }
};

using S = SurfaceMotionPredictor::StatusIndex;

RC_GTEST_PROP(CloudMotionPredictor, ConstantAccelerationDeformationIsPredictedExactlyThroughTheLag,
              ()) {
  const double d0 = GenReal(-0.02, 0.02), v0 = GenReal(-0.05, 0.05), a0 = GenReal(-0.2, 0.2);
  const Displacement d = [=](double t) { return d0 + v0 * t + 0.5 * a0 * t * t; };
  const double latency = GenReal(0.0, 0.15);
  SurfaceMotionPredictorOptions options;
  options.filter.measurement_sigma = 1e-6;
  Rig rig(d, latency, options);
  rig.sim->AdvanceTo(3.0);
  // Converged onto each point's quadratic; what is left is the estimate's residual error under
  // σ_m = 1 µm, amplified over the ≤ 175 ms horizon.
  RC_ASSERT(rig.Error() <= 2e-5);
  // The velocities and accelerations are the surface's (eq. 15's ∂f/∂t terms).
  const PointCloud& c = rig.cloud();
  RC_ASSERT(c.has_velocities() && c.has_accelerations());
  for (Eigen::Index i = 0; i < c.positions().cols(); ++i) {
    const double s = Shape(Row()(0, i));
    RC_ASSERT(std::abs(c.velocities()(1, i) - s * (v0 + a0 * 3.0)) <= 3e-4);
    RC_ASSERT(std::abs(c.accelerations()(1, i) - s * a0) <= 3e-3);
    RC_ASSERT(std::abs(c.velocities()(0, i)) <= 3e-4);
  }
  const Eigen::VectorXd st = rig.status();
  RC_ASSERT(st[S::kAccepted] >= 100);
  RC_ASSERT(st[S::kInvalid] == 0);
  RC_ASSERT(st[S::kAge] >= latency - 1e-9);
  RC_ASSERT(st[S::kAge] <= latency + 0.025 + 0.002 + 1e-9);
}

TEST(CloudMotionPredictor, ASinusoidalDeformationAtOneHundredFiftyMillisecondsLag) {
  // The phantom's actuator: 2 cm at 0.5 Hz (peak speed 6.3 cm/s). The last frame is ~ speed ×
  // (150 ms + up to 25 ms of hold) behind; the quasi-periodic model, locked on after 10 s, is
  // within 0.5 mm of the surface at every one of the last 2 s's controller ticks.
  const Displacement d = [](double t) { return 0.02 * std::sin(std::numbers::pi * t); };
  SurfaceMotionPredictorOptions options;
  options.filter.model = MotionModel::kQuasiPeriodic;
  options.filter.measurement_sigma = 1e-5;
  Rig rig(d, 0.15, options);
  rig.sim->AdvanceTo(10.0);
  double worst = 0.0, worst_held = 0.0;
  for (double t = 10.0; t <= 12.0 + 1e-9; t += 1e-3) {
    rig.sim->AdvanceTo(t);
    worst = std::max(worst, rig.Error());
    const PointCloud& held = rig.tracker->get_cloud_output_port().Eval(
        rig.tracker->GetMyContextFromRoot(rig.sim->get_context()));
    worst_held =
        std::max(worst_held, (held.positions() - Surface(d, t)).colwise().norm().maxCoeff());
  }
  EXPECT_LT(worst, 5e-4);
  EXPECT_GT(worst_held, 8e-3);
}

RC_GTEST_PROP(CloudMotionPredictor, RatesAreTheTimeDerivativesOfThePointsAndOfSigma, ()) {
  const double w = GenReal(1.0, 6.0), amp = GenReal(0.002, 0.02);
  const Displacement d = [=](double t) { return amp * std::sin(w * t); };
  SurfaceMotionPredictorOptions options;
  options.filter.model =
      *rc::gen::element(MotionModel::kConstantAcceleration, MotionModel::kQuasiPeriodic);
  Rig rig(d, GenReal(0.0, 0.1), options);
  rig.sim->AdvanceTo(2.0 + GenReal(0.0, 0.02));
  auto context = rig.predictor->CreateDefaultContext();
  context->SetTimeStateAndParametersFrom(rig.ctx());
  rig.predictor->get_measured_input_port().FixValue(context.get(), PointCloud());
  const CloudMotionPredictorState& state = rig.predictor->GetState(*context);
  double t = state.filter.last_capture_time() + GenReal(1e-4, 0.05);
  // Off the blend's ends, where the third derivative jumps (BlendedMotionPredictor's test).
  for (const double end :
       {state.filter.blend_start(), state.filter.blend_start() + options.blend_time}) {
    if (std::abs(t - end) < 1e-4) t = end + 1e-4;
  }
  const auto at = [&](double tau) {
    context->SetTime(tau);
    return std::pair(rig.predictor->get_cloud_output_port().Eval(*context),
                     Eigen::Vector3d(rig.predictor->get_uncertainty_output_port().Eval(*context)));
  };
  const auto [c0, s0] = at(t);
  const double h = 1e-6;
  const auto [cp, sp] = at(t + h);
  const auto [cm, sm] = at(t - h);
  const auto close = [](const Eigen::MatrixXd& fd, const Eigen::MatrixXd& exact, double scale) {
    return (fd - exact).cwiseAbs().maxCoeff() <= 1e-5 * (scale + exact.cwiseAbs().maxCoeff());
  };
  RC_ASSERT(close((cp.positions() - cm.positions()) / (2 * h), c0.velocities(), 1e-3));
  RC_ASSERT(close((cp.velocities() - cm.velocities()) / (2 * h), c0.accelerations(), 1e-2));
  RC_ASSERT(std::abs((sp[0] - sm[0]) / (2 * h) - s0[1]) <= 1e-4 * (1e-3 + std::abs(s0[1])));
  RC_ASSERT(std::abs((sp[1] - sm[1]) / (2 * h) - s0[2]) <= 1e-3 * (1e-1 + std::abs(s0[2])));
  RC_ASSERT(c0.timestamp() == t);
}

TEST(CloudMotionPredictor, SensorNoiseGivesABoundedHonestSigmaAndBeatsTheLastFrame) {
  // The real sensor: 0.5 mm of noise per coordinate, 100 ms latency, 10 % of the frames lost, on
  // a 1 cm, 2 rad/s deformation. Each point is filtered on its own (no averaging across points),
  // so the noise is filtered in time: a white jerk of 0.001 m²/s⁵ (the motion's jerk is 0.08 m/s³).
  DiagramBuilder b;
  const Displacement d = [](double t) { return 0.01 * std::sin(2.0 * t); };
  class Source final : public systems::LeafSystem {
   public:
    explicit Source(Displacement displacement) : d_(std::move(displacement)) {
      DeclareAbstractOutputPort<PointCloud>("cloud", PointCloud(),
                                            [this](const Context& c, PointCloud* out) {
                                              *out = PointCloud(Surface(d_, c.get_time()));
                                            },
                                            {DependencyTicket::time()});
    }
    Displacement d_;
  };
  auto* source = b.AddNamedSystem<Source>("surface", d);
  SampledCloudSensorOptions sensor_options;
  sensor_options.latency = 0.1;
  sensor_options.noise_sigma = 5e-4;
  sensor_options.frame_dropout = 0.1;
  sensor_options.seed = 7;
  auto* sensor = b.AddNamedSystem<SampledCloudSensor>("sensor", sensor_options);
  SurfaceMotionPredictorOptions options;
  options.filter.measurement_sigma = 5e-4;
  options.filter.jerk_psd = 0.001;
  auto* predictor = b.AddNamedSystem<CloudMotionPredictor>("predictor", PointCloud(Row()), options);
  b.Connect(source->get_output_port(0), sensor->get_cloud_input_port());
  b.Connect(sensor->get_cloud_output_port(), predictor->get_measured_input_port());
  auto diagram = b.Build();
  systems::SimulatorConfig config;
  config.progress_bar = false;
  Simulator sim(*diagram, nullptr, config);
  const auto& ctx = predictor->GetMyContextFromRoot(sim.get_context());
  const auto& sensor_ctx = sensor->GetMyContextFromRoot(sim.get_context());
  double max_sigma = 0.0, mean_sigma = 0.0, mse = 0.0, mse_held = 0.0;
  int n = 0;
  for (double t = 3.0; t <= 8.0 + 1e-9; t += 0.01) {
    sim.AdvanceTo(t);
    const double sigma = predictor->get_uncertainty_output_port().Eval(ctx)[0];
    max_sigma = std::max(max_sigma, sigma);
    mean_sigma += sigma;
    const Eigen::Matrix3Xd truth = Surface(d, t);
    const auto points = static_cast<double>(truth.cols());
    mse +=
        (predictor->get_cloud_output_port().Eval(ctx).positions() - truth).squaredNorm() / points;
    mse_held +=
        (sensor->get_cloud_output_port().Eval(sensor_ctx).positions() - truth).squaredNorm() /
        points;
    ++n;
  }
  mean_sigma /= n;
  const double rms = std::sqrt(mse / n), rms_held = std::sqrt(mse_held / n);
  // Bounded over 5 s of noisy, lossy frames (at most 1.6 mm), honest (the RMS error, 1.07 mm,
  // within the mean σ it reports, 1.28 mm), and better than the last frame as it came (its lag
  // and its noise: 1.55 mm).
  EXPECT_LT(max_sigma, 2.5e-3);
  EXPECT_LE(rms, mean_sigma);
  EXPECT_LT(rms, 0.8 * rms_held);
  EXPECT_GT(predictor->get_status_output_port().Eval(ctx)[S::kAccepted], 150);
}

TEST(CloudMotionPredictor, AFrameGapGrowsSigmaAndItShrinksBackWhenFramesReturn) {
  const Displacement d = [](double t) { return 0.01 * std::sin(3.0 * t); };
  Rig rig(d, 0.02, {}, [](CloudTracker* t) {
    t->drop = [](long k) { return k >= 80 && k < 100; };  // 2.0 s to 2.5 s lost
  });
  rig.sim->AdvanceTo(1.99);
  const double before = rig.sigma()[0];
  double last = before;
  for (double t = 2.05; t <= 2.5; t += 0.05) {
    rig.sim->AdvanceTo(t);
    EXPECT_GE(rig.sigma()[0], last) << "at " << t;
    EXPECT_GT(rig.sigma()[1], 0.0) << "at " << t;
    last = rig.sigma()[0];
  }
  EXPECT_GT(last, 3.0 * before);
  rig.sim->AdvanceTo(3.0);
  EXPECT_LT(rig.sigma()[0], 1.5 * before);
}

TEST(CloudMotionPredictor, BadFramesAreCountedAndNeverMoveTheSurface) {
  const Displacement d = [](double t) { return 0.02 * t; };
  Rig rig(d, 0.0, {}, [](CloudTracker* t) {
    t->truncate = [](long k) { return k == 40 ? 3 : 0; };  // a short frame (point dropout)
    t->stamp_shift = [](long k) { return k == 41 ? 1.0 : (k == 42 ? -0.1 : 0.0); };  // future, old
  });
  rig.sim->AdvanceTo(0.99);
  const Eigen::Matrix3Xd before = rig.cloud().positions();
  rig.sim->AdvanceTo(1.07);  // frames 40, 41, 42 delivered
  const Eigen::VectorXd s = rig.status();
  EXPECT_EQ(s[S::kInvalid], 1);
  EXPECT_EQ(s[S::kFuture], 1);
  EXPECT_EQ(s[S::kOutOfOrder], 1);
  EXPECT_EQ(s[S::kRestarts], 0);
  // The surface kept moving with the prediction (2 cm/s at the middle), no jump.
  EXPECT_LT(rig.Error(), 1e-4);
  EXPECT_GT((rig.cloud().positions() - before).colwise().norm().minCoeff(), 0.0);
}

TEST(CloudMotionPredictor, ARestartedSenderRestartsTheFilter) {
  const Displacement d = [](double t) { return 0.02 * t; };
  Rig rig(d, 0.0, {}, [](CloudTracker* t) {
    t->stamp_shift = [](long k) { return k >= 60 ? -1.4 : 0.0; };  // its clock restarted at 1.5 s
  });
  rig.sim->AdvanceTo(2.0);
  const Eigen::VectorXd s = rig.status();
  EXPECT_EQ(s[S::kRestarts], 1);
  EXPECT_EQ(s[S::kOutOfOrder], 0);
  EXPECT_GT(s[S::kAccepted], 75);
}

TEST(CloudMotionPredictor, BeforeTheFirstFrameTheReferenceWithInfiniteSigma) {
  Rig rig([](double) { return 0.05; }, 0.5);
  rig.sim->AdvanceTo(0.2);
  EXPECT_EQ(rig.cloud().positions(), Row());
  EXPECT_FALSE(rig.cloud().has_velocities());
  EXPECT_EQ(rig.sigma()[0], std::numeric_limits<double>::infinity());
  EXPECT_EQ(rig.status()[S::kAge], std::numeric_limits<double>::infinity());
}

TEST(CloudMotionPredictor, BadOptionsAndAnEmptyReferenceNameTheFault) {
  SurfaceMotionPredictorOptions o;
  o.update_period = -1.0;
  EXPECT_THAT(ThrowMessage([&] { CloudMotionPredictor(PointCloud(Row()), o); }),
              ::testing::HasSubstr("CloudMotionPredictor: options.update_period = -1"));
  o = {};
  o.blend_time = -0.5;
  EXPECT_THAT(ThrowMessage([&] { CloudMotionPredictor(PointCloud(Row()), o); }),
              ::testing::HasSubstr("CloudMotionPredictor: options.blend_time = -0.5"));
  o = {};
  o.filter.jerk_psd = std::nan("");
  EXPECT_THROW(CloudMotionPredictor(PointCloud(Row()), o), std::invalid_argument);
  EXPECT_THAT(ThrowMessage([&] { CloudMotionPredictor(PointCloud(), {}); }),
              ::testing::HasSubstr("CloudMotionPredictor: the reference cloud has no points"));
}

}  // namespace
}  // namespace dac::constraints
