// Properties of BlendedMotionPredictor: with blend_time 0 it is its filter; a correction is
// faded in, so the output has no step in value, rate or acceleration at an accepted sample
// (while the unblended filter jumps by the innovation) nor at the blend's end; the output's
// rates are the time derivatives of its value and variance; a constant-acceleration path stays
// exact through the blend; a rejected sample leaves the output unchanged; nothing allocates.
#include "dac/systems/constraints/blended_motion_predictor.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "support/allocation_counter.h"
#include "test_clouds.h"

namespace dac::constraints {
namespace {

using testing::GenReal;
using testing::ThrowMessage;

constexpr double kPeriod = 0.025;  // 40 Hz samples

MotionPredictorOptions Options(MotionModel model) {
  MotionPredictorOptions o;
  o.model = model;
  o.measurement_sigma = 1e-5;
  return o;
}

MotionModel GenModel() {
  return *rc::gen::element(MotionModel::kConstantAcceleration, MotionModel::kQuasiPeriodic);
}

// Feeds samples of y(t) = a sin(w t) captured every 25 ms up to t_end, each arriving `latency`
// after its capture (the blend starts at the arrival).
void Feed(BlendedMotionPredictor* p, double a, double w, double latency, double t_end) {
  Eigen::VectorXd z(1);
  for (double tk = 0.0; tk <= t_end + 1e-12; tk += kPeriod) {
    z[0] = a * std::sin(w * tk);
    p->Update(tk + latency, tk, z);
  }
}

RC_GTEST_PROP(BlendedMotionPredictor, WithoutABlendItIsItsFilter, ()) {
  const MotionPredictorOptions o = Options(GenModel());
  BlendedMotionPredictor blended(1, o, 0.0);
  MotionPredictor plain(1, o);
  const double a = GenReal(0.001, 0.02), w = GenReal(1.0, 6.0);
  Eigen::VectorXd z(1);
  for (double tk = 0.0; tk <= 1.0; tk += kPeriod) {
    z[0] = a * std::sin(w * tk);
    RC_ASSERT(blended.Update(tk + 0.05, tk, z) == plain.Update(tk, z));
  }
  const double t = 1.05 + GenReal(0.0, 0.1);
  ChannelPrediction x, y;
  blended.Predict(0, t, &x);
  plain.Predict(0, t, &y);
  RC_ASSERT(x.value == y.value);
  RC_ASSERT(x.rate == y.rate);
  RC_ASSERT(x.acceleration == y.acceleration);
  RC_ASSERT(x.variance == y.variance);
}

RC_GTEST_PROP(BlendedMotionPredictor, AnAcceptedSampleMovesNeitherTheValueNorItsRates, ()) {
  // The unblended filter jumps by the innovation (after lost samples, by mm); the blend does not.
  const MotionPredictorOptions o = Options(GenModel());
  BlendedMotionPredictor blended(1, o, 0.05);
  BlendedMotionPredictor jumping(1, o, 0.0);
  const double a = GenReal(0.005, 0.02), w = GenReal(2.0, 6.0), latency = GenReal(0.0, 0.1);
  Feed(&blended, a, w, latency, 2.0);
  Feed(&jumping, a, w, latency, 2.0);
  // Half a second of samples lost, then one arrives at `now`.
  const double tk = 2.5, now = tk + latency;
  ChannelPrediction before, after, jump_before, jump_after;
  blended.Predict(0, now, &before);
  jumping.Predict(0, now, &jump_before);
  Eigen::VectorXd z(1);
  z[0] = a * std::sin(w * tk);
  RC_ASSERT(blended.Update(now, tk, z) == SampleVerdict::kAccepted);
  jumping.Update(now, tk, z);
  blended.Predict(0, now, &after);
  jumping.Predict(0, now, &jump_after);
  RC_ASSERT(after.value == before.value);
  RC_ASSERT(after.rate == before.rate);
  RC_ASSERT(after.variance == before.variance);
  RC_ASSERT(after.variance_rate == std::max(before.variance_rate, 0.0));
  // The acceleration continues as the old model's (the output's own, mid-blend, holds ẅ Δy).
  RC_ASSERT(std::abs(jump_after.value - jump_before.value) > 1e-6);  // there was a correction
  RC_ASSERT(blended.blend_start() == now);
}

RC_GTEST_PROP(BlendedMotionPredictor, RatesAreTheTimeDerivativesWithinABlend, ()) {
  const MotionPredictorOptions o = Options(GenModel());
  BlendedMotionPredictor p(1, o, 0.05);
  const double a = GenReal(0.005, 0.02), w = GenReal(1.0, 6.0), latency = GenReal(0.0, 0.1);
  Feed(&p, a, w, latency, 2.0);
  // Inside the last blend, away from its ends (the third derivative jumps there).
  const double t = p.blend_start() + GenReal(1e-3, 0.049);
  const double h = 1e-6;
  ChannelPrediction x, plus, minus;
  p.Predict(0, t, &x);
  p.Predict(0, t + h, &plus);
  p.Predict(0, t - h, &minus);
  const auto fd = [&](double ChannelPrediction::*field) {
    return (plus.*field - minus.*field) / (2 * h);
  };
  RC_ASSERT(std::abs(fd(&ChannelPrediction::value) - x.rate) <= 1e-6 * (1.0 + std::abs(x.rate)));
  RC_ASSERT(std::abs(fd(&ChannelPrediction::rate) - x.acceleration) <=
            1e-5 * (1.0 + std::abs(x.acceleration)));
  RC_ASSERT(std::abs(fd(&ChannelPrediction::variance) - x.variance_rate) <=
            1e-6 * (1e-6 + std::abs(x.variance_rate)));
  RC_ASSERT(std::abs(fd(&ChannelPrediction::variance_rate) - x.variance_acceleration) <=
            1e-4 * (1e-6 + std::abs(x.variance_acceleration)));
}

RC_GTEST_PROP(BlendedMotionPredictor, AConstantAccelerationPathStaysExactThroughTheBlend, ()) {
  // Noise-free samples of a quadratic: the old path and the new agree, so the blend changes
  // nothing that the filter's convergence had not.
  MotionPredictorOptions o = Options(MotionModel::kConstantAcceleration);
  o.measurement_sigma = 1e-6;
  BlendedMotionPredictor p(1, o, 0.05);
  const double y0 = GenReal(-0.05, 0.05), v0 = GenReal(-0.05, 0.05), a0 = GenReal(-0.2, 0.2);
  const auto y = [&](double t) { return y0 + v0 * t + 0.5 * a0 * t * t; };
  const double latency = GenReal(0.0, 0.15);
  Eigen::VectorXd z(1);
  for (double tk = 0.0; tk <= 3.0 + 1e-12; tk += kPeriod) {
    z[0] = y(tk);
    p.Update(tk + latency, tk, z);
  }
  const double t = p.blend_start() + GenReal(0.0, 0.05);
  ChannelPrediction x;
  p.Predict(0, t, &x);
  RC_ASSERT(std::abs(x.value - y(t)) <= 2e-5);
  RC_ASSERT(std::abs(x.rate - (v0 + a0 * t)) <= 2e-4);
  RC_ASSERT(std::abs(x.acceleration - a0) <= 2e-3);
}

TEST(BlendedMotionPredictor, ARejectedSampleLeavesTheOutputAndTheBlendAlone) {
  BlendedMotionPredictor p(2, Options(MotionModel::kConstantAcceleration), 0.05);
  Eigen::VectorXd z(2);
  for (int k = 0; k <= 40; ++k) {
    z << 0.01 * k * kPeriod, -0.02 * k * kPeriod;
    p.Update(k * kPeriod + 0.03, k * kPeriod, z);
  }
  const double start = p.blend_start();
  const double t = 1.0 + 0.04;
  ChannelPrediction before, after;
  p.Predict(1, t, &before);
  z << 5.0, 5.0;  // far off, and older than the last sample: out of order
  EXPECT_EQ(p.Update(t, 0.9, z), SampleVerdict::kOutOfOrder);
  z << std::nan(""), 0.0;
  EXPECT_EQ(p.Update(t, 1.01, z), SampleVerdict::kNonFinite);
  p.Predict(1, t, &after);
  EXPECT_EQ(p.blend_start(), start);
  EXPECT_EQ(after.value, before.value);
  EXPECT_EQ(after.rate, before.rate);
  EXPECT_EQ(after.acceleration, before.acceleration);
}

TEST(BlendedMotionPredictor, TheFirstSampleStartsNoBlend) {
  BlendedMotionPredictor p(1, Options(MotionModel::kQuasiPeriodic), 0.05);
  Eigen::VectorXd z(1);
  z[0] = 0.01;
  EXPECT_EQ(p.Update(0.1, 0.0, z), SampleVerdict::kInitialised);
  EXPECT_EQ(p.blend_start(), -std::numeric_limits<double>::infinity());
  ChannelPrediction x;
  p.Predict(0, 0.1, &x);
  EXPECT_EQ(x.value, 0.01);  // the filter's own: nothing to blend from
}

TEST(BlendedMotionPredictor, BadBlendTimesNameTheOwnersKey) {
  for (const double bad : {-0.01, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THAT(ThrowMessage([&] {
                  BlendedMotionPredictor(1, MotionPredictorOptions{}, bad, "Thing: options.");
                }),
                ::testing::HasSubstr("Thing: options.blend_time = "));
  }
  MotionPredictorOptions o;
  o.measurement_sigma = 0.0;  // the filter's own check
  EXPECT_THROW(BlendedMotionPredictor(1, o, 0.05), std::invalid_argument);
}

TEST(BlendedMotionPredictor, StandardDeviationRatesAreThoseOfTheSquareRoot) {
  // V(t) = (1 + t)²: σ = 1 + t, σ̇ = 1, σ̈ = 0 at every t.
  for (const double t : {0.0, 0.5, 3.0}) {
    const double v = (1 + t) * (1 + t), vdot = 2 * (1 + t), vddot = 2.0;
    const Eigen::Vector3d s = StandardDeviationWithRates(v, vdot, vddot);
    EXPECT_NEAR(s[0], 1 + t, 1e-15);
    EXPECT_NEAR(s[1], 1.0, 1e-15);
    EXPECT_NEAR(s[2], 0.0, 1e-15);
  }
  EXPECT_EQ(StandardDeviationWithRates(std::numeric_limits<double>::infinity(), 1, 1)[0],
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(StandardDeviationWithRates(0.0, 1.0, 1.0), Eigen::Vector3d::Zero());
}

TEST(BlendedMotionPredictor, UpdateAndPredictAllocateNothing) {
  for (MotionModel model : {MotionModel::kConstantAcceleration, MotionModel::kQuasiPeriodic}) {
    BlendedMotionPredictor p(6, Options(model), 0.05);
    BlendedMotionPredictor copy = p;
    Eigen::VectorXd z(6);
    ChannelPrediction c;
    const long hot = test_support::CountAllocations([&] {
      for (int k = 0; k < 200; ++k) {
        const double t = k * kPeriod;
        z.setConstant(0.01 * std::sin(t));
        p.Update(t + 0.05, t, z);
        p.Update(t + 0.05, t - 0.01, z);  // out of order
        for (int j = 0; j < 6; ++j) p.Predict(j, t + 0.06, &c);
        copy = p;  // the framework copies the state at each update
      }
    });
    EXPECT_EQ(hot, 0) << ToString(model);
  }
}

}  // namespace
}  // namespace dac::constraints
