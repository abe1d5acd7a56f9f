#pragma once
/// CartesianTask — the tool-point position task J_pt of eq. (21) (3 DOF), or a subset of the world
/// axes (axes {x}: the planar experiments' 1-DOF x task, §IV.A), as a block (CartesianTaskLaw).
///
///   inputs:  "dynamics"  multibody::RobotDynamics (x, ẋ, J, J̇q̇)
///            "target"    vector[9]: [x_des; ẋ_des; ẍ_des] (world frame); only with
///                        CartesianTargetSource::kInput (kToolPoint: x_des = x, no input)
///   outputs: "task"      TaskSpec d×n, d = number of selected axes (x, y, z order):
///                          J_c = S J, J̇_c q̇ = S J̇q̇, ẍ_ref = S (ẍ_des + Kp (x_des − x) + Kd (ẋ_des
///                          − ẋ))
///   state:   none; the output is direct feedthrough of both inputs.
///
/// Zero gains and ẍ_des = 0 (the hands-on run, §IV.B) leave the tool free.

#include <optional>
#include <string>

#include "dac/systems/control/cartesian_target.h"
#include "dac/systems/control/cartesian_task_law.h"
#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

class CartesianTask final : public systems::LeafSystem {
 public:
  /// Throws std::invalid_argument as CartesianTaskLaw does (num_joints < 1, bad gains, no axis).
  CartesianTask(int num_joints, const CartesianTaskLaw::Parameters& parameters,
                std::string task_name = "cartesian",
                CartesianTargetSource target_source = CartesianTargetSource::kInput);

  const systems::InputPortOf<multibody::RobotDynamics>& get_dynamics_input_port() const {
    return dynamics_;
  }
  /// Throws std::logic_error with CartesianTargetSource::kToolPoint (there is no target input).
  const systems::InputPortOf<Eigen::VectorXd>& get_target_input_port() const;
  const systems::OutputPortOf<TaskSpec>& get_task_output_port() const { return task_; }

  const CartesianTaskLaw& law() const { return law_; }
  int dimension() const { return law_.dimension(); }

 private:
  CartesianTaskLaw law_;
  systems::InputPortOf<multibody::RobotDynamics> dynamics_;
  std::optional<systems::InputPortOf<Eigen::VectorXd>> target_;
  systems::OutputPortOf<TaskSpec> task_;
};

}  // namespace dac::control
