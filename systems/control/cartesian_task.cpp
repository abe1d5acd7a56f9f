#include "dac/systems/control/cartesian_task.h"

#include <stdexcept>
#include <utility>

namespace dac::control {

using systems::Context;
using systems::DependencyTicket;

CartesianTask::CartesianTask(int num_joints, const CartesianTaskLaw::Parameters& parameters,
                             std::string task_name, CartesianTargetSource target_source)
    : law_(num_joints, parameters),
      dynamics_(DeclareAbstractInputPort("dynamics", multibody::RobotDynamics(num_joints))),
      target_(target_source == CartesianTargetSource::kInput
                  ? std::optional(DeclareVectorInputPort("target", kCartesianTargetSize))
                  : std::nullopt),
      task_(DeclareAbstractOutputPort<TaskSpec>(
          "task", law_.MakeTaskSpec(std::move(task_name)),
          [this](const Context& context, TaskSpec* out) {
            const multibody::RobotDynamics& dynamics = dynamics_.Eval(context);
            CartesianTarget target = TargetAtToolPoint(dynamics.tool_position);
            if (target_) CartesianTargetFromVector(target_->Eval(context), &target);
            law_.Compute(dynamics, target, out);  // J_pt of eq. (21)
          },
          target_ ? systems::Prerequisites{DependencyTicket::input(dynamics_),
                                           DependencyTicket::input(*target_)}
                  : systems::Prerequisites{DependencyTicket::input(dynamics_)})) {}

const systems::InputPortOf<Eigen::VectorXd>& CartesianTask::get_target_input_port() const {
  if (!target_) {
    throw std::logic_error("CartesianTask '" + get_name() +
                           "' has no target input: its target is the tool point "
                           "(CartesianTargetSource::kToolPoint)");
  }
  return *target_;
}

}  // namespace dac::control
