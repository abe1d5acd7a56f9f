#pragma once
/// MotionPredictor — estimates a few scalar motion channels yⱼ(t) (e.g. a tracked body's position
/// and rotation parameters) from time-stamped samples and predicts them, with their first two
/// time derivatives and the prediction's standard deviation, at any later time. It is the
/// estimation core of SurfaceMotionPredictor: a tracker delivers the surface as it was at the
/// capture time t_k, the controller needs it as it is now, t ≥ t_k (latency compensation of the
/// paper's eq. 17 input; the predicted rates feed eq. 15's ∂f/∂t terms).
///
/// Every channel has its own filter (the channels are independent), of one of two models:
///
///   kConstantAcceleration   state s = (y, ẏ, ÿ), a white-jerk Kalman filter:
///       s(t_k + Δ) = F(Δ) s,   F(Δ) = [1 Δ Δ²/2; 0 1 Δ; 0 0 1]
///       Q(Δ) = q [Δ⁵/20 Δ⁴/8 Δ³/6; Δ⁴/8 Δ³/3 Δ²/2; Δ³/6 Δ²/2 Δ]     (q = jerk_psd)
///       a measurement z = y + v, v ~ N(0, measurement_sigma²).
///       A polynomial path of degree ≤ 2 is predicted exactly once the filter has converged.
///   kQuasiPeriodic          an adaptive-frequency Fourier series (physiological motion:
///       respiration, heartbeat, the phantom's actuator), an extended Kalman filter on
///       s = (b, ω, u₁, v₁, …, u_H, v_H):
///       y = b + Σₕ uₕ,   (uₕ, vₕ) rotating at h ω: uₕ(t+Δ) = uₕ cos hωΔ − vₕ sin hωΔ,
///                                                 vₕ(t+Δ) = uₕ sin hωΔ + vₕ cos hωΔ,
///       b and ω random walks (bias_psd, frequency_psd), the harmonics' amplitudes too
///       (amplitude_psd); ω is kept within [min_frequency_hz, max_frequency_hz].
///
/// Prediction at t from the last update at t_k, Δ = t − t_k ≥ 0: the mean and its rates as
/// above; the variance V(Δ) = g(Δ)ᵀ P g(Δ) + (the process noise over Δ), σ = √V, with σ̇ and σ̈
/// its exact time derivatives (so a margin built on σ enters eqs. 13–17 consistently).
/// A stale stream: beyond max_horizon the mean stops extrapolating (held at its value at
/// Δ = max_horizon, zero rates) while σ keeps growing (linearly, at its rate at max_horizon),
/// so an old frame widens the margin instead of being extrapolated forever. That rate is
/// floored at the process noise's (q h⁴/4 for CA, bias_psd + H amplitude_psd for QP, ≥ 0): for
/// QP gᵀPg oscillates with the phase, and a slope taken where it falls would shrink V, in the
/// end below zero.
///
/// Samples (Update): the first initialises the channel (y = z, rates 0 with the initial
/// uncertainties below). For QP: b = z, ω = 2π initial_frequency_hz, uₕ = vₕ = 0, with
/// σ(ω) = 2π frequency_sigma_hz, σ(uₕ) = σ(vₕ) = initial_amplitude_sigma / h², and b as
/// uncertain as the harmonics (σ_m² + H initial_amplitude_sigma²), then corrected with z itself:
/// the sample fixes b + Σₕ uₕ, not the split (motion_predictor.cpp, Initialise, says why). Then,
/// with t_last the capture time of the last accepted sample:
///   t_k > t_last                       accepted (Kalman predict to t_k, then correct)
///   t_k = t_last                       a duplicate, ignored (kDuplicate)
///   t_last − restart_after < t_k < t_last   out of order, ignored (kOutOfOrder)
///   t_k ≤ t_last − restart_after       the sender restarted its clock: the filter restarts
///                                      from this sample (kRestarted)
///   a non-finite t_k or sample         ignored (kNonFinite)
/// Nothing allocates after construction.
///
/// Errors (std::invalid_argument naming the option and its value): channels < 1, a non-positive
/// or non-finite σ, psd < 0 or non-finite, max_horizon ≤ 0, restart_after ≤ 0 (NaN too; +inf is
/// valid for both: never hold, never restart), harmonics ∉ [1, 4], a frequency range that is
/// empty or not positive (or not finite), initial_frequency_hz outside it. Every option is
/// checked, whichever the model.

#include <array>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dac/systems/framework/option_fields.h"

namespace dac::constraints {

enum class MotionModel {
  kConstantAcceleration,  ///< white-jerk Kalman filter on (y, ẏ, ÿ)
  kQuasiPeriodic,         ///< adaptive-frequency Fourier series (EKF)
};
inline constexpr std::array<std::pair<MotionModel, std::string_view>, 2> kMotionModelNames{
    {{MotionModel::kConstantAcceleration, "constant_acceleration"},
     {MotionModel::kQuasiPeriodic, "quasi_periodic"}}};
std::string_view ToString(MotionModel model);

struct MotionPredictorOptions {
  MotionModel model = MotionModel::kConstantAcceleration;
  double measurement_sigma = 5e-5;  ///< σ of one sample of a channel (channel units, e.g. m)
  // Constant acceleration.
  double jerk_psd = 1.0;                    ///< q, units²/s⁵
  double initial_rate_sigma = 0.2;          ///< σ of ẏ at the first sample, units/s
  double initial_acceleration_sigma = 2.0;  ///< σ of ÿ at the first sample, units/s²
  // Quasi-periodic.
  int harmonics = 2;                  ///< H
  double initial_frequency_hz = 0.5;  ///< ω₀ / 2π
  double frequency_sigma_hz = 0.2;    ///< σ of ω₀ / 2π
  double min_frequency_hz = 0.05;
  double max_frequency_hz = 5.0;
  double initial_amplitude_sigma = 0.02;  ///< σ of each uₕ, vₕ at the first sample, units
  double bias_psd = 1e-6;                 ///< units²/s
  double frequency_psd = 0.05;            ///< (rad/s)²/s
  double amplitude_psd = 1e-4;            ///< units²/s
  // Both.
  double max_horizon = 0.3;    ///< s; the mean is not extrapolated further than this
  double restart_after = 1.0;  ///< s; a capture time this far back means a restarted sender
};

/// The fields of MotionPredictorOptions, their ranges and rules (option_fields.h). Every option is
/// checked, whichever the model: a set value that makes no sense is a mistake even where the
/// chosen model does not read it. The model itself is not among them: whoever owns the
/// predictor chooses it (the scenarios' compensation.model, which also switches it on or off);
/// MotionPredictor checks it is one of kMotionModelNames.
template <class V>
void VisitFields(V& v, MotionPredictorOptions& o) {
  using systems::Limits;
  v.Number("measurement_sigma", o.measurement_sigma, Limits::Positive());
  v.Number("jerk_psd", o.jerk_psd, Limits::NonNegative());
  v.Number("initial_rate_sigma", o.initial_rate_sigma, Limits::Positive());
  v.Number("initial_acceleration_sigma", o.initial_acceleration_sigma, Limits::Positive());
  v.Integer("harmonics", o.harmonics, Limits::Closed(1, 4));
  v.Number("initial_frequency_hz", o.initial_frequency_hz, Limits::Positive());
  v.Number("frequency_sigma_hz", o.frequency_sigma_hz, Limits::Positive());
  v.Number("min_frequency_hz", o.min_frequency_hz, Limits::Positive());
  v.Number("max_frequency_hz", o.max_frequency_hz, Limits::Positive());
  v.Check(o.max_frequency_hz >= o.min_frequency_hz, "max_frequency_hz",
          "= " + systems::FormatOptionNumber(o.max_frequency_hz) +
              " must be >= min_frequency_hz = " + systems::FormatOptionNumber(o.min_frequency_hz));
  v.Check(
      o.initial_frequency_hz >= o.min_frequency_hz && o.initial_frequency_hz <= o.max_frequency_hz,
      "initial_frequency_hz",
      "= " + systems::FormatOptionNumber(o.initial_frequency_hz) +
          " must lie in [min_frequency_hz, max_frequency_hz] = [" +
          systems::FormatOptionNumber(o.min_frequency_hz) + ", " +
          systems::FormatOptionNumber(o.max_frequency_hz) + "]");
  v.Number("initial_amplitude_sigma", o.initial_amplitude_sigma, Limits::Positive());
  v.Number("bias_psd", o.bias_psd, Limits::NonNegative());
  v.Number("frequency_psd", o.frequency_psd, Limits::NonNegative());
  v.Number("amplitude_psd", o.amplitude_psd, Limits::NonNegative());
  // +inf is allowed for both: never freeze the mean, never take a step back for a restart.
  v.Number("max_horizon", o.max_horizon, Limits::PositiveOrInfinite());
  v.Number("restart_after", o.restart_after, Limits::PositiveOrInfinite());
}

/// What Update did with a sample.
enum class SampleVerdict {
  kAccepted,
  kInitialised,
  kRestarted,
  kDuplicate,
  kOutOfOrder,
  kNonFinite
};
std::string_view ToString(SampleVerdict verdict);

/// One channel's prediction at a time t.
struct ChannelPrediction {
  double value = 0.0;                  ///< y(t)
  double rate = 0.0;                   ///< ẏ(t)
  double acceleration = 0.0;           ///< ÿ(t)
  double variance = 0.0;               ///< V(t) = σ²
  double variance_rate = 0.0;          ///< V̇(t)
  double variance_acceleration = 0.0;  ///< V̈(t)
};

class MotionPredictor {
 public:
  MotionPredictor(int channels, const MotionPredictorOptions& options);

  /// Feeds one sample z (size channels()) captured at t_capture. Allocates nothing. Throws
  /// std::invalid_argument if z has the wrong size (naming both sizes).
  SampleVerdict Update(double t_capture, const Eigen::Ref<const Eigen::VectorXd>& z);

  /// The prediction of channel j at time t (t ≥ last_capture_time(); an earlier t is taken as
  /// the last capture time). Before the first sample: value 0, variance +inf. A NaN t gives NaN
  /// throughout. Allocates nothing. Throws std::out_of_range unless 0 ≤ channel < channels(),
  /// std::invalid_argument if out is null.
  void Predict(int channel, double t, ChannelPrediction* out) const;

  /// Forgets every sample (as constructed).
  void Reset();

  bool initialised() const { return initialised_; }
  double last_capture_time() const { return last_time_; }
  int channels() const { return channels_; }
  const MotionPredictorOptions& options() const { return options_; }
  /// The estimated frequency of channel j in Hz (kQuasiPeriodic; 0 for kConstantAcceleration).
  /// Throws std::out_of_range unless 0 ≤ channel < channels().
  double frequency_hz(int channel) const;

 private:
  int channels_;
  MotionPredictorOptions options_;
  int dim_;  // per-channel state size: 3, or 2 + 2H
  bool initialised_ = false;
  double last_time_ = 0.0;
  Eigen::MatrixXd mean_;  // dim × channels
  Eigen::MatrixXd cov_;   // dim × (dim · channels): channel j's P in columns [j·dim, (j+1)·dim)
  // Scratch for Update (no allocation after construction).
  Eigen::MatrixXd f_, q_, p_, k_;
  Eigen::VectorXd h_;  // the measurement map H: z = H s + v

  bool quasi_periodic() const { return options_.model == MotionModel::kQuasiPeriodic; }
  void CheckChannel(int channel) const;
  // Every channel from sample z at t (the first sample, or a restart).
  void Initialise(double t, const Eigen::Ref<const Eigen::VectorXd>& z);
  // Kalman time update of channel j over delta > 0 (mean and P ← F P Fᵀ + Q).
  void TimeUpdate(int j, double delta);
  // Kalman correction of channel j with its sample z (Joseph form; ω clamped for QP).
  void Correct(int j, double z);
  // d/dΔ of the process-noise part of V(Δ): q Δ⁴/4 (CA), bias_psd + H amplitude_psd (QP).
  double ProcessNoiseRate(double delta) const;
  // The prediction of channel j at 0 ≤ delta ≤ max_horizon.
  void PredictWithin(int j, double delta, ChannelPrediction* out) const;
};

}  // namespace dac::constraints
