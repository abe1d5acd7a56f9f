#pragma once
/// PostureTask — the joint-space posture task J_p of eq. (20)/(21), as a block (PostureTaskLaw).
///
///   inputs:  "robot_state"  multibody::RobotState (q, q̇)
///            "q_desired"    vector[n]
///   outputs: "task"         TaskSpec n×n: J_p = I, J̇_p q̇ = 0, ẍ_ref = Kp (q_des − q) − Kd q̇
///   state:   none; the output is direct feedthrough of both inputs.
///
/// Kp = 0 is pure damping (the LWR run, §IV.B); q_desired must still be connected or fixed
/// (its value is then unused).

#include <string>

#include "dac/systems/control/posture_task_law.h"
#include "dac/systems/control/task_spec.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::control {

class PostureTask final : public systems::LeafSystem {
 public:
  /// Throws std::invalid_argument as PostureTaskLaw does (num_joints < 1, bad gains).
  PostureTask(int num_joints, const PostureTaskLaw::Parameters& parameters,
              std::string task_name = "posture");

  const systems::InputPortOf<multibody::RobotState>& get_robot_state_input_port() const {
    return state_;
  }
  const systems::InputPortOf<Eigen::VectorXd>& get_q_desired_input_port() const {
    return q_desired_;
  }
  const systems::OutputPortOf<TaskSpec>& get_task_output_port() const { return task_; }

  const PostureTaskLaw& law() const { return law_; }

 private:
  PostureTaskLaw law_;
  systems::InputPortOf<multibody::RobotState> state_;
  systems::InputPortOf<Eigen::VectorXd> q_desired_;
  systems::OutputPortOf<TaskSpec> task_;
};

}  // namespace dac::control
