#pragma once
/// RobotDynamicsEvaluator — the terms of eq. (12) and the tool kinematics at a measured joint
/// state: for the hardware case, where q, q̇ come from the robot (FRI) instead of a
/// MultibodyPlant, whose "dynamics" output it reproduces.
///
///   input   "robot_state"  RobotState {q, v} (size n each)
///   output  "dynamics"     RobotDynamics at (q, q̇): A, b, g, tool x, ẋ, J, J̇q̇
///                          (RobotModel::ComputeDynamics); depends on the input only
///
///   A(q) q̈ + b(q, q̇) + g(q) = Γ                                        eq. (12)
///
/// Options: compute_coriolis = false reports b = 0 (e.g. to drop a noisy velocity's Coriolis
/// term from the controller); the tool velocity and J̇q̇ still use the measured q̇.
///
/// Stateless; the RobotWorkspace lives in the context's scratch space (one per context), and an
/// evaluation allocates nothing after the first.
///
/// Errors: a robot state of the wrong size or with non-finite entries throws
/// std::invalid_argument naming this block.

#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::multibody {

struct RobotDynamicsEvaluatorOptions {
  bool compute_coriolis = true;  ///< false: b = 0 in the output
};

class RobotDynamicsEvaluator final : public systems::LeafSystem {
 public:
  explicit RobotDynamicsEvaluator(RobotModel model,
                                  const RobotDynamicsEvaluatorOptions& options = {});

  const RobotModel& model() const { return model_; }
  const RobotDynamicsEvaluatorOptions& options() const { return options_; }
  int num_joints() const { return n_; }
  const systems::InputPortOf<RobotState>& get_robot_state_input_port() const {
    return robot_state_input_;
  }
  const systems::OutputPortOf<RobotDynamics>& get_dynamics_output_port() const {
    return dynamics_output_;
  }

 private:
  void CalcDynamics(const systems::Context& context, RobotDynamics* out) const;

  RobotModel model_;
  RobotDynamicsEvaluatorOptions options_;
  int n_;
  int scratch_ = -1;
  systems::InputPortOf<RobotState> robot_state_input_;
  systems::OutputPortOf<RobotDynamics> dynamics_output_;
};

}  // namespace dac::multibody
