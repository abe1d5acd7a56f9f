#include "dac/systems/constraints/motion_predictor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dac::constraints {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kMaxHarmonics = 4;
constexpr int kMaxDim = 2 + 2 * kMaxHarmonics;  // the largest per-channel state (QP, H = 4)

[[noreturn]] void Reject(const char* option, double value, const char* requirement) {
  std::ostringstream msg;
  msg << "MotionPredictor: " << option << " = " << value << " " << requirement;
  throw std::invalid_argument(msg.str());
}

const MotionPredictorOptions& Validated(int channels, const MotionPredictorOptions& o) {
  if (channels < 1) Reject("channels", channels, "must be >= 1");
  systems::OptionChecker("MotionPredictor").Choice("model", o.model, kMotionModelNames);
  return systems::CheckOptionFields("MotionPredictor", o);  // every range and rule of VisitFields
}

int StateSize(const MotionPredictorOptions& o) {
  return o.model == MotionModel::kQuasiPeriodic ? 2 + 2 * o.harmonics : 3;
}

}  // namespace

std::string_view ToString(MotionModel model) {
  switch (model) {
    case MotionModel::kConstantAcceleration:
      return "constant_acceleration";
    case MotionModel::kQuasiPeriodic:
      return "quasi_periodic";
  }
  return "unknown";
}

std::string_view ToString(SampleVerdict verdict) {
  switch (verdict) {
    case SampleVerdict::kAccepted:
      return "accepted";
    case SampleVerdict::kInitialised:
      return "initialised";
    case SampleVerdict::kRestarted:
      return "restarted";
    case SampleVerdict::kDuplicate:
      return "duplicate";
    case SampleVerdict::kOutOfOrder:
      return "out_of_order";
    case SampleVerdict::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

MotionPredictor::MotionPredictor(int channels, const MotionPredictorOptions& options)
    : channels_(channels),
      options_(Validated(channels, options)),
      dim_(StateSize(options_)),
      mean_(Eigen::MatrixXd::Zero(dim_, channels_)),
      cov_(Eigen::MatrixXd::Zero(dim_, dim_ * channels_)),
      f_(Eigen::MatrixXd::Zero(dim_, dim_)),
      q_(Eigen::MatrixXd::Zero(dim_, dim_)),
      p_(Eigen::MatrixXd::Zero(dim_, dim_)),
      k_(Eigen::MatrixXd::Zero(dim_, 1)),
      h_(Eigen::VectorXd::Zero(dim_)) {
  // The measurement map H (z = H s + v): y for CA; y = b + Σₕ uₕ for QP.
  h_[0] = 1.0;
  if (quasi_periodic()) {
    for (int i = 0; i < options_.harmonics; ++i) h_[2 + 2 * i] = 1.0;
  }
}

void MotionPredictor::Reset() {
  initialised_ = false;
  last_time_ = 0.0;
  mean_.setZero();
  cov_.setZero();
}

double MotionPredictor::frequency_hz(int channel) const {
  CheckChannel(channel);
  return quasi_periodic() ? mean_(1, channel) / kTwoPi : 0.0;
}

void MotionPredictor::CheckChannel(int channel) const {
  if (channel < 0 || channel >= channels_) {
    throw std::out_of_range("MotionPredictor: channel " + std::to_string(channel) +
                            " outside [0, " + std::to_string(channels_) + ")");
  }
}

SampleVerdict MotionPredictor::Update(double t_capture,
                                      const Eigen::Ref<const Eigen::VectorXd>& z) {
  if (z.size() != channels_) {
    throw std::invalid_argument("MotionPredictor::Update: z has size " + std::to_string(z.size()) +
                                ", expected channels() = " + std::to_string(channels_));
  }
  if (!std::isfinite(t_capture) || !z.allFinite()) return SampleVerdict::kNonFinite;
  if (!initialised_) {
    Initialise(t_capture, z);
    return SampleVerdict::kInitialised;
  }
  if (t_capture > last_time_) {
    const double delta = t_capture - last_time_;
    for (int j = 0; j < channels_; ++j) {
      TimeUpdate(j, delta);
      Correct(j, z[j]);
    }
    last_time_ = t_capture;
    return SampleVerdict::kAccepted;
  }
  if (t_capture == last_time_) return SampleVerdict::kDuplicate;
  if (t_capture > last_time_ - options_.restart_after) return SampleVerdict::kOutOfOrder;
  Initialise(t_capture, z);  // the sender restarted its clock: start over from this sample
  return SampleVerdict::kRestarted;
}

void MotionPredictor::Initialise(double t, const Eigen::Ref<const Eigen::VectorXd>& z) {
  const double r = options_.measurement_sigma * options_.measurement_sigma;
  mean_.setZero();
  cov_.setZero();
  for (int j = 0; j < channels_; ++j) {
    auto m = mean_.col(j);
    auto P = cov_.middleCols(j * dim_, dim_);
    if (!quasi_periodic()) {
      // CA: y = z, ẏ = ÿ = 0, P = diag(σ_m², σ_ẏ², σ_ÿ²).
      m[0] = z[j];
      P(0, 0) = r;
      P(1, 1) = options_.initial_rate_sigma * options_.initial_rate_sigma;
      P(2, 2) = options_.initial_acceleration_sigma * options_.initial_acceleration_sigma;
      continue;
    }
    // QP: b = z, ω = 2π f₀, uₕ = vₕ = 0. Two departures from a plain diagonal P₀, both about
    // identifiability at the first sample:
    //  - The sample fixes the sum y = b + Σₕ uₕ, not how it splits between the bias and the
    //    harmonics: z is the mean of the oscillation only if it fell on a zero crossing. So the
    //    bias gets the prior N(z, σ_m² + H σ_a²) (σ_a = initial_amplitude_sigma: off by about
    //    the amplitude), and the channel is then corrected with z itself (innovation 0: the mean
    //    stays, y is left known to ≈ σ_m as specified, b and Σₕ uₕ anti-correlated). Pinning b
    //    to z with variance σ_m² leaves a bias error of up to the amplitude that only the slow
    //    bias random walk (bias_psd) removes, and drags ω away meanwhile.
    //  - Harmonic h starts with σ_a / h². With equal priors the subharmonic fit ω/2, whose
    //    second harmonic carries the signal, is as plausible as the truth, and noise or a guess
    //    15–40 % off can lock onto it. Physiological harmonics decay; the smaller prior lets the
    //    fundamental take the signal first (amplitude_psd still lets every harmonic grow).
    //  Measured on 5–20 mm, 0.2–0.9 Hz sinusoids, 40 Hz, ≤ 0.1 mm noise, 8 s: the worst 150 ms
    //  prediction error is 8 % of the amplitude with H = 1 from ±40 % off (74 % with the plain
    //  diagonal P₀), 9 % with H = 2 from ±20 % (42 % with equal harmonic priors).
    const double a2 = options_.initial_amplitude_sigma * options_.initial_amplitude_sigma;
    const double sigma_w = kTwoPi * options_.frequency_sigma_hz;
    m[0] = z[j];
    m[1] = kTwoPi * options_.initial_frequency_hz;
    P(0, 0) = r + options_.harmonics * a2;
    P(1, 1) = sigma_w * sigma_w;
    for (int hh = 1; hh <= options_.harmonics; ++hh) {
      const double h4 = static_cast<double>(hh * hh * hh * hh);
      P(2 * hh, 2 * hh) = P(2 * hh + 1, 2 * hh + 1) = a2 / h4;  // σ_a / h² for harmonic h
    }
    Correct(j, z[j]);
  }
  initialised_ = true;
  last_time_ = t;
}

void MotionPredictor::TimeUpdate(int j, double delta) {
  auto m = mean_.col(j);
  auto P = cov_.middleCols(j * dim_, dim_);
  f_.setIdentity();
  q_.setZero();
  if (!quasi_periodic()) {
    // CA: s ← F(Δ) s, F(Δ) = [1 Δ Δ²/2; 0 1 Δ; 0 0 1]; Q(Δ) = q [Δ⁵/20 Δ⁴/8 Δ³/6; Δ⁴/8 Δ³/3
    // Δ²/2; Δ³/6 Δ²/2 Δ] (header).
    const double d = delta, d2 = d * d, d3 = d2 * d, d4 = d3 * d, d5 = d4 * d;
    const double q = options_.jerk_psd;
    f_(0, 1) = d;
    f_(0, 2) = 0.5 * d2;
    f_(1, 2) = d;
    q_(0, 0) = q * d5 / 20.0;
    q_(0, 1) = q_(1, 0) = q * d4 / 8.0;
    q_(0, 2) = q_(2, 0) = q * d3 / 6.0;
    q_(1, 1) = q * d3 / 3.0;
    q_(1, 2) = q_(2, 1) = q * d2 / 2.0;
    q_(2, 2) = q * d;
    m[0] += m[1] * d + 0.5 * m[2] * d2;
    m[1] += m[2] * d;
  } else {
    // QP: b, ω constant; (uₕ, vₕ) rotated by hωΔ. The Jacobian F is the rotation blocks plus the
    // column ∂(uₕ', vₕ')/∂ω = hΔ (−uₕ sin − vₕ cos, uₕ cos − vₕ sin), taken at the prior mean.
    // Q(Δ) = diag(bias_psd, frequency_psd, amplitude_psd, …) Δ (header).
    const double w = m[1];
    q_(0, 0) = options_.bias_psd * delta;
    q_(1, 1) = options_.frequency_psd * delta;
    for (int hh = 1; hh <= options_.harmonics; ++hh) {
      const int iu = 2 * hh, iv = iu + 1;
      const double theta = hh * w * delta;
      const double c = std::cos(theta), s = std::sin(theta);
      const double u = m[iu], v = m[iv];
      f_(iu, iu) = c;
      f_(iu, iv) = -s;
      f_(iv, iu) = s;
      f_(iv, iv) = c;
      f_(iu, 1) = hh * delta * (-u * s - v * c);
      f_(iv, 1) = hh * delta * (u * c - v * s);
      m[iu] = u * c - v * s;
      m[iv] = u * s + v * c;
      q_(iu, iu) = q_(iv, iv) = options_.amplitude_psd * delta;
    }
  }
  // P ← F P Fᵀ + Q.
  p_.noalias() = f_ * P;
  P.noalias() = p_ * f_.transpose();
  P += q_;
}

void MotionPredictor::Correct(int j, double z) {
  auto m = mean_.col(j);
  auto P = cov_.middleCols(j * dim_, dim_);
  const double r = options_.measurement_sigma * options_.measurement_sigma;
  // Scalar measurement z = H s + v: S = H P Hᵀ + σ_m², K = P Hᵀ / S.
  k_.noalias() = P * h_;
  const double innovation = z - h_.dot(m);
  const double s = h_.dot(k_.col(0)) + r;
  k_ /= s;
  m += k_ * innovation;
  // Joseph form: P ← (I − K H) P (I − K H)ᵀ + K σ_m² Kᵀ, then exactly symmetric.
  f_.setIdentity();
  f_.noalias() -= k_ * h_.transpose();
  p_.noalias() = f_ * P;
  P.noalias() = p_ * f_.transpose();
  P.noalias() += r * k_ * k_.transpose();
  for (int a = 0; a < dim_; ++a) {
    for (int b = a + 1; b < dim_; ++b) {
      const double avg = 0.5 * (P(a, b) + P(b, a));
      P(a, b) = avg;
      P(b, a) = avg;
    }
  }
  if (quasi_periodic()) {
    // ω kept within [2π min_frequency_hz, 2π max_frequency_hz].
    m[1] = std::clamp(m[1], kTwoPi * options_.min_frequency_hz, kTwoPi * options_.max_frequency_hz);
  }
}

double MotionPredictor::ProcessNoiseRate(double delta) const {
  if (!quasi_periodic()) return options_.jerk_psd * delta * delta * delta * delta / 4.0;
  return options_.bias_psd + options_.harmonics * options_.amplitude_psd;
}

void MotionPredictor::Predict(int channel, double t, ChannelPrediction* out) const {
  CheckChannel(channel);
  if (out == nullptr) throw std::invalid_argument("MotionPredictor::Predict: out is null");
  *out = ChannelPrediction{};
  if (!initialised_) {
    out->variance = std::numeric_limits<double>::infinity();
    return;
  }
  if (std::isnan(t)) {
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    *out = ChannelPrediction{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
    return;
  }
  const double delta = std::max(0.0, t - last_time_);
  const double h = options_.max_horizon;
  if (delta <= h) {
    PredictWithin(channel, delta, out);
    return;
  }
  // A stale stream: the mean held at its value at Δ = h with zero rates; the variance continued
  // linearly, V(Δ) = V(h) + V̇(h) (Δ − h), V̈ = 0. The slope is floored at the process-noise
  // part's rate at h (≥ 0): V̇(h) of the full quadratic form can be negative (an oscillating
  // gᵀPg for QP), and a decreasing, eventually negative variance would narrow the margin of an
  // ever older frame.
  PredictWithin(channel, h, out);
  out->rate = 0.0;
  out->acceleration = 0.0;
  const double slope = std::max(out->variance_rate, ProcessNoiseRate(h));
  if (slope > 0.0) out->variance += slope * (delta - h);  // (0 · ∞ at t = +∞ is no NaN)
  out->variance_rate = slope;
  out->variance_acceleration = 0.0;
}

void MotionPredictor::PredictWithin(int j, double d, ChannelPrediction* out) const {
  const auto m = mean_.col(j);
  const auto P = cov_.middleCols(j * dim_, dim_);
  if (!quasi_periodic()) {
    // Mean F(Δ) s; V(Δ) = g(Δ)ᵀ P g(Δ) + Q₀₀(Δ), g = (1, Δ, Δ²/2), Q₀₀ = q Δ⁵/20:
    //   V  = P₀₀ + 2P₀₁Δ + (P₁₁ + P₀₂)Δ² + P₁₂Δ³ + P₂₂Δ⁴/4 + qΔ⁵/20,
    // and V̇, V̈ its derivatives in Δ (= in t).
    const double q = options_.jerk_psd;
    const double c2 = P(1, 1) + P(0, 2);
    out->value = m[0] + m[1] * d + 0.5 * m[2] * d * d;
    out->rate = m[1] + m[2] * d;
    out->acceleration = m[2];
    out->variance = P(0, 0) + d * (2.0 * P(0, 1) +
                                   d * (c2 + d * (P(1, 2) + d * (0.25 * P(2, 2) + d * q / 20.0))));
    out->variance_rate =
        2.0 * P(0, 1) + d * (2.0 * c2 + d * (3.0 * P(1, 2) + d * (P(2, 2) + d * q / 4.0)));
    out->variance_acceleration = 2.0 * c2 + d * (6.0 * P(1, 2) + d * (3.0 * P(2, 2) + d * q));
    return;
  }
  // QP: y(Δ) = b + Σₕ Cₕ, Cₕ = uₕ cos θₕ − vₕ sin θₕ, Aₕ = uₕ sin θₕ + vₕ cos θₕ, θₕ = hωΔ;
  // Ċₕ = −hω Aₕ, Ȧₕ = hω Cₕ. g(Δ) = ∂y(t_k + Δ)/∂s = (1, Σₕ −hΔ Aₕ, cos θ₁, −sin θ₁, …) (header)
  // and its derivatives in Δ:
  //   ∂y/∂ω:  ġ = Σₕ −h (Aₕ + hωΔ Cₕ),      g̈ = Σₕ h²ω (h ω Δ Aₕ − 2 Cₕ)
  //   uₕ:     cos θ → −hω sin θ → −(hω)² cos θ;   vₕ: −sin θ → −hω cos θ → (hω)² sin θ.
  // V = gᵀPg + cΔ, c = bias_psd + H amplitude_psd (H Q(Δ) Hᵀ); V̇ = 2ġᵀPg + c;
  // V̈ = 2g̈ᵀPg + 2ġᵀPġ.
  std::array<double, kMaxDim> g{}, gd{}, gdd{};
  const double w = m[1];
  double value = m[0], rate = 0.0, acceleration = 0.0;
  g[0] = 1.0;
  for (int hh = 1; hh <= options_.harmonics; ++hh) {
    const int iu = 2 * hh, iv = iu + 1;
    const double hw = hh * w;
    const double theta = hw * d;
    const double c = std::cos(theta), s = std::sin(theta);
    const double ch = m[iu] * c - m[iv] * s;
    const double ah = m[iu] * s + m[iv] * c;
    value += ch;
    rate -= hw * ah;
    acceleration -= hw * hw * ch;
    g[1] -= hh * d * ah;
    gd[1] -= hh * (ah + hw * d * ch);
    gdd[1] += hh * hw * (hw * d * ah - 2.0 * ch);
    g[iu] = c;
    g[iv] = -s;
    gd[iu] = -hw * s;
    gd[iv] = -hw * c;
    gdd[iu] = -hw * hw * c;
    gdd[iv] = hw * hw * s;
  }
  double gpg = 0.0, gdpg = 0.0, gddpg = 0.0, gdpgd = 0.0;
  for (int a = 0; a < dim_; ++a) {
    double pg = 0.0, pgd = 0.0;  // (P g)_a, (P ġ)_a
    for (int b = 0; b < dim_; ++b) {
      pg += P(a, b) * g[b];
      pgd += P(a, b) * gd[b];
    }
    gpg += g[a] * pg;
    gdpg += gd[a] * pg;
    gddpg += gdd[a] * pg;
    gdpgd += gd[a] * pgd;
  }
  const double c = ProcessNoiseRate(d);
  out->value = value;
  out->rate = rate;
  out->acceleration = acceleration;
  out->variance = gpg + c * d;
  out->variance_rate = 2.0 * gdpg + c;
  out->variance_acceleration = 2.0 * (gddpg + gdpgd);
}

}  // namespace dac::constraints
