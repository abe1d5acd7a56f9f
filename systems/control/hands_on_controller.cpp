#include "dac/systems/control/hands_on_controller.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/primitives/constant_vector_source.h"

namespace dac::control {

using systems::Context;

namespace {

constexpr const char* kWho = "HandsOnController";

const HandsOnControllerOptions& Validated(int n, const HandsOnControllerOptions& o) {
  if (n < 1) {
    throw std::invalid_argument(std::string(kWho) + ": num_joints must be >= 1, got " +
                                std::to_string(n));
  }
  systems::CheckOptionFields(kWho, o);  // every range and rule of VisitFields
  if (o.posture_target.size() != 0 && o.posture_target.size() != n) {
    throw std::invalid_argument(std::string(kWho) + ": posture_target has size " +
                                std::to_string(o.posture_target.size()) + ", expected 0 or " +
                                std::to_string(n));
  }
  if (!o.posture_target.allFinite()) {
    throw std::invalid_argument(std::string(kWho) + ": posture_target must be finite");
  }
  return o;
}

}  // namespace

HandsOnController::HandsOnController(int num_joints, const HandsOnControllerOptions& options)
    : n_(num_joints), options_(Validated(num_joints, options)) {
  if (options_.posture_target.size() == 0) options_.posture_target.setZero(n_);
  const int n = n_;
  const HandsOnControllerOptions& o = options_;

  systems::DiagramBuilder b;
  sampler_ = b.AddNamedSystem<FieldAtToolSampler>("sampler", n);
  implicit_function_ =
      b.AddNamedSystem<ImplicitFunctionTask>("implicit_function_task", n, o.implicit_function);
  tangent_ =
      b.AddNamedSystem<CartesianTangentTask>("tangent_task", n, o.tangent, o.mode_update_period,
                                             o.initial_frame, CartesianTargetSource::kToolPoint);
  cartesian_ = b.AddNamedSystem<CartesianTask>("cartesian_task", n, o.cartesian, "cartesian",
                                               CartesianTargetSource::kToolPoint);
  auto* posture_target =
      b.AddNamedSystem<systems::ConstantVectorSource>("posture_target", o.posture_target);
  posture_ = b.AddNamedSystem<PostureTask>("posture_task", n, o.posture);
  free_hierarchy_ = b.AddNamedSystem<TaskHierarchy>(
      "free_hierarchy", n, std::vector<int>{cartesian_->dimension(), n}, o.hierarchy);
  constrained_hierarchy_ = b.AddNamedSystem<TaskHierarchy>("constrained_hierarchy", n,
                                                           std::vector<int>{1, 2, n}, o.hierarchy);
  switch_block_ = b.AddNamedSystem<ConstraintModeSwitch>(
      "mode_switch", n,
      ConstraintModeSwitchOptions{.engage_level = o.engage_level,
                                  .disengage_level = o.disengage_level,
                                  .use_witnesses = o.use_witnesses,
                                  .update_period = o.mode_update_period,
                                  .initial_mode = o.initial_mode});

  const int dynamics = b.ExportInput(sampler_->get_dynamics_input_port(), "dynamics");
  for (const systems::InputPort* port :
       {&implicit_function_->get_dynamics_input_port().port(),
        &tangent_->get_dynamics_input_port().port(), &cartesian_->get_dynamics_input_port().port(),
        &free_hierarchy_->get_dynamics_input_port().port(),
        &constrained_hierarchy_->get_dynamics_input_port().port()}) {
    b.ConnectToExportedInput(dynamics, *port);
  }
  const int robot_state = b.ExportInput(posture_->get_robot_state_input_port(), "robot_state");
  const int field = b.ExportInput(sampler_->get_field_input_port(), "field");

  b.Connect(sampler_->get_field_at_tool_output_port(),
            implicit_function_->get_field_at_tool_input_port());
  b.Connect(sampler_->get_field_at_tool_output_port(), tangent_->get_field_at_tool_input_port());
  // The switch reads the level against the nominal threshold: an uncertainty margin moves the
  // surface out, not where the tool engages and releases.
  b.Connect(sampler_->get_nominal_level_output_port(), switch_block_->get_level_input_port());
  b.Connect(posture_target->get_output_port(), posture_->get_q_desired_input_port());

  b.Connect(cartesian_->get_task_output_port(), free_hierarchy_->get_task_input_port(0));
  b.Connect(posture_->get_task_output_port(), free_hierarchy_->get_task_input_port(1));
  b.Connect(implicit_function_->get_task_output_port(),
            constrained_hierarchy_->get_task_input_port(0));
  b.Connect(tangent_->get_task_output_port(), constrained_hierarchy_->get_task_input_port(1));
  b.Connect(posture_->get_task_output_port(), constrained_hierarchy_->get_task_input_port(2));
  b.Connect(free_hierarchy_->get_torque_output_port(), switch_block_->get_free_torque_input_port());
  b.Connect(constrained_hierarchy_->get_torque_output_port(),
            switch_block_->get_constrained_torque_input_port());

  const int torque = b.ExportOutput(switch_block_->get_torque_output_port(), "torque");
  const int mode = b.ExportOutput(switch_block_->get_mode_output_port(), "mode");
  const int level_set = b.ExportOutput(sampler_->get_level_set_output_port(), "level_set");
  const int last_switch =
      b.ExportOutput(switch_block_->get_last_switch_output_port(), "last_switch");
  set_name("hands_on_controller");
  b.BuildInto(this);

  dynamics_.emplace(get_input_port(dynamics));
  robot_state_.emplace(get_input_port(robot_state));
  field_.emplace(get_input_port(field));
  torque_.emplace(get_output_port(torque));
  mode_.emplace(get_output_port(mode));
  level_set_.emplace(get_output_port(level_set));
  last_switch_.emplace(get_output_port(last_switch));
}

const Context& HandsOnController::Sub(const systems::System& block, const Context& context) const {
  return GetSubsystemContext(block, context);
}

Context& HandsOnController::MutableSub(const systems::System& block, Context* context) const {
  return GetMutableSubsystemContext(block, context);
}

ConstraintMode HandsOnController::GetMode(const Context& context) const {
  return switch_block_->GetMode(Sub(*switch_block_, context));
}

void HandsOnController::SetMode(Context* context, ConstraintMode mode) const {
  switch_block_->SetMode(&MutableSub(*switch_block_, context), mode);
}

int HandsOnController::GetSwitchCount(const Context& context) const {
  return switch_block_->GetSwitchCount(Sub(*switch_block_, context));
}

double HandsOnController::GetLastSwitchTime(const Context& context) const {
  return switch_block_->GetLastSwitchTime(Sub(*switch_block_, context));
}

double HandsOnController::GetLastSwitchLevel(const Context& context) const {
  return switch_block_->GetLastSwitchLevel(Sub(*switch_block_, context));
}

ConstraintMode HandsOnController::NextMode(const Context& context) const {
  return switch_block_->NextMode(Sub(*switch_block_, context));
}

void HandsOnController::UpdateModeAt(Context* context) const {
  // Independent: the mode reads the level, the frame the gradient; neither reads the other.
  switch_block_->UpdateModeAt(&MutableSub(*switch_block_, context));
  tangent_->UpdateFrameAt(&MutableSub(*tangent_, context));
}

const FieldAtTool& HandsOnController::EvalFieldAtTool(const Context& context) const {
  return sampler_->get_field_at_tool_output_port().Eval(Sub(*sampler_, context));
}

const ImplicitFunctionTaskState& HandsOnController::GetImplicitFunctionState(
    const Context& context) const {
  return implicit_function_->EvalLawState(Sub(*implicit_function_, context));
}

}  // namespace dac::control
