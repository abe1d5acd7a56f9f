#pragma once
/// CartesianTaskLaw — tool-point position task, J_pt of eq. (21) (3 DOF), or a subset of the
/// world axes: {x} is the 1-DOF task of the planar experiments (§IV.A, "the x coordinate of the
/// end effector follows a sinusoid", a feed-forward controller).
///
///   inputs:  RobotDynamics (x, ẋ, J, J̇q̇), CartesianTarget
///   output:  TaskSpec, d×n with d = number of selected axes (rows of J in x, y, z order)
///
///   J_c      = S J,   J̇_c q̇ = S J̇q̇        (S selects the axes)
///   ẍ_ref    = S (ẍ_des + Kp (x_des − x) + Kd (ẋ_des − ẋ))
///
/// Zero gains (the hands-on run, §IV.B) with ẍ_des = 0 leave the tool free.

#include <array>
#include <string>

#include "dac/systems/control/cartesian_target.h"
#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/option_fields.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

class CartesianTaskLaw {
 public:
  struct Parameters {
    double kp = 0.0;                                ///< 1/s²
    double kd = 0.0;                                ///< 1/s
    std::array<bool, 3> axes = {true, true, true};  ///< controlled world axes x, y, z
  };

  /// Throws std::invalid_argument if num_joints < 1, a gain is negative or not finite, or no
  /// axis is selected.
  CartesianTaskLaw(int num_joints, const Parameters& parameters);

  TaskSpec MakeTaskSpec(std::string name = "cartesian") const;  ///< dimension()×n

  /// Writes the task (active = true). Allocates nothing. Throws std::invalid_argument on sizes.
  void Compute(const multibody::RobotDynamics& dynamics, const CartesianTarget& target,
               TaskSpec* task) const;

  int dimension() const { return dimension_; }
  int num_joints() const { return n_; }
  const Parameters& parameters() const { return parameters_; }

 private:
  int n_;
  int dimension_;
  Parameters parameters_;
};

/// The fields of CartesianTaskLaw::Parameters and their ranges (option_fields.h); the axes are
/// the scenario's wiring, not among them.
template <class V>
void VisitFields(V& v, CartesianTaskLaw::Parameters& p) {
  v.Number("kp", p.kp, systems::Limits::NonNegative());
  v.Number("kd", p.kd, systems::Limits::NonNegative());
}

}  // namespace dac::control
