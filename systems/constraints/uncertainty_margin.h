#pragma once
/// UncertaintyMargin — the constraint's margin from the surface prediction's uncertainty: the
/// forbidden region grows by m(t) ≈ k σ(t) while the surface is uncertain (a lagging, noisy or
/// stale tracker), so that the IF task keeps the tool outside the true surface with the
/// probability that k standard deviations give, and shrinks back as frames arrive.
///
///   input:   uncertainty (vector[3]: σ, σ̇, σ̈ in m; SurfaceMotionPredictor's)
///   outputs: threshold (vector[3]: T, Ṫ, T̈; MetaballField's threshold input)
///            margin (vector[3]: m, ṁ, m̈ in m)
///   state:   none (both outputs are direct feedthrough of the input)
///
///   m = M tanh(k σ / M)       a smooth saturation at M = max_margin (m ≈ k σ for small σ;
///                             σ = +inf before the first frame gives m = M)
///   ṁ = k σ̇ (1 − τ²),  m̈ = k σ̈ (1 − τ²) − 2 (k σ̇)² τ (1 − τ²) / M,   τ = tanh(k σ / M)
///   T = T₀ − s₀ m,  Ṫ = −s₀ ṁ,  T̈ = −s₀ m̈
///
/// T₀ = ψ(r_min) (eq. 3) and s₀ = ‖∇f‖ on the field's zero set (GradientScaleAlong measures it
/// once): f = T − Σψ moves by −s₀ m, so the zero set moves outward by ≈ m — the protection
/// distance r_min of eq. (3) grows to r_eff with ψ(r_eff) = T. Since T = ψ(r_eff) is the level
/// of f far from every point, the margin is bounded: T must stay above the levels at which the
/// controller engages and disengages (M is checked against a floor at construction).
///
/// Errors (std::invalid_argument naming the option and its value): gain k < 0, max_margin ≤ 0,
/// a non-finite or non-positive T₀ or s₀, T₀ − s₀ M ≤ min_threshold.

#include <algorithm>

#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/option_fields.h"

namespace dac::constraints {

struct UncertaintyMarginOptions {
  double gain = 2.0;               ///< k: standard deviations of margin
  double max_margin = 5e-4;        ///< M (m)
  double nominal_threshold = 0.0;  ///< T₀ = ψ(r_min)
  double gradient_scale = 0.0;     ///< s₀ = ‖∇f‖ on the zero set (1/m)
  double min_threshold = 0.0;      ///< T must stay above this (e.g. the disengage level)
};

/// The fields of UncertaintyMarginOptions, their ranges and rules (option_fields.h).
template <class V>
void VisitFields(V& v, UncertaintyMarginOptions& o) {
  using systems::Limits;
  v.Number("gain", o.gain, Limits::NonNegative());
  v.Number("max_margin", o.max_margin, Limits::Positive());
  v.Number("nominal_threshold", o.nominal_threshold, Limits::Positive());
  v.Number("gradient_scale", o.gradient_scale, Limits::Positive());
  v.Number("min_threshold", o.min_threshold);
  const double lowest = o.nominal_threshold - o.gradient_scale * o.max_margin;
  v.Check(lowest > o.min_threshold && lowest > 0.0, "max_margin",
          "= " + systems::FormatOptionNumber(o.max_margin) +
              " takes the threshold down to T0 - s0 M = " + systems::FormatOptionNumber(lowest) +
              ", not above min_threshold = " + systems::FormatOptionNumber(o.min_threshold) +
              " (and 0): at most " +
              systems::FormatOptionNumber((o.nominal_threshold - std::max(o.min_threshold, 0.0)) /
                                          o.gradient_scale) +
              " m with these levels");
}

class UncertaintyMargin final : public systems::LeafSystem {
 public:
  explicit UncertaintyMargin(const UncertaintyMarginOptions& options);

  const systems::InputPortOf<Eigen::VectorXd>& get_uncertainty_input_port() const {
    return uncertainty_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_threshold_output_port() const {
    return threshold_;
  }
  const systems::OutputPortOf<Eigen::VectorXd>& get_margin_output_port() const { return margin_; }
  const UncertaintyMarginOptions& options() const { return options_; }

  /// m, ṁ, m̈ for σ, σ̇, σ̈ (the law above). Allocates nothing.
  Eigen::Vector3d Margin(const Eigen::Vector3d& sigma) const;

  /// ‖∇f‖ where the ray start + s·direction (s ≥ 0, direction pointing away from the points)
  /// first crosses the zero set of `field` (bisection to 1e-9 m). Throws std::invalid_argument
  /// when f does not change sign along the ray within 2 R of the start.
  static double GradientScaleAlong(const ImplicitField& field, const Eigen::Vector3d& start,
                                   const Eigen::Vector3d& direction);

 private:
  UncertaintyMarginOptions options_;
  systems::InputPortOf<Eigen::VectorXd> uncertainty_;
  systems::OutputPortOf<Eigen::VectorXd> threshold_;
  systems::OutputPortOf<Eigen::VectorXd> margin_;
};

}  // namespace dac::constraints
