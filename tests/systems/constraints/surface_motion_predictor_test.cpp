// Properties of SurfaceMotionPredictor: a tracked body whose pose channels follow a
// constant-acceleration path is predicted exactly through a 150 ms lag; the output's rates are
// the time derivatives of its pose and σ's rates those of σ (finite differences); a gap in the
// frames grows σ; bad frames (wrong size, from the future, older than the last) are counted and
// never move the surface; a restarted sender restarts the filter.
#include "dac/systems/constraints/surface_motion_predictor.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "dac/systems/analysis/simulator.h"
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

using Path = std::function<Eigen::Vector3d(double)>;

Eigen::Matrix3d Skew(const Eigen::Vector3d& k) {
  Eigen::Matrix3d s;
  s << 0.0, -k.z(), k.y(), k.z(), 0.0, -k.x(), -k.y(), k.x(), 0.0;
  return s;
}

// The rotation of Cayley parameters a: (I − [a]×)⁻¹ (I + [a]×).
Eigen::Matrix3d Cayley(const Eigen::Vector3d& a) {
  return (Eigen::Matrix3d::Identity() - Skew(a)).inverse() *
         (Eigen::Matrix3d::Identity() + Skew(a));
}

// A 5 × 5 patch of points 1 cm apart (ρ ≈ 2.8 cm), its centroid at the origin.
Eigen::Matrix3Xd Patch() {
  Eigen::Matrix3Xd p(3, 25);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) p.col(5 * i + j) << 0.01 * (i - 2), 0.01 * (j - 2), 0.0;
  }
  return p;
}

// Test source (not a mock): a tracker that captures the body at 40 Hz and delivers each frame
// `latency` later, stamped with its capture time; optional faults by frame index.
class Tracker final : public systems::LeafSystem {
 public:
  Tracker(Eigen::Matrix3Xd body, Path centroid, Path cayley, double latency)
      : body_(std::move(body)),
        centroid_(std::move(centroid)),
        cayley_(std::move(cayley)),
        latency_(latency),
        cloud_(DeclareAbstractOutputPort<PointCloud>(
            "cloud", PointCloud(),
            [this](const Context& context, PointCloud* out) { Calc(context.get_time(), out); },
            {DependencyTicket::time()})) {}
  const systems::OutputPortOf<PointCloud>& get_cloud_output_port() const { return cloud_; }

  std::function<bool(long)> drop = [](long) { return false; };         // frame lost
  std::function<int(long)> truncate = [](long) { return 0; };          // points missing
  std::function<double(long)> stamp_shift = [](long) { return 0.0; };  // stamp error

  Eigen::Matrix3Xd Pose(double t) const {
    Eigen::Matrix3Xd x = Cayley(cayley_(t)) * body_;
    x.colwise() += centroid_(t);
    return x;
  }

 private:
  void Calc(double t, PointCloud* out) const {
    long k = static_cast<long>(std::floor((t - latency_) * 40.0 + 1e-9));
    while (k >= 0 && drop(k)) --k;
    if (k < 0) {
      *out = PointCloud();
      return;
    }
    const double tk = k / 40.0;
    Eigen::Matrix3Xd x = Pose(tk);
    const int cut = truncate(k);
    *out = PointCloud(Eigen::Matrix3Xd(x.leftCols(x.cols() - cut)));
    out->set_timestamp(tk + stamp_shift(k));
  }

  Eigen::Matrix3Xd body_;
  Path centroid_, cayley_;
  double latency_;
  systems::OutputPortOf<PointCloud> cloud_;
};

struct Rig {
  std::unique_ptr<systems::Diagram> diagram;
  Tracker* tracker = nullptr;
  SurfaceMotionPredictor* predictor = nullptr;
  std::unique_ptr<Simulator> sim;

  Rig(Path c, Path a, double latency, const SurfaceMotionPredictorOptions& options = {},
      const std::function<void(Tracker*)>& faults = {}) {
    DiagramBuilder b;
    tracker = b.AddNamedSystem<Tracker>("tracker", Patch(), std::move(c), std::move(a), latency);
    if (faults) faults(tracker);
    predictor = b.AddNamedSystem<SurfaceMotionPredictor>("predictor", PointCloud(Patch()), Patch(),
                                                         options);
    b.Connect(tracker->get_cloud_output_port(), predictor->get_measured_input_port());
    diagram = b.Build();
    systems::SimulatorConfig config;
    config.progress_bar = false;
    sim = std::make_unique<Simulator>(*diagram, nullptr, config);
  }
  const Context& ctx() const { return predictor->GetMyContextFromRoot(sim->get_context()); }
  const FrameMotion& motion() const {
    return predictor->get_frame_motion_output_port().Eval(ctx());
  }
  Eigen::Vector3d sigma() const { return predictor->get_uncertainty_output_port().Eval(ctx()); }
  Eigen::VectorXd status() const { return predictor->get_status_output_port().Eval(ctx()); }
  // The predicted world positions of the body's points now.
  Eigen::Matrix3Xd Predicted() const {
    const FrameMotion& m = motion();
    Eigen::Matrix3Xd x = m.rotation * Patch();
    x.colwise() += m.translation;
    return x;
  }
};

Path Quadratic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& a0) {
  return [=](double t) { return Eigen::Vector3d(p0 + v0 * t + 0.5 * a0 * t * t); };
}

Eigen::Vector3d GenVector(double scale) {
  return Eigen::Vector3d(GenReal(-1, 1), GenReal(-1, 1), GenReal(-1, 1)) * scale;
}

RC_GTEST_PROP(SurfaceMotionPredictor, ConstantAccelerationPosesArePredictedExactlyThroughTheLag,
              ()) {
  // Translation and Cayley parameters quadratic in t: the white-jerk filter's own model.
  const Path c = Quadratic(GenVector(0.05), GenVector(0.05), GenVector(0.2));
  const Path a = Quadratic(GenVector(0.02), GenVector(0.02), GenVector(0.05));
  const double latency = GenReal(0.0, 0.15);
  SurfaceMotionPredictorOptions options;
  options.filter.measurement_sigma = 1e-6;
  Rig rig(c, a, latency, options);
  rig.sim->AdvanceTo(3.0);
  const Eigen::Matrix3Xd truth = rig.tracker->Pose(3.0);
  const double error = (rig.Predicted() - truth).colwise().norm().maxCoeff();
  // After 3 s of 40 Hz frames the filter has converged onto the quadratic; what is left is the
  // estimate's residual error under σ_m = 1 µm, amplified over the ≤ 175 ms horizon.
  RC_ASSERT(error <= 2e-5);
  const Eigen::VectorXd s = rig.status();
  RC_ASSERT(s[SurfaceMotionPredictor::kAccepted] >= 100);
  RC_ASSERT(s[SurfaceMotionPredictor::kInvalid] == 0);
  RC_ASSERT(s[SurfaceMotionPredictor::kAge] >= latency - 1e-9);
  RC_ASSERT(s[SurfaceMotionPredictor::kAge] <= latency + 0.025 + 0.002 + 1e-9);  // + the 2 ms check
}

TEST(SurfaceMotionPredictor, WithoutPredictionTheLagIsTheSurfaceSpeedTimesTheAge) {
  // The reason for the block: the last frame as it came is ~ v × age behind; the prediction is not.
  const Path c =
      Quadratic(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d::Zero());
  const Path a = [](double) { return Eigen::Vector3d::Zero(); };
  Rig rig(c, a, 0.1, {});
  rig.sim->AdvanceTo(2.0);
  const Eigen::Matrix3Xd truth = rig.tracker->Pose(2.0);
  const PointCloud& last = rig.tracker->get_cloud_output_port().Eval(
      rig.tracker->GetMyContextFromRoot(rig.sim->get_context()));
  EXPECT_GT((last.positions() - truth).colwise().norm().maxCoeff(), 0.01);  // 10 cm/s × 0.1 s
  EXPECT_LT((rig.Predicted() - truth).colwise().norm().maxCoeff(), 1e-4);
}

RC_GTEST_PROP(SurfaceMotionPredictor, RatesAreTheTimeDerivativesOfThePoseAndOfSigma, ()) {
  const double w = GenReal(1.0, 6.0);
  const Eigen::Vector3d amp = GenVector(0.02);
  const Path c = [=](double t) { return Eigen::Vector3d(amp * std::sin(w * t)); };
  const Path a = [=](double t) { return Eigen::Vector3d(0.5 * amp * std::cos(w * t)); };
  const auto model =
      *rc::gen::element(MotionModel::kConstantAcceleration, MotionModel::kQuasiPeriodic);
  SurfaceMotionPredictorOptions options;
  options.filter.model = model;
  Rig rig(c, a, GenReal(0.0, 0.1), options);
  rig.sim->AdvanceTo(2.0 + GenReal(0.0, 0.02));
  // The outputs at t ± h from the same state (no update in between: the time alone moves).
  auto context = rig.predictor->CreateDefaultContext();
  context->SetTimeStateAndParametersFrom(rig.ctx());
  rig.predictor->get_measured_input_port().FixValue(context.get(), PointCloud());
  // Strictly after the last frame's capture time (the prediction starts there) and within the
  // horizon.
  const SurfaceMotionPredictorState& state = rig.predictor->GetState(*context);
  double t = state.filter.last_capture_time() + GenReal(1e-4, 0.05);
  // The blend is C² at its ends (w, ẇ, ẅ vanish) but its third derivative jumps there: a central
  // difference straddling an end is off by O(h · jump), not by the rates' error. Keep the stencil
  // on one side (the ends' own continuity is checked in TheBlendIsTwiceDifferentiableAtItsEnds).
  for (const double end :
       {state.filter.blend_start(), state.filter.blend_start() + options.blend_time}) {
    if (std::abs(t - end) < 1e-4) t = end + 1e-4;
  }
  const auto at = [&](double tau) {
    context->SetTime(tau);
    return std::pair(rig.predictor->get_frame_motion_output_port().Eval(*context),
                     Eigen::Vector3d(rig.predictor->get_uncertainty_output_port().Eval(*context)));
  };
  // Central differences at h and h/2, Richardson-extrapolated (error O(h⁴)): just after a frame
  // σ bends sharply (σ̈ ~ 10⁴ m/s² at Δ = 0.1 ms), too sharply for a plain O(h²) difference.
  const auto [m0, s0] = at(t);
  RC_ASSERT(m0.has_rates);
  const auto derivative = [&](auto value, double h) {
    const auto central = [&](double step) {
      const auto [mp, sp] = at(t + step);
      const auto [mm, sm] = at(t - step);
      return decltype(value(mp, sp))((value(mp, sp) - value(mm, sm)) / (2 * step));
    };
    return decltype(value(m0, s0))((4.0 * central(h / 2) - central(h)) / 3.0);
  };
  const auto close = [](const auto& fd, const auto& exact, double scale) {
    return (fd - exact).cwiseAbs().maxCoeff() <= 1e-6 * (scale + exact.cwiseAbs().maxCoeff());
  };
  const double h = 1e-5;
  using M = Eigen::Matrix3d;
  using V = Eigen::Vector3d;
  RC_ASSERT(close(derivative([](const FrameMotion& m, const V&) { return V(m.translation); }, h),
                  m0.translation_rate, 1e-3));
  RC_ASSERT(
      close(derivative([](const FrameMotion& m, const V&) { return V(m.translation_rate); }, h),
            m0.translation_acceleration, 1e-2));
  RC_ASSERT(close(derivative([](const FrameMotion& m, const V&) { return M(m.rotation); }, h),
                  m0.rotation_rate, 1e-3));
  RC_ASSERT(close(derivative([](const FrameMotion& m, const V&) { return M(m.rotation_rate); }, h),
                  m0.rotation_acceleration, 1e-2));
  using S = Eigen::Matrix<double, 1, 1>;
  RC_ASSERT(close(derivative([](const FrameMotion&, const V& s) { return S(s[0]); }, 1e-6),
                  S(s0[1]), 1e-3));
  RC_ASSERT(close(derivative([](const FrameMotion&, const V& s) { return S(s[1]); }, 1e-6),
                  S(s0[2]), 1e-1));
  RC_ASSERT(((m0.rotation.transpose() * m0.rotation) - Eigen::Matrix3d::Identity())
                .cwiseAbs()
                .maxCoeff() <= 1e-12);
}

RC_GTEST_PROP(SurfaceMotionPredictor, TheBlendIsTwiceDifferentiableAtItsEnds, ()) {
  // A correction fades in with the quintic smoothstep: at the blend's start and end the pose,
  // its rate and its acceleration (what eq. 15's ∂f/∂t terms see) have no step.
  const double w = GenReal(1.0, 6.0);
  const Eigen::Vector3d amp = GenVector(0.02);
  const Path c = [=](double t) { return Eigen::Vector3d(amp * std::sin(w * t)); };
  const Path a = [=](double t) { return Eigen::Vector3d(0.5 * amp * std::cos(w * t)); };
  SurfaceMotionPredictorOptions options;
  options.filter.model =
      *rc::gen::element(MotionModel::kConstantAcceleration, MotionModel::kQuasiPeriodic);
  Rig rig(c, a, GenReal(0.0, 0.1), options);
  rig.sim->AdvanceTo(2.0 + GenReal(0.0, 0.02));
  auto context = rig.predictor->CreateDefaultContext();
  context->SetTimeStateAndParametersFrom(rig.ctx());
  rig.predictor->get_measured_input_port().FixValue(context.get(), PointCloud());
  const double start = rig.predictor->GetState(*context).filter.blend_start();
  RC_PRE(std::isfinite(start));
  const auto at = [&](double tau) {
    context->SetTime(tau);
    return rig.predictor->get_frame_motion_output_port().Eval(*context);
  };
  const double eps = 1e-9;
  for (const double end : {start, start + options.blend_time}) {
    const FrameMotion before = at(end - eps);
    const FrameMotion after = at(end + eps);
    // Across 2ε the value moves by 2ε times its rate (to second order), the rate by 2ε times the
    // acceleration, and the acceleration by 2ε times a finite jerk: no step in any of them.
    const auto step = [&](const auto& x, const auto& y, const auto& rate) {
      return (y - x - 2.0 * eps * rate).cwiseAbs().maxCoeff();
    };
    const Eigen::Vector3d zero3 = Eigen::Vector3d::Zero();
    const Eigen::Matrix3d zero33 = Eigen::Matrix3d::Zero();
    RC_ASSERT(step(before.translation, after.translation, before.translation_rate) <= 1e-14);
    RC_ASSERT(step(before.translation_rate, after.translation_rate,
                   before.translation_acceleration) <= 1e-12);
    RC_ASSERT(step(before.translation_acceleration, after.translation_acceleration, zero3) <= 1e-5);
    RC_ASSERT(step(before.rotation, after.rotation, before.rotation_rate) <= 1e-14);
    RC_ASSERT(step(before.rotation_rate, after.rotation_rate, before.rotation_acceleration) <=
              1e-12);
    RC_ASSERT(step(before.rotation_acceleration, after.rotation_acceleration, zero33) <= 1e-5);
  }
}

TEST(SurfaceMotionPredictor, AFrameGapGrowsSigmaAndItShrinksBackWhenFramesReturn) {
  const Path c = [](double t) { return Eigen::Vector3d(0.01 * std::sin(3.0 * t), 0, 0); };
  const Path a = [](double) { return Eigen::Vector3d::Zero(); };
  Rig rig(c, a, 0.02, {}, [](Tracker* t) {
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

// The largest change of the predicted points from one 1 ms update to the next, over [from, to].
double LargestStep(Rig* rig, double from, double to) {
  rig->sim->AdvanceTo(from);
  Eigen::Matrix3Xd last = rig->Predicted();
  double largest = 0.0;
  for (double t = from + 1e-3; t <= to + 1e-9; t += 1e-3) {
    rig->sim->AdvanceTo(t);
    const Eigen::Matrix3Xd now = rig->Predicted();
    largest = std::max(largest, (now - last).colwise().norm().maxCoeff());
    last = now;
  }
  return largest;
}

TEST(SurfaceMotionPredictor, TheCorrectionAfterLostFramesIsBlendedInNotJumped) {
  // A fast motion (2 cm at 0.9 Hz, 0.11 m/s: 0.11 mm per ms) through 100 ms of latency and 8
  // lost frames: the prediction over the gap drifts, and the next frame corrects it.
  const Path c = [](double t) { return Eigen::Vector3d(0, 0, 0.02 * std::sin(5.65 * t)); };
  const Path a = [](double) { return Eigen::Vector3d::Zero(); };
  const auto lose = [](Tracker* t) { t->drop = [](long k) { return k >= 80 && k < 88; }; };
  SurfaceMotionPredictorOptions jump;
  jump.blend_time = 0.0;
  Rig jumping(c, a, 0.1, jump, lose);
  Rig blended(c, a, 0.1, {}, lose);
  // Frame 88 (captured at 2.2 s) arrives at 2.3 s.
  const double jumped = LargestStep(&jumping, 2.25, 2.35);
  const double smooth = LargestStep(&blended, 2.25, 2.35);
  EXPECT_GT(jumped, 1e-3);  // the innovation, in one update
  EXPECT_LT(smooth, 4e-4);  // the surface's own 0.11 mm and ≤ 3.75 % of the innovation per ms
  // and both are back on the surface within the constant-acceleration model's error over the
  // 100–125 ms horizon (A ω³ Δ³ / 6 ≈ 1.3 mm here; the blend's fading adds ≤ 1 mm)
  blended.sim->AdvanceTo(3.0);
  jumping.sim->AdvanceTo(3.0);
  EXPECT_LT((blended.Predicted() - blended.tracker->Pose(3.0)).colwise().norm().maxCoeff(), 2.5e-3);
  EXPECT_LT((jumping.Predicted() - jumping.tracker->Pose(3.0)).colwise().norm().maxCoeff(), 1.5e-3);
}

TEST(SurfaceMotionPredictor, BadFramesAreCountedAndNeverMoveTheSurface) {
  const Path c = [](double t) { return Eigen::Vector3d(0.02 * t, 0, 0); };
  const Path a = [](double) { return Eigen::Vector3d::Zero(); };
  Rig rig(c, a, 0.0, {}, [](Tracker* t) {
    t->truncate = [](long k) { return k == 40 ? 3 : 0; };  // a short frame
    t->stamp_shift = [](long k) { return k == 41 ? 1.0 : (k == 42 ? -0.1 : 0.0); };  // future, old
  });
  rig.sim->AdvanceTo(0.99);
  const Eigen::Matrix3Xd before = rig.Predicted();
  rig.sim->AdvanceTo(1.07);  // frames 40, 41, 42 delivered
  const Eigen::VectorXd s = rig.status();
  EXPECT_EQ(s[SurfaceMotionPredictor::kInvalid], 1);
  EXPECT_EQ(s[SurfaceMotionPredictor::kFuture], 1);
  EXPECT_EQ(s[SurfaceMotionPredictor::kOutOfOrder], 1);
  EXPECT_EQ(s[SurfaceMotionPredictor::kRestarts], 0);
  // The surface kept moving with the prediction (2 cm/s), no jump: within 0.1 mm of the truth.
  EXPECT_LT((rig.Predicted() - rig.tracker->Pose(1.07)).colwise().norm().maxCoeff(), 1e-4);
  EXPECT_GT((rig.Predicted() - before).colwise().norm().minCoeff(), 0.0);
}

TEST(SurfaceMotionPredictor, ARestartedSenderRestartsTheFilter) {
  const Path c = [](double t) { return Eigen::Vector3d(0.02 * t, 0, 0); };
  const Path a = [](double) { return Eigen::Vector3d::Zero(); };
  Rig rig(c, a, 0.0, {}, [](Tracker* t) {
    t->stamp_shift = [](long k) { return k >= 60 ? -1.4 : 0.0; };  // its clock restarted at 1.5 s
  });
  rig.sim->AdvanceTo(2.0);
  const Eigen::VectorXd s = rig.status();
  EXPECT_EQ(s[SurfaceMotionPredictor::kRestarts], 1);
  EXPECT_EQ(s[SurfaceMotionPredictor::kOutOfOrder], 0);
  EXPECT_GT(s[SurfaceMotionPredictor::kAccepted], 75);
}

TEST(SurfaceMotionPredictor, BeforeTheFirstFrameTheReferencePoseWithInfiniteSigma) {
  const Path c = [](double) { return Eigen::Vector3d(1, 0, 0); };
  const Path a = [](double) { return Eigen::Vector3d::Zero(); };
  Rig rig(c, a, 0.5, {});
  rig.sim->AdvanceTo(0.2);
  EXPECT_LT(rig.motion().translation.norm(), 1e-15);  // the reference centroid, 0
  EXPECT_EQ(rig.sigma()[0], std::numeric_limits<double>::infinity());
  EXPECT_EQ(rig.status()[SurfaceMotionPredictor::kAge], std::numeric_limits<double>::infinity());
}

TEST(SurfaceMotionPredictor, BadOptionsNameTheOption) {
  SurfaceMotionPredictorOptions o;
  o.update_period = 0.0;
  EXPECT_THAT(ThrowMessage([&] { SurfaceMotionPredictor(PointCloud(Patch()), Patch(), o); }),
              ::testing::HasSubstr("options.update_period = 0"));
  o = {};
  o.max_future = -1.0;
  EXPECT_THAT(ThrowMessage([&] { SurfaceMotionPredictor(PointCloud(Patch()), Patch(), o); }),
              ::testing::HasSubstr("options.max_future = -1"));
  o = {};
  o.blend_time = std::nan("");
  EXPECT_THAT(ThrowMessage([&] { SurfaceMotionPredictor(PointCloud(Patch()), Patch(), o); }),
              ::testing::HasSubstr("options.blend_time = nan"));
  EXPECT_THAT(ThrowMessage([&] {
                SurfaceMotionPredictor(PointCloud(Patch()), Eigen::Matrix3Xd::Zero(3, 2));
              }),
              ::testing::HasSubstr("SurfaceMotionPredictor: the 2 reference markers coincide"));
}

}  // namespace
}  // namespace dac::constraints
