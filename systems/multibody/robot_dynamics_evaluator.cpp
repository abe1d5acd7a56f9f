#include "dac/systems/multibody/robot_dynamics_evaluator.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "dac/systems/multibody/internal/workspace_scratch.h"

namespace dac::multibody {

using internal::WorkspaceScratch;
using systems::Context;
using systems::DependencyTicket;

namespace {
int CheckedNumJoints(const RobotModel& model) {
  if (model.num_joints() < 1) {
    throw std::invalid_argument("RobotDynamicsEvaluator: model '" + model.name() +
                                "' has no movable joint");
  }
  return model.num_joints();
}
}  // namespace

RobotDynamicsEvaluator::RobotDynamicsEvaluator(RobotModel model,
                                               const RobotDynamicsEvaluatorOptions& options)
    : model_(std::move(model)),
      options_(options),
      n_(CheckedNumJoints(model_)),
      scratch_(DeclareScratch(WorkspaceScratch(model_))),
      robot_state_input_(DeclareAbstractInputPort<RobotState>(
          "robot_state", RobotState{Eigen::VectorXd::Zero(n_), Eigen::VectorXd::Zero(n_)})),
      dynamics_output_(DeclareAbstractOutputPort<RobotDynamics>(
          "dynamics", RobotDynamics(n_), &RobotDynamicsEvaluator::CalcDynamics,
          {DependencyTicket::input(robot_state_input_)})) {}

void RobotDynamicsEvaluator::CalcDynamics(const Context& context, RobotDynamics* out) const {
  const RobotState& state = robot_state_input_.Eval(context);
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument("RobotDynamicsEvaluator '" + get_name() + "': input robot_state " +
                                what);
  };
  if (state.q.size() != n_ || state.v.size() != n_) {
    fail("has sizes q " + std::to_string(state.q.size()) + ", v " + std::to_string(state.v.size()) +
         "; model '" + model_.name() + "' has " + std::to_string(n_) + " joints");
  }
  if (!state.q.allFinite() || !state.v.allFinite()) fail("is not finite");
  auto& scratch = context.get_mutable_scratch<WorkspaceScratch>(scratch_);
  model_.ComputeDynamics(scratch.workspace(), state.q, state.v, *out);  // eq. (12) terms
  if (!options_.compute_coriolis) out->coriolis.setZero();
}

}  // namespace dac::multibody
