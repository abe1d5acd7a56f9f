#include "dac/systems/multibody/robot_system.h"

#include <stdexcept>
#include <string>

namespace dac::multibody {

using systems::Context;
using systems::Prerequisites;

namespace {

int CheckedNumJoints(int num_joints) {
  if (num_joints < 1) {
    throw std::invalid_argument("RobotSystem: num_joints = " + std::to_string(num_joints) +
                                ", a robot needs at least one joint");
  }
  return num_joints;
}

// A robot's outputs follow its state: none may depend on an input (no direct feedthrough), and
// an output that depends on nothing would never be recomputed.
const Prerequisites& Checked(const Prerequisites& p, const char* output) {
  if (p.all_inputs || !p.inputs.empty()) {
    throw std::logic_error(std::string("RobotSystem: the prerequisites of '") + output +
                           "' name an input; a robot's outputs must not depend on its inputs");
  }
  if (!p.time && !p.continuous_state && !p.discrete_state && !p.abstract_state && !p.parameters &&
      p.cache_entries.empty()) {
    throw std::logic_error(std::string("RobotSystem: the prerequisites of '") + output +
                           "' name nothing; give the state (or cache entry) it is computed from");
  }
  return p;
}

}  // namespace

RobotSystem::RobotSystem(int num_joints, const OutputPrerequisites& prerequisites)
    : num_joints_(CheckedNumJoints(num_joints)),
      torque_input_(DeclareVectorInputPort("torque", num_joints_)),
      tool_force_input_(DeclareVectorInputPort("tool_force", 3)),
      model_dynamics_cache_(DeclareModelDynamics(prerequisites.model_dynamics)),
      state_output_(DeclareVectorOutputPort("state", 2 * num_joints_, &RobotSystem::CalcState,
                                            Checked(prerequisites.state, "state"))),
      positions_output_(DeclareVectorOutputPort("q", num_joints_, &RobotSystem::CalcPositions,
                                                Checked(prerequisites.positions, "q"))),
      velocities_output_(DeclareVectorOutputPort("v", num_joints_, &RobotSystem::CalcVelocities,
                                                 Checked(prerequisites.velocities, "v"))),
      tool_position_output_(
          DeclareVectorOutputPort("tool_position", 3, &RobotSystem::CalcToolPosition,
                                  Checked(prerequisites.tool_position, "tool_position"))),
      robot_state_output_(DeclareAbstractOutputPort<RobotState>(
          "robot_state",
          RobotState{Eigen::VectorXd::Zero(num_joints_), Eigen::VectorXd::Zero(num_joints_)},
          &RobotSystem::CalcRobotState, Checked(prerequisites.robot_state, "robot_state"))),
      dynamics_output_(DeclareAbstractOutputPort<RobotDynamics>(
          "dynamics", RobotDynamics(num_joints_), &RobotSystem::CalcDynamics,
          Checked(prerequisites.dynamics, "dynamics"))) {}

int RobotSystem::DeclareModelDynamics(const std::optional<Prerequisites>& prerequisites) {
  if (!prerequisites) return -1;
  const int index = DeclareCacheEntry(
      "model_dynamics", RobotDynamics(num_joints_),
      [this](const Context& context, RobotDynamics* out) { CalcModelDynamics(context, out); },
      Checked(*prerequisites, "model_dynamics"));
  if (index != kModelDynamicsCache) {
    throw std::logic_error("RobotSystem: 'model_dynamics' is not the first cache entry");
  }
  return index;
}

void RobotSystem::CalcModelDynamics(const Context& /*context*/, RobotDynamics* /*out*/) const {
  throw std::logic_error("RobotSystem '" + get_name() +
                         "': CalcModelDynamics is not implemented, but 'model_dynamics' was "
                         "declared");
}

}  // namespace dac::multibody
