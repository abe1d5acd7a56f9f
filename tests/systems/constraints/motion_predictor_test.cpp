// MotionPredictor: convergence on the paths each model represents, noise and gaps, exact
// derivatives of the prediction against finite differences, sample verdicts, option errors and
// the allocation-free hot path. This binary counts heap allocations with the shared counter
// (support/allocation_counter.h: the real allocator observed, not a mock).
#include "dac/systems/constraints/motion_predictor.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "support/allocation_counter.h"
#include "test_clouds.h"

namespace dac::constraints {
namespace {

using testing::GenReal;
using ::testing::HasSubstr;
using testing::ThrowMessage;

constexpr double kPi = std::numbers::pi;
constexpr double kSamplePeriod = 1.0 / 40.0;  // 40 Hz tracker
constexpr double kAhead = 0.150;              // the latency the prediction covers

MotionPredictorOptions Options(MotionModel model) {
  MotionPredictorOptions o;
  o.model = model;
  return o;
}

ChannelPrediction At(const MotionPredictor& p, int channel, double t) {
  ChannelPrediction c;
  p.Predict(channel, t, &c);
  return c;
}

SampleVerdict Feed(MotionPredictor* p, double t, double z) {
  Eigen::VectorXd v(1);
  v[0] = z;
  return p->Update(t, v);
}

bool BitwiseEqual(const ChannelPrediction& a, const ChannelPrediction& b) {
  auto same = [](double x, double y) {
    return (std::isnan(x) && std::isnan(y)) ||
           std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
  };
  return same(a.value, b.value) && same(a.rate, b.rate) && same(a.acceleration, b.acceleration) &&
         same(a.variance, b.variance) && same(a.variance_rate, b.variance_rate) &&
         same(a.variance_acceleration, b.variance_acceleration);
}

// Every channel's prediction at a few times after the last sample (inside and beyond the
// horizon): two predictors in the same state give bit-identical lists.
std::vector<ChannelPrediction> Snapshot(const MotionPredictor& p) {
  std::vector<ChannelPrediction> out;
  for (int j = 0; j < p.channels(); ++j) {
    for (double d : {0.0, 0.01, 0.1, p.options().max_horizon, 2.0}) {
      out.push_back(At(p, j, p.last_capture_time() + d));
    }
  }
  return out;
}

bool SameSnapshot(const std::vector<ChannelPrediction>& a,
                  const std::vector<ChannelPrediction>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!BitwiseEqual(a[i], b[i])) return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// 1. A path of degree ≤ 2 is predicted exactly once the filter has converged.

RC_GTEST_PROP(MotionPredictor, ConstantAccelerationPathIsPredictedExactly, ()) {
  const double a0 = GenReal(-0.1, 0.1);  // m
  const double a1 = GenReal(-0.2, 0.2);  // m/s
  const double a2 = GenReal(-1.0, 1.0);  // m/s²
  const double t0 = GenReal(-5.0, 5.0);
  const double sigma = 1e-9;  // tiny noise, and the filter told so
  std::mt19937 rng(*rc::gen::inRange(0, 1 << 30));
  std::normal_distribution<double> noise(0.0, sigma);
  MotionPredictorOptions o = Options(MotionModel::kConstantAcceleration);
  o.measurement_sigma = sigma;
  MotionPredictor p(1, o);
  auto y = [&](double t) { return a0 + a1 * t + 0.5 * a2 * t * t; };
  double t = t0;
  for (int k = 0; k <= 40; ++k) {  // 1 s
    t = t0 + k * kSamplePeriod;
    Feed(&p, t, y(t) + noise(rng));
  }
  const double tp = t + kAhead;
  const ChannelPrediction c = At(p, 0, tp);
  // What is left is the noise the filter differentiates: with q = 1 and σ this small its
  // window is a few samples, and the errors scale with σ (measured worst over 10⁴ paths:
  // 514σ, 6.2e3σ /s, 3.7e4σ /s², identical ×100 at σ = 1e-7). Bounds 2× those.
  RC_ASSERT(std::abs(c.value - y(tp)) <= 1e-6);
  RC_ASSERT(std::abs(c.rate - (a1 + a2 * tp)) <= 1.2e-5);
  RC_ASSERT(std::abs(c.acceleration - a2) <= 7.5e-5);
}

// ---------------------------------------------------------------------------------------------
// 2. A sinusoid (breathing-like: 5–20 mm, 0.2–0.9 Hz, random phase, ≤ 0.1 mm noise, 40 Hz).

struct Sinusoid {
  double amplitude, frequency_hz, phase, offset, noise;
  double operator()(double t) const {
    return offset + amplitude * std::sin(2.0 * kPi * frequency_hz * t + phase);
  }
};

Sinusoid GenSinusoid() {
  return {GenReal(0.005, 0.020), GenReal(0.2, 0.9), GenReal(0.0, 2.0 * kPi), GenReal(-0.02, 0.02),
          GenReal(0.0, 1e-4)};
}

// Feeds `seconds` of samples, then returns the worst |error| of the kAhead prediction made at
// each sample of the last second, and the largest predicted σ there.
std::pair<double, double> WorstErrorAhead(MotionPredictor* p, const Sinusoid& s, double seconds,
                                          std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int n = static_cast<int>(std::lround(seconds / kSamplePeriod));
  double worst = 0.0, worst_sigma = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double t = k * kSamplePeriod;
    Feed(p, t, s(t) + s.noise * noise(rng));
    if (k > n - 40) {
      const ChannelPrediction c = At(*p, 0, t + kAhead);
      worst = std::max(worst, std::abs(c.value - s(t + kAhead)));
      worst_sigma = std::max(worst_sigma, std::sqrt(c.variance));
    }
  }
  return {worst, worst_sigma};
}

// Time to converge: 8 s, and at least 4 periods (a 0.2 Hz breath has 1.6 in 8 s).
double Settle(const Sinusoid& s) { return std::max(8.0, 4.0 / s.frequency_hz); }

MotionPredictorOptions QuasiPeriodicFor(const Sinusoid& s, double frequency_ratio, int harmonics) {
  MotionPredictorOptions o = Options(MotionModel::kQuasiPeriodic);
  o.measurement_sigma = std::max(s.noise, 1e-5);
  o.harmonics = harmonics;
  o.initial_frequency_hz = frequency_ratio * s.frequency_hz;
  o.frequency_sigma_hz = 0.4 * o.initial_frequency_hz;  // the ±40 % the guess is off by
  o.amplitude_psd = 1e-5;                               // (m²/s: amplitudes drift ≈ 3 mm/√s)
  return o;
}

RC_GTEST_PROP(MotionPredictor, QuasiPeriodicLocksOntoASinusoidFromFortyPercentOff, ()) {
  const Sinusoid s = GenSinusoid();
  const double ratio = GenReal(0.6, 1.4);  // initial_frequency_hz / truth
  MotionPredictor p(1, QuasiPeriodicFor(s, ratio, 1));
  const auto [worst, sigma] = WorstErrorAhead(&p, s, Settle(s), *rc::gen::inRange(0, 1 << 30));
  // One harmonic (the model of a pure sinusoid). Over 300 sinusoids the worst 150 ms error
  // measured 7.2 % of the amplitude (0.56 mm, at A = 5 mm: mostly the noise), bound 15 %; the
  // frequency has locked, measured within 2.2 % (a guess 40 % low), bound 5 %.
  RC_ASSERT(worst <= 0.15 * s.amplitude);
  RC_ASSERT(std::abs(p.frequency_hz(0) / s.frequency_hz - 1.0) <= 0.05);
  RC_ASSERT(sigma > 0.0);
}

RC_GTEST_PROP(MotionPredictor, QuasiPeriodicWithTwoHarmonicsLocksFromTwentyPercentOff, ()) {
  const Sinusoid s = GenSinusoid();
  const double ratio = GenReal(0.8, 1.2);
  MotionPredictor p(1, QuasiPeriodicFor(s, ratio, 2));
  const auto [worst, sigma] = WorstErrorAhead(&p, s, Settle(s), *rc::gen::inRange(0, 1 << 30));
  // H = 2 (the default): the subharmonic ω/2 fits a sinusoid as well as ω (see Initialise),
  // which narrows the basin to about ±20 %. From there the worst 150 ms error measured 9.9 % of
  // the amplitude over 300 sinusoids (0.78 mm), bound 15 %; frequency within 1.7 %, bound 5 %.
  RC_ASSERT(worst <= 0.15 * s.amplitude);
  RC_ASSERT(std::abs(p.frequency_hz(0) / s.frequency_hz - 1.0) <= 0.05);
  RC_ASSERT(sigma > 0.0);
}

RC_GTEST_PROP(MotionPredictor, ConstantAccelerationOnASinusoidIsOffByItsJerkTerm, ()) {
  const Sinusoid s = GenSinusoid();
  const double w = 2.0 * kPi * s.frequency_hz;
  // The model's truncation: y(t + Δ) − (y + ẏΔ + ÿΔ²/2) ≤ A ω³ Δ³ / 6.
  const double taylor = s.amplitude * std::pow(w * kAhead, 3) / 6.0;
  {
    // Noise-free samples: the truncation plus the filter's lag. Measured ≤ 1.36 × the
    // truncation term over 300 sinusoids (q = 1); bound 2×.
    Sinusoid clean = s;
    clean.noise = 0.0;
    MotionPredictorOptions o = Options(MotionModel::kConstantAcceleration);
    o.measurement_sigma = 1e-6;
    MotionPredictor p(1, o);
    RC_ASSERT(WorstErrorAhead(&p, clean, 8.0, 1).first <= 2.0 * taylor);
  }
  {
    // With ≤ 0.1 mm noise the differentiated noise dominates (σ 150 ms ahead up to 3.6 mm at
    // q = 1, 40 Hz); the filter's own σ covers it: measured error ≤ 0.41 × (2 × truncation +
    // 4σ); bound 1 × that.
    MotionPredictorOptions o = Options(MotionModel::kConstantAcceleration);
    o.measurement_sigma = std::max(s.noise, 1e-6);
    MotionPredictor p(1, o);
    const auto [worst, sigma] = WorstErrorAhead(&p, s, 8.0, *rc::gen::inRange(0, 1 << 30));
    RC_ASSERT(worst <= 2.0 * taylor + 4.0 * sigma);
  }
}

// ---------------------------------------------------------------------------------------------
// 3. White noise on a static signal: the variance converges to a finite steady value.

TEST(MotionPredictor, NoiseOnAStaticSignalGivesABoundedSteadyVariance) {
  for (MotionModel model : {MotionModel::kConstantAcceleration, MotionModel::kQuasiPeriodic}) {
    SCOPED_TRACE(std::string(ToString(model)));
    const double sigma = 1e-4;
    MotionPredictorOptions o = Options(model);
    o.measurement_sigma = sigma;
    o.jerk_psd = 1e-2;
    o.amplitude_psd = 1e-6;
    o.frequency_psd = 0.01;
    MotionPredictor p(1, o);
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, sigma);
    const double truth = 0.042;
    std::vector<double> variance;  // V(Δ = 0) after each sample
    double sum2 = 0.0;
    int n2 = 0;
    const int n = 2400;  // 60 s
    for (int k = 0; k < n; ++k) {
      const double t = k * kSamplePeriod;
      Feed(&p, t, truth + noise(rng));
      const ChannelPrediction c = At(p, 0, t);
      variance.push_back(c.variance);
      ASSERT_TRUE(std::isfinite(c.variance) && c.variance > 0.0) << k;
      if (k >= n / 2) {
        sum2 += (c.value - truth) * (c.value - truth);
        ++n2;
      }
    }
    const double v_mid = variance[n / 2], v_end = variance[n - 1];
    const double v_max = *std::max_element(variance.begin() + n / 4, variance.end());
    // Steady: the second half neither grows nor shrinks (CA: the Riccati recursion converges,
    // measured |v_end / v_mid − 1| = 3e-15, bound 1e-9; QP: P depends on the estimated state
    // through the Jacobian, measured 8e-4, bound 0.05). Bounded: the filter averages, V(0) <
    // σ_m² (measured max over the last 45 s: CA 0.60 σ_m², QP 0.90 σ_m²).
    EXPECT_NEAR(v_end / v_mid, 1.0, model == MotionModel::kConstantAcceleration ? 1e-9 : 0.05);
    EXPECT_LT(v_max, sigma * sigma);
    // The empirical spread of the estimate matches its predicted σ (a consistent filter).
    // Measured ratio of the RMS error to the predicted σ: CA 0.95, QP 0.97; bounds [0.5, 2].
    const double rms = std::sqrt(sum2 / n2);
    EXPECT_GT(rms, 0.5 * std::sqrt(v_end));
    EXPECT_LT(rms, 2.0 * std::sqrt(v_end));
  }
}

// ---------------------------------------------------------------------------------------------
// 4. A frame gap widens σ; beyond max_horizon the mean is held.

TEST(MotionPredictor, AGapGrowsSigmaAndHoldsTheMeanBeyondTheHorizon) {
  for (MotionModel model : {MotionModel::kConstantAcceleration, MotionModel::kQuasiPeriodic}) {
    SCOPED_TRACE(std::string(ToString(model)));
    MotionPredictorOptions o = Options(model);
    o.measurement_sigma = 5e-5;
    o.initial_frequency_hz = 0.3;
    MotionPredictor p(1, o);
    const Sinusoid s{0.01, 0.3, 0.4, 0.0, 0.0};
    double t_last = 0.0;
    for (int k = 0; k <= 400; ++k) {
      t_last = k * kSamplePeriod;
      Feed(&p, t_last, s(t_last));
    }
    const double h = o.max_horizon;
    const ChannelPrediction at_h = At(p, 0, t_last + h);
    double previous_sigma = 0.0;
    for (double d = 0.0; d <= 3.0; d += 0.005) {
      const ChannelPrediction c = At(p, 0, t_last + d);
      const double sigma = std::sqrt(c.variance);
      // CA: σ is non-decreasing over the whole gap. QP: inside the horizon gᵀPg oscillates with
      // the phase (P is not isotropic in (uₕ, vₕ)), so only beyond it.
      if (model == MotionModel::kConstantAcceleration || d > h) {
        EXPECT_GE(sigma, previous_sigma) << "Δ = " << d;
      }
      previous_sigma = sigma;
      if (d > h) {
        EXPECT_EQ(c.value, at_h.value) << "Δ = " << d;
        EXPECT_EQ(c.rate, 0.0);
        EXPECT_EQ(c.acceleration, 0.0);
        EXPECT_EQ(c.variance_acceleration, 0.0);
        EXPECT_GT(c.variance_rate, 0.0);
        EXPECT_NEAR(c.variance, at_h.variance + c.variance_rate * (d - h), 1e-12 * c.variance);
      }
    }
    EXPECT_GT(At(p, 0, t_last + 3.0).variance, At(p, 0, t_last + h + 0.1).variance);
  }
}

// Random state: random options and a random sample history.
struct RandomPredictor {
  MotionPredictor predictor;
  double t_last;
};

RandomPredictor GenPredictor(MotionModel model) {
  MotionPredictorOptions o = Options(model);
  o.measurement_sigma = GenReal(1e-5, 1e-3);
  o.jerk_psd = GenReal(0.01, 10.0);
  o.harmonics = *rc::gen::inRange(1, 5);
  o.initial_frequency_hz = GenReal(0.2, 2.0);
  o.min_frequency_hz = GenReal(0.05, 0.2);
  o.max_frequency_hz = GenReal(2.0, 5.0);
  o.amplitude_psd = GenReal(1e-6, 1e-4);
  o.max_horizon = GenReal(0.1, 0.5);
  const int channels = *rc::gen::inRange(1, 4);
  MotionPredictor p(channels, o);
  const int n = *rc::gen::inRange(1, 60);
  double t = GenReal(-10.0, 10.0);
  Eigen::VectorXd z(channels);
  for (int k = 0; k < n; ++k) {
    t += GenReal(0.005, 0.06);
    for (int j = 0; j < channels; ++j) z[j] = GenReal(-0.03, 0.03);
    p.Update(t, z);
  }
  return {std::move(p), t};
}

// Richardson-extrapolated central difference of f at x: error O(step⁴).
double Derivative(const std::function<double(double)>& f, double x, double step) {
  auto central = [&](double s) { return (f(x + s) - f(x - s)) / (2.0 * s); };
  return (4.0 * central(0.5 * step) - central(step)) / 3.0;
}

// ---------------------------------------------------------------------------------------------
// 5. The rates are the exact time derivatives: mean, rate, V and V̇ against finite differences.

void CheckDerivatives(MotionModel model) {
  RandomPredictor r = GenPredictor(model);
  const MotionPredictor& p = r.predictor;
  const int j = *rc::gen::inRange(0, p.channels());
  const double h = p.options().max_horizon;
  // The step resolves the fastest harmonic: the EKF fed random samples may push hω to
  // 2π · 5 Hz · 4 = 126 rad/s, and V = gᵀPg oscillates at up to 2hω.
  const double fastest = 2.0 * kPi * p.frequency_hz(j) * p.options().harmonics;
  const double step = std::min(1e-3, 0.005 / std::max(fastest, 1e-9));
  const bool beyond = *rc::gen::inRange(0, 4) == 0;  // the linear continuation too
  const double d = beyond ? GenReal(h + 2 * step, h + 1.0) : GenReal(2 * step, h - 2 * step);
  const double t = r.t_last + d;
  const ChannelPrediction c = At(p, j, t);
  auto field = [&](double ChannelPrediction::*m) {
    return [&p, j, m](double x) { return At(p, j, x).*m; };
  };
  // Tolerances: the Richardson error falls as step⁴ (checked: ×1/16 per halving, 2.6e-7
  // relative at hω step = 0.02 in the worst of 5000 states, hence 0.005 here: ≈ 1e-9) plus
  // rounding (ε |f| / step ≤ 1e-11 |f|). Measured relative to the magnitudes involved over
  // 10⁴ states: CA ≤ 3e-9, QP ≤ 7e-10; bound 1e-7.
  auto check = [&](double analytic, double ChannelPrediction::*of, double scale) {
    const double fd = Derivative(field(of), t, step);
    RC_ASSERT(std::abs(fd - analytic) <= 1e-7 * scale);
  };
  const double y_scale = std::abs(c.value) + std::abs(c.rate) + std::abs(c.acceleration) + 1e-3;
  check(c.rate, &ChannelPrediction::value, y_scale);
  check(c.acceleration, &ChannelPrediction::rate, y_scale);
  const double v_scale =
      std::abs(c.variance) + std::abs(c.variance_rate) + std::abs(c.variance_acceleration);
  check(c.variance_rate, &ChannelPrediction::variance, v_scale);
  check(c.variance_acceleration, &ChannelPrediction::variance_rate, v_scale);
  RC_ASSERT(c.variance > 0.0);
}

RC_GTEST_PROP(MotionPredictor, ConstantAccelerationRatesMatchFiniteDifferences, ()) {
  CheckDerivatives(MotionModel::kConstantAcceleration);
}

RC_GTEST_PROP(MotionPredictor, QuasiPeriodicRatesMatchFiniteDifferences, ()) {
  CheckDerivatives(MotionModel::kQuasiPeriodic);
}

RC_GTEST_PROP(MotionPredictor, VarianceBeyondTheHorizonNeverDecreases, ()) {
  const MotionModel model =
      *rc::gen::element(MotionModel::kConstantAcceleration, MotionModel::kQuasiPeriodic);
  RandomPredictor r = GenPredictor(model);
  const double h = r.predictor.options().max_horizon;
  const double d1 = GenReal(h, h + 5.0), d2 = GenReal(h, h + 5.0);
  const ChannelPrediction a = At(r.predictor, 0, r.t_last + std::min(d1, d2));
  const ChannelPrediction b = At(r.predictor, 0, r.t_last + std::max(d1, d2));
  RC_ASSERT(b.variance >= a.variance);
  RC_ASSERT(a.variance_rate >= 0.0);
}

TEST(MotionPredictor, StaleVarianceGrowsEvenWhereTheQuadraticFormFalls) {
  // Without process noise V(Δ) = gᵀPg only oscillates with the phase (P is not isotropic in
  // (u₁, v₁)); at a horizon where it falls, the continuation is held flat instead of falling
  // towards a negative variance.
  MotionPredictorOptions o = Options(MotionModel::kQuasiPeriodic);
  o.harmonics = 1;
  o.bias_psd = o.frequency_psd = o.amplitude_psd = 0.0;
  o.initial_frequency_hz = 0.5;
  const Sinusoid s{0.01, 0.5, 0.0, 0.0, 0.0};
  int falling = 0;
  for (double horizon = 0.05; horizon < 2.0; horizon += 0.05) {
    o.max_horizon = horizon;
    MotionPredictor p(1, o);
    double t = 0.0;
    for (int k = 0; k <= 200; ++k) {
      t = k * kSamplePeriod;
      Feed(&p, t, s(t));
    }
    // Just inside the horizon the form's own slope; beyond it never negative.
    if (At(p, 0, t + horizon * (1.0 - 1e-9)).variance_rate < 0.0) ++falling;
    const ChannelPrediction a = At(p, 0, t + horizon + 0.5), b = At(p, 0, t + horizon + 5.0);
    EXPECT_GE(a.variance_rate, 0.0) << horizon;
    EXPECT_GE(b.variance, a.variance) << horizon;
    EXPECT_GT(a.variance, 0.0) << horizon;
  }
  EXPECT_GT(falling, 5);  // the case the floor is for does occur
}

RC_GTEST_PROP(MotionPredictor, FrequencyStaysWithinItsRange, ()) {
  RandomPredictor r = GenPredictor(MotionModel::kQuasiPeriodic);
  const MotionPredictorOptions& o = r.predictor.options();
  for (int j = 0; j < r.predictor.channels(); ++j) {
    RC_ASSERT(r.predictor.frequency_hz(j) >= o.min_frequency_hz * (1.0 - 1e-12));
    RC_ASSERT(r.predictor.frequency_hz(j) <= o.max_frequency_hz * (1.0 + 1e-12));
  }
}

TEST(MotionPredictor, ConstantAccelerationVarianceIsTheHeadersPolynomial) {
  // Two samples fix a known P: check V(Δ) = gᵀPg + qΔ⁵/20 by an independent computation.
  MotionPredictorOptions o = Options(MotionModel::kConstantAcceleration);
  o.measurement_sigma = 1e-3;
  o.jerk_psd = 2.0;
  MotionPredictor p(1, o);
  Feed(&p, 0.0, 0.0);
  // The prior P₀ = diag(σ_m², σ_ẏ², σ_ÿ²) at t = 0: V(Δ) = σ_m² + σ_ẏ²Δ² + σ_ÿ²Δ⁴/4 + qΔ⁵/20.
  const double d = 0.2;
  const double expected =
      1e-6 + 0.04 * d * d + 4.0 * std::pow(d, 4) / 4.0 + 2.0 * std::pow(d, 5) / 20.0;
  EXPECT_NEAR(At(p, 0, d).variance, expected, 1e-15);
  EXPECT_NEAR(At(p, 0, d).variance_rate,
              2 * 0.04 * d + 4.0 * std::pow(d, 3) + 2.0 * std::pow(d, 4) / 4.0, 1e-14);
}

// ---------------------------------------------------------------------------------------------
// 6. Sample verdicts.

TEST(MotionPredictor, VerdictsFollowTheHeadersTable) {
  for (MotionModel model : {MotionModel::kConstantAcceleration, MotionModel::kQuasiPeriodic}) {
    SCOPED_TRACE(std::string(ToString(model)));
    MotionPredictorOptions o = Options(model);
    o.restart_after = 1.0;
    MotionPredictor p(2, o);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    auto update = [&p](double t, double z0, double z1) {
      return p.Update(t, Eigen::Vector2d(z0, z1));
    };
    // Before the first sample: value 0, variance +inf, and a non-finite sample leaves it so.
    EXPECT_EQ(At(p, 1, 5.0).value, 0.0);
    EXPECT_EQ(At(p, 1, 5.0).variance, inf);
    EXPECT_EQ(update(nan, 0.0, 0.0), SampleVerdict::kNonFinite);
    EXPECT_FALSE(p.initialised());
    EXPECT_EQ(update(10.0, 0.01, -0.02), SampleVerdict::kInitialised);
    EXPECT_TRUE(p.initialised());
    EXPECT_EQ(At(p, 0, 10.0).value, 0.01);
    EXPECT_EQ(At(p, 1, 10.0).value, -0.02);
    EXPECT_EQ(update(10.025, 0.011, -0.021), SampleVerdict::kAccepted);
    EXPECT_EQ(update(10.05, 0.012, -0.022), SampleVerdict::kAccepted);
    const std::vector<ChannelPrediction> before = Snapshot(p);

    struct Ignored {
      double t, z0, z1;
      SampleVerdict verdict;
    };
    for (const Ignored& s : {Ignored{10.05, 0.5, 0.5, SampleVerdict::kDuplicate},
                             Ignored{10.025, 0.5, 0.5, SampleVerdict::kOutOfOrder},
                             Ignored{9.0501, 0.5, 0.5, SampleVerdict::kOutOfOrder},
                             Ignored{10.1, nan, 0.5, SampleVerdict::kNonFinite},
                             Ignored{10.1, 0.5, inf, SampleVerdict::kNonFinite},
                             Ignored{10.1, 0.5, -inf, SampleVerdict::kNonFinite},
                             Ignored{nan, 0.5, 0.5, SampleVerdict::kNonFinite},
                             Ignored{inf, 0.5, 0.5, SampleVerdict::kNonFinite},
                             Ignored{-inf, 0.5, 0.5, SampleVerdict::kNonFinite}}) {
      EXPECT_EQ(update(s.t, s.z0, s.z1), s.verdict) << s.t;
      EXPECT_EQ(p.last_capture_time(), 10.05);
      EXPECT_TRUE(SameSnapshot(Snapshot(p), before)) << ToString(s.verdict) << " at " << s.t;
    }

    // t_k ≤ t_last − restart_after: the filter restarts from this sample, exactly as a fresh one.
    EXPECT_EQ(update(9.05, 0.003, 0.004), SampleVerdict::kRestarted);
    MotionPredictor fresh(2, o);
    EXPECT_EQ(fresh.Update(9.05, Eigen::Vector2d(0.003, 0.004)), SampleVerdict::kInitialised);
    EXPECT_EQ(p.last_capture_time(), 9.05);
    EXPECT_TRUE(SameSnapshot(Snapshot(p), Snapshot(fresh)));
    EXPECT_EQ(update(9.075, 0.003, 0.004), SampleVerdict::kAccepted);

    // Reset forgets everything.
    p.Reset();
    EXPECT_FALSE(p.initialised());
    EXPECT_EQ(At(p, 0, 1.0).variance, inf);
    EXPECT_EQ(update(1.0, 0.0, 0.0), SampleVerdict::kInitialised);
  }
}

TEST(MotionPredictor, WrongSampleSizeThrowsNamingBothSizes) {
  MotionPredictor p(3, Options(MotionModel::kConstantAcceleration));
  const std::string m = ThrowMessage([&] { p.Update(0.0, Eigen::Vector2d(1.0, 2.0)); });
  EXPECT_THAT(m, HasSubstr("size 2"));
  EXPECT_THAT(m, HasSubstr("channels() = 3"));
  EXPECT_THROW(p.Update(0.0, Eigen::Vector2d(1.0, 2.0)), std::invalid_argument);
  EXPECT_FALSE(p.initialised());
  ChannelPrediction c;
  EXPECT_THROW(p.Predict(3, 0.0, &c), std::out_of_range);
  EXPECT_THROW(p.Predict(-1, 0.0, &c), std::out_of_range);
}

TEST(MotionPredictor, PredictBeforeTheLastSampleIsTheLastSample) {
  MotionPredictor p(1, Options(MotionModel::kConstantAcceleration));
  Feed(&p, 1.0, 0.1);
  Feed(&p, 1.025, 0.11);
  EXPECT_TRUE(BitwiseEqual(At(p, 0, 0.5), At(p, 0, 1.025)));
  EXPECT_TRUE(std::isnan(At(p, 0, std::numeric_limits<double>::quiet_NaN()).value));
  const ChannelPrediction never = At(p, 0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(never.variance, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isfinite(never.value));
  EXPECT_THROW(p.Predict(0, 2.0, nullptr), std::invalid_argument);
}

TEST(MotionPredictor, NamesItsEnums) {
  EXPECT_EQ(ToString(MotionModel::kConstantAcceleration), "constant_acceleration");
  EXPECT_EQ(ToString(MotionModel::kQuasiPeriodic), "quasi_periodic");
  EXPECT_EQ(ToString(SampleVerdict::kAccepted), "accepted");
  EXPECT_EQ(ToString(SampleVerdict::kInitialised), "initialised");
  EXPECT_EQ(ToString(SampleVerdict::kRestarted), "restarted");
  EXPECT_EQ(ToString(SampleVerdict::kDuplicate), "duplicate");
  EXPECT_EQ(ToString(SampleVerdict::kOutOfOrder), "out_of_order");
  EXPECT_EQ(ToString(SampleVerdict::kNonFinite), "non_finite");
}

TEST(MotionPredictor, ReportsItsFrequency) {
  MotionPredictorOptions o = Options(MotionModel::kQuasiPeriodic);
  o.initial_frequency_hz = 0.7;
  MotionPredictor p(1, o);
  Feed(&p, 0.0, 0.0);
  EXPECT_NEAR(p.frequency_hz(0), 0.7, 1e-15);
  EXPECT_EQ(MotionPredictor(1, Options(MotionModel::kConstantAcceleration)).frequency_hz(0), 0.0);
}

// ---------------------------------------------------------------------------------------------
// 7. Construction errors name the option and its value.

TEST(MotionPredictor, RejectsInvalidOptions) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    std::function<void(MotionPredictorOptions*)> set;
    std::string expected;  // "option = value"
  };
  const std::vector<Case> cases = {
      {[](auto* o) { o->measurement_sigma = 0.0; }, "measurement_sigma = 0"},
      {[nan](auto* o) { o->measurement_sigma = nan; }, "measurement_sigma = nan"},
      {[](auto* o) { o->initial_rate_sigma = -1.0; }, "initial_rate_sigma = -1"},
      {[](auto* o) { o->initial_acceleration_sigma = 0.0; }, "initial_acceleration_sigma = 0"},
      {[](auto* o) { o->frequency_sigma_hz = -0.1; }, "frequency_sigma_hz = -0.1"},
      {[](auto* o) { o->initial_amplitude_sigma = 0.0; }, "initial_amplitude_sigma = 0"},
      {[](auto* o) { o->jerk_psd = -1.0; }, "jerk_psd = -1"},
      {[](auto* o) { o->bias_psd = -1e-6; }, "bias_psd = -1e-06"},
      {[](auto* o) { o->frequency_psd = -0.5; }, "frequency_psd = -0.5"},
      {[nan](auto* o) { o->amplitude_psd = nan; }, "amplitude_psd = nan"},
      {[](auto* o) { o->max_horizon = 0.0; }, "max_horizon = 0"},
      {[](auto* o) { o->restart_after = -2.0; }, "restart_after = -2"},
      {[](auto* o) { o->harmonics = 0; }, "harmonics = 0"},
      {[](auto* o) { o->harmonics = 5; }, "harmonics = 5"},
      {[](auto* o) { o->min_frequency_hz = 0.0; }, "min_frequency_hz = 0"},
      {[](auto* o) { o->max_frequency_hz = 0.01; }, "max_frequency_hz = 0.01"},
      {[](auto* o) { o->initial_frequency_hz = 6.0; }, "initial_frequency_hz = 6"},
      {[](auto* o) { o->initial_frequency_hz = 0.01; }, "initial_frequency_hz = 0.01"},
  };
  for (const Case& c : cases) {
    MotionPredictorOptions o;
    c.set(&o);
    EXPECT_THROW(MotionPredictor(1, o), std::invalid_argument) << c.expected;
    EXPECT_THAT(ThrowMessage([&] { MotionPredictor p(1, o); }),
                HasSubstr("MotionPredictor: options." + c.expected));
  }
  EXPECT_THAT(ThrowMessage([] { MotionPredictor p(0, MotionPredictorOptions{}); }),
              HasSubstr("MotionPredictor: channels = 0"));
  // The defaults, and infinite horizons (never hold, never restart), are valid.
  MotionPredictorOptions o;
  o.max_horizon = o.restart_after = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(MotionPredictor(1, o));
}

// ---------------------------------------------------------------------------------------------
// 8. Nothing allocates after construction.

TEST(MotionPredictor, UpdateAndPredictAllocateNothing) {
  for (MotionModel model : {MotionModel::kConstantAcceleration, MotionModel::kQuasiPeriodic}) {
    MotionPredictorOptions o = Options(model);
    o.harmonics = 4;
    const long constructing = test_support::CountAllocations([&] { MotionPredictor probe(3, o); });
    EXPECT_GT(constructing, 0);  // the counter sees the library's allocations
    MotionPredictor p(3, o);
    Eigen::VectorXd z(3);
    ChannelPrediction c;
    const long hot = test_support::CountAllocations([&] {
      for (int k = 0; k < 200; ++k) {
        const double t = k * kSamplePeriod;
        z << std::sin(t), std::cos(t), 0.01 * t;
        p.Update(t, z);
        p.Update(t, z);                      // duplicate
        p.Update(t - 0.01, z);               // out of order
        if (k == 100) p.Update(t - 5.0, z);  // restart
        for (int j = 0; j < 3; ++j) {
          p.Predict(j, t + 0.1, &c);
          p.Predict(j, t + 2.0, &c);
        }
      }
    });
    EXPECT_EQ(hot, 0) << ToString(model);
  }
}

}  // namespace
}  // namespace dac::constraints
