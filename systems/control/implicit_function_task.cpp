#include "dac/systems/control/implicit_function_task.h"

#include <utility>

#include "dac/systems/control/internal/block_checks.h"

namespace dac::control {

using systems::Context;
using systems::DependencyTicket;

ImplicitFunctionTask::ImplicitFunctionTask(int num_joints,
                                           const ImplicitFunctionTaskLaw::Parameters& parameters,
                                           std::string task_name)
    : law_(num_joints, parameters),
      task_name_(std::move(task_name)),
      dynamics_(DeclareAbstractInputPort("dynamics", multibody::RobotDynamics(num_joints))),
      field_at_tool_(DeclareAbstractInputPort("field_at_tool", FieldAtTool{})),
      result_cache_(DeclareCacheEntry(
          "law", Result{law_.MakeTaskSpec(task_name_), {}},
          [this](const Context& context, Result* out) {
            out->state = law_.Compute(field_at_tool_.Eval(context), dynamics_.Eval(context),
                                      &out->task);  // eq. (9)–(11), (15)/(17)
          },
          {DependencyTicket::input(dynamics_), DependencyTicket::input(field_at_tool_)})),
      task_(DeclareAbstractOutputPort<TaskSpec>(
          "task", law_.MakeTaskSpec(task_name_),
          [this](const Context& context, TaskSpec* out) {
            *out = EvalCache<Result>(context, result_cache_).task;
          },
          {DependencyTicket::cache_entry(result_cache_)})),
      state_(DeclareVectorOutputPort("state", kStateSize,
                                     [this](const Context& context, Eigen::VectorXd* out) {
                                       const ImplicitFunctionTaskState& s =
                                           EvalCache<Result>(context, result_cache_).state;
                                       (*out)(kLevel) = s.level;
                                       (*out)(kVelocity) = s.velocity;
                                       (*out)(kDesiredVelocity) = s.desired_velocity;
                                       (*out)(kDesiredAcceleration) = s.desired_acceleration;
                                       (*out)(kReferenceAcceleration) = s.reference_acceleration;
                                       (*out)(kActive) = s.active ? 1.0 : 0.0;
                                       (*out)(kFeedForward) = s.feed_forward ? 1.0 : 0.0;
                                     },
                                     {DependencyTicket::cache_entry(result_cache_)})) {}

const ImplicitFunctionTaskState& ImplicitFunctionTask::EvalLawState(const Context& context) const {
  internal::CheckOwnContext(*this, context, "ImplicitFunctionTask::EvalLawState");
  return EvalCache<Result>(context, result_cache_).state;
}

}  // namespace dac::control
