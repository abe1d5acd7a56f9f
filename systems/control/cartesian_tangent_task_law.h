#pragma once
/// CartesianTangentTaskLaw — the 2-DOF Cartesian task along the constraint surface, J_pt of
/// eq. (20): the tool point's motion in the tangent plane of the level set through it.
///
///   inputs:  constraints::FieldSample at the tool point (∇f, ∇²f, ∂∇f/∂t), RobotDynamics,
///            CartesianTarget, TangentFrame (state, updated in place)
///   output:  TaskSpec, 2×n
///
///   n = ∇f/‖∇f‖; t₁ ← normalise(t₁,prev − (t₁,prev·n) n), t₂ = n × t₁   (minimal rotation)
///   J_pt,i    = tᵢᵀ J
///   J̇_pt,i q̇  = ṫᵢ·ẋ + tᵢ·J̇q̇,   ṫᵢ = −(tᵢ·ṅ) n,   ṅ = (I − n nᵀ)(∇²f ẋ + ∂∇f/∂t)/‖∇f‖
///   ẍ_ref,i   = tᵢ·(ẍ_des + Kp (x_des − x) + Kd (ẋ_des − ẋ))
///
/// Zero gains and zero ẍ_des give ẍ_ref = 0: the surgeon moves the tool freely along the
/// surface (§IV.B); the task then only keeps the hierarchy dynamically consistent. The frame is
/// (re)seeded from the world axis least aligned with n when it is invalid or the previous t₁ is
/// (numerically) parallel to the new normal. The planar experiments' 1-DOF x task is
/// CartesianTaskLaw with axes {x}.

#include <string>

#include "dac/systems/constraints/implicit_field.h"
#include "dac/systems/control/cartesian_target.h"
#include "dac/systems/control/tangent_frame.h"
#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/option_fields.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

class CartesianTangentTaskLaw {
 public:
  struct Parameters {
    double kp = 0.0;                  ///< 1/s², 0: free
    double kd = 0.0;                  ///< 1/s, 0: free
    double min_gradient_norm = 1e-9;  ///< below this ‖∇f‖ there is no tangent plane: inactive
  };

  /// Throws std::invalid_argument if num_joints < 1, a gain is negative or not finite, or
  /// min_gradient_norm is not finite and > 0.
  CartesianTangentTaskLaw(int num_joints, const Parameters& parameters);

  TaskSpec MakeTaskSpec(std::string name = "cartesian_tangent") const;  ///< 2×n

  /// Updates *frame from ∇f (continuous basis) and writes the task. Returns whether the task is
  /// active (false, with a zeroed task, when ‖∇f‖ is too small or not finite; the frame is then
  /// left as it was). Allocates nothing. Throws std::invalid_argument on sizes or null pointers.
  bool Compute(const constraints::FieldSample& field, const multibody::RobotDynamics& dynamics,
               const CartesianTarget& target, TangentFrame* frame, TaskSpec* task) const;

  /// The frame update alone: returns false (frame unchanged) for a degenerate gradient.
  static bool UpdateFrame(const Eigen::Vector3d& gradient, double min_gradient_norm,
                          TangentFrame* frame);

  int num_joints() const { return n_; }
  const Parameters& parameters() const { return parameters_; }

 private:
  int n_;
  Parameters parameters_;
};

/// The fields of CartesianTangentTaskLaw::Parameters and their ranges (option_fields.h).
template <class V>
void VisitFields(V& v, CartesianTangentTaskLaw::Parameters& p) {
  v.Number("kp", p.kp, systems::Limits::NonNegative());
  v.Number("kd", p.kd, systems::Limits::NonNegative());
  v.Number("min_gradient_norm", p.min_gradient_norm, systems::Limits::Positive());
}

}  // namespace dac::control
