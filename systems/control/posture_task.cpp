#include "dac/systems/control/posture_task.h"

#include <utility>

namespace dac::control {

using systems::Context;
using systems::DependencyTicket;

namespace {
multibody::RobotState RestingState(int n) {
  multibody::RobotState state;
  state.q.setZero(n);
  state.v.setZero(n);
  return state;
}
}  // namespace

PostureTask::PostureTask(int num_joints, const PostureTaskLaw::Parameters& parameters,
                         std::string task_name)
    : law_(num_joints, parameters),
      state_(DeclareAbstractInputPort("robot_state", RestingState(num_joints))),
      q_desired_(DeclareVectorInputPort("q_desired", num_joints)),
      task_(DeclareAbstractOutputPort<TaskSpec>(
          "task", law_.MakeTaskSpec(std::move(task_name)),
          [this](const Context& context, TaskSpec* out) {
            law_.Compute(state_.Eval(context), q_desired_.Eval(context),
                         out);  // J_p of eq. (20)/(21)
          },
          {DependencyTicket::input(state_), DependencyTicket::input(q_desired_)})) {}

}  // namespace dac::control
