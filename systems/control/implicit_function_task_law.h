#pragma once
/// ImplicitFunctionTaskLaw — the constraint task of the paper (§III.B–C): a 1-DOF TaskSpec that
/// drives the tool point to the zero set of f(x, t) (eq. 4–11, 15–17).
///
///   inputs:  constraints::FieldSample at the tool point, RobotDynamics (J, J̇q̇, ẋ = J q̇),
///            optionally J̇ (3×n)
///   output:  TaskSpec, 1×n: {J_IF, J̇_IF q̇, ẍ_ref}; inactive when ‖J_f J‖ is too small
///
///   s        = ‖J_f J‖,  J_f = ∇fᵀ
///   J_IF     = J_f J / s                                  eq. (9)
///   ẋ_IF     = J_IF q̇ = ∇f·ẋ / s                          eq. (10)
///   ẋ_IF^des = −(∂f/∂t) / s                               eq. (11)
///   ẍ_IF^des = d/dt ẋ_IF^des along the motion             eq. (16)
///            = −(∂²f/∂t² + ∂∇f/∂t·ẋ)/s + (∂f/∂t) ṡ/s²
///   J̇_IF q̇   = (ẋᵀ∇²f ẋ + ∂∇f/∂t·ẋ + ∇f·J̇q̇)/s − ẋ_IF ṡ/s
///   ṡ        = [(J Jᵀ∇f)·(∇²f ẋ + ∂∇f/∂t) + ∇f·(J̇ Jᵀ∇f)] / s
///   ẍ_ref    = ẍ_IF^des − Kp e + Kd (ẋ_IF^des − ẋ_IF)      eq. (15), known motion
///   ẍ_ref    = −Kp e − Kd ẋ_IF                            eq. (17), unknown motion
///   e        = f / s  (normalize_level, default)  or  f  (as printed in eqs. 15 and 17)
///
/// The error e. J_IF is normalised (eq. 9), so ẋ_IF = ḟ/s for a static field: the task's own
/// coordinate is f/s, not f. With e = f/s the level set obeys f̈ ≈ −Kp f − Kd ḟ near the surface
/// (s varying slowly), so Kd = 2√Kp is critical damping whatever the field's scale (R, r_min, the
/// number of points); with e = f it obeys f̈ ≈ −s Kp f − Kd ḟ and the gains must be retuned for
/// every field (critical at Kd = 2√(s Kp)). normalize_level = false gives the paper's literal form.
///
/// These follow from ȧ = (d∇f/dt)ᵀ J + ∇fᵀ J̇ for a = J_f J (row), d∇f/dt = ∇²f ẋ + ∂∇f/∂t,
/// and ṡ = a·ȧ/s. Everything is exact from the inputs except the ∇f·(J̇ Jᵀ∇f) term of ṡ, which
/// needs J̇ itself (J̇q̇ is not enough): pass J̇ to get it; without J̇ the law drops it, i.e. the
/// variation of ‖J_f J‖ is taken through the field only (exact for J̇ = 0, e.g. a point mass,
/// and a small error ∝ ẋ_IF(ṡ − ṡ̂) near the surface where ẋ_IF ≈ ẋ_IF^des).
///
/// Sign of eq. (16): the paper prints ẍ_IF^des ≜ −d/dt(−(∂f/∂t)/‖J_f J‖). Read literally that is
/// −d/dt ẋ_IF^des, which would turn the feed-forward of eq. (15) against the surface motion; the
/// text defines it as "the acceleration of the surface in the direction of its normal", i.e.
/// +d/dt ẋ_IF^des, which is what is implemented (and with which f'' = −s Kp f − (Kd − ṡ/s) f').
///
/// With has_motion false (static surface or unknown motion) the time derivatives are taken as
/// zero and eq. (17) is used; with has_motion true, eq. (15) unless use_feed_forward is false.

#include <string>

#include <Eigen/Core>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/option_fields.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

/// What ImplicitFunctionTaskLaw::Compute found (all 0 when inactive, except level).
struct ImplicitFunctionTaskState {
  bool active = false;                  ///< ‖J_f J‖ >= min_jacobian_norm
  bool feed_forward = false;            ///< eq. (15) was used (else eq. 17)
  double level = 0.0;                   ///< f
  double jacobian_norm = 0.0;           ///< s = ‖J_f J‖
  double jacobian_norm_rate = 0.0;      ///< ṡ used (field-only without J̇)
  double velocity = 0.0;                ///< ẋ_IF, eq. (10)
  double desired_velocity = 0.0;        ///< ẋ_IF^des, eq. (11)
  double desired_acceleration = 0.0;    ///< ẍ_IF^des, eq. (16)
  double bias_acceleration = 0.0;       ///< J̇_IF q̇
  double reference_acceleration = 0.0;  ///< ẍ_ref, eq. (15) or (17)
};

class ImplicitFunctionTaskLaw {
 public:
  struct Parameters {
    double kp = 0.0;  ///< Kp of eq. (15)/(17), 1/s²
    double kd = 0.0;  ///< Kd, 1/s (2√Kp: critically damped for a unit-gradient field)
    bool use_feed_forward = true;     ///< eq. (15) when the sample has motion
    bool normalize_level = true;      ///< error e = f/s (true) or f (false), see above
    double min_jacobian_norm = 1e-9;  ///< below this ‖J_f J‖ the task is inactive
  };

  /// Throws std::invalid_argument if num_joints < 1, a gain is negative or not finite, or
  /// min_jacobian_norm is not finite and > 0.
  ImplicitFunctionTaskLaw(int num_joints, const Parameters& parameters);

  /// A TaskSpec sized for this law (1×n).
  TaskSpec MakeTaskSpec(std::string name = "implicit_function") const;

  /// Writes {J_IF, J̇_IF q̇, ẍ_ref, active} into *task (sized by MakeTaskSpec) and returns the
  /// intermediate quantities. tool_jacobian_derivative, if given, is J̇ (3×n) at the same state.
  /// An inactive result (‖J_f J‖ too small or not finite) zeroes the task and clears active.
  /// Allocates nothing. Throws std::invalid_argument on sizes.
  ImplicitFunctionTaskState Compute(
      const constraints::FieldSample& field, const multibody::RobotDynamics& dynamics,
      TaskSpec* task,
      const Eigen::Matrix<double, 3, Eigen::Dynamic>* tool_jacobian_derivative = nullptr) const;

  int num_joints() const { return n_; }
  const Parameters& parameters() const { return parameters_; }

 private:
  int n_;
  Parameters parameters_;
};

/// The fields of ImplicitFunctionTaskLaw::Parameters and their ranges (option_fields.h).
/// use_feed_forward is not among them: eq. (15) or (17) is the scenario's wiring (the builders
/// set it from what the field knows of the surface's motion).
template <class V>
void VisitFields(V& v, ImplicitFunctionTaskLaw::Parameters& p) {
  using systems::Limits;
  v.Number("kp", p.kp, Limits::NonNegative());
  v.Number("kd", p.kd, Limits::NonNegative());
  v.Boolean("normalize_level", p.normalize_level);
  v.Number("min_jacobian_norm", p.min_jacobian_norm, Limits::Positive());
}

}  // namespace dac::control
