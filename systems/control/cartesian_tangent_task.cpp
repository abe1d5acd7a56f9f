#include "dac/systems/control/cartesian_tangent_task.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "dac/systems/control/internal/block_checks.h"

namespace dac::control {

using systems::Context;
using systems::DependencyTicket;
using systems::State;

namespace {

double CheckedPeriod(double period) {
  if (!(period >= 0.0) || !std::isfinite(period)) {
    throw std::invalid_argument(
        "CartesianTangentTask: frame_update_period must be finite and >= 0, got " +
        std::to_string(period));
  }
  return period;
}

}  // namespace

TangentFrame CartesianTangentTask::DefaultInitialFrame() {
  TangentFrame frame;
  frame.valid = true;
  return frame;
}

CartesianTangentTask::CartesianTangentTask(int num_joints,
                                           const CartesianTangentTaskLaw::Parameters& parameters,
                                           double frame_update_period,
                                           const TangentFrame& initial_frame,
                                           CartesianTargetSource target_source)
    : law_(num_joints, parameters),
      period_(CheckedPeriod(frame_update_period)),
      target_source_(target_source),
      dynamics_(DeclareAbstractInputPort("dynamics", multibody::RobotDynamics(num_joints))),
      field_at_tool_(DeclareAbstractInputPort("field_at_tool", FieldAtTool{})),
      target_(target_source == CartesianTargetSource::kInput
                  ? std::optional(DeclareVectorInputPort("target", kCartesianTargetSize))
                  : std::nullopt),
      frame_state_(DeclareAbstractState(initial_frame)),
      // The minimal rotation of the stored frame onto the current normal.
      frame_cache_(DeclareCacheEntry(
          "frame", initial_frame,
          [this](const Context& context, TangentFrame* out) {
            *out = context.get_abstract_state<TangentFrame>(frame_state_);
            CartesianTangentTaskLaw::UpdateFrame(field_at_tool_.Eval(context).gradient,
                                                 law_.parameters().min_gradient_norm, out);
          },
          {DependencyTicket::input(field_at_tool_), DependencyTicket::xa()})),
      task_(DeclareAbstractOutputPort<TaskSpec>(
          "task", law_.MakeTaskSpec(),
          [this](const Context& context, TaskSpec* out) {
            // J_pt of eq. (20), in the frame the law rotates from the stored one.
            TangentFrame frame = context.get_abstract_state<TangentFrame>(frame_state_);
            law_.Compute(field_at_tool_.Eval(context), dynamics_.Eval(context), Target(context),
                         &frame, out);
          },
          target_source == CartesianTargetSource::kInput
              ? systems::Prerequisites{DependencyTicket::input(dynamics_),
                                       DependencyTicket::input(field_at_tool_),
                                       DependencyTicket::input(*target_), DependencyTicket::xa()}
              : systems::Prerequisites{DependencyTicket::input(dynamics_),
                                       DependencyTicket::input(field_at_tool_),
                                       DependencyTicket::xa()})),
      frame_(DeclareVectorOutputPort("frame", 9,
                                     [this](const Context& context, Eigen::VectorXd* out) {
                                       const TangentFrame& f =
                                           EvalCache<TangentFrame>(context, frame_cache_);
                                       out->segment<3>(0) = f.normal;
                                       out->segment<3>(3) = f.tangent1;
                                       out->segment<3>(6) = f.tangent2;
                                     },
                                     {DependencyTicket::cache_entry(frame_cache_)})) {
  auto store = [this](const Context& context, State* next) {
    next->get_mutable_abstract_state<TangentFrame>(frame_state_) =
        EvalCache<TangentFrame>(context, frame_cache_);
  };
  DeclareInitializationUnrestrictedUpdateEvent(store);
  if (period_ > 0.0) DeclarePeriodicUnrestrictedUpdateEvent(period_, 0.0, store);
}

const systems::InputPortOf<Eigen::VectorXd>& CartesianTangentTask::get_target_input_port() const {
  if (!target_) {
    throw std::logic_error("CartesianTangentTask '" + get_name() +
                           "' has no target input: its target is the tool point "
                           "(CartesianTargetSource::kToolPoint)");
  }
  return *target_;
}

CartesianTarget CartesianTangentTask::Target(const Context& context) const {
  if (!target_) return TargetAtToolPoint(dynamics_.Eval(context).tool_position);
  CartesianTarget target;
  CartesianTargetFromVector(target_->Eval(context), &target);
  return target;
}

const TangentFrame& CartesianTangentTask::EvalFrame(const Context& context) const {
  internal::CheckOwnContext(*this, context, "CartesianTangentTask::EvalFrame");
  return EvalCache<TangentFrame>(context, frame_cache_);
}

const TangentFrame& CartesianTangentTask::GetStoredFrame(const Context& context) const {
  internal::CheckOwnContext(*this, context, "CartesianTangentTask::GetStoredFrame");
  return context.get_abstract_state<TangentFrame>(frame_state_);
}

void CartesianTangentTask::UpdateFrameAt(Context* context) const {
  internal::CheckOwnContext(*this, *context, "CartesianTangentTask::UpdateFrameAt");
  const TangentFrame frame = EvalCache<TangentFrame>(*context, frame_cache_);
  context->get_mutable_abstract_state<TangentFrame>(frame_state_) = frame;
}

}  // namespace dac::control
