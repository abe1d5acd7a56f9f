#include "dac/systems/control/hands_on_controller.h"

#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "dac/systems/control/cartesian_target.h"
#include "dac/systems/control/internal/block_checks.h"

namespace dac::control {

using systems::Context;
using systems::DependencyTicket;
using systems::State;
using systems::WitnessDirection;

namespace {

constexpr const char* kWho = "HandsOnController";
constexpr int kModeGroup = 0;
constexpr int kFrameState = 0;

double ModeValue(ConstraintMode mode) { return mode == ConstraintMode::kConstrained ? 1.0 : 0.0; }
ConstraintMode ModeOf(double value) {
  return value > 0.5 ? ConstraintMode::kConstrained : ConstraintMode::kFree;
}

const HandsOnControllerOptions& Validated(int n, const HandsOnControllerOptions& o) {
  if (n < 1) {
    throw std::invalid_argument(std::string(kWho) + ": num_joints must be >= 1, got " +
                                std::to_string(n));
  }
  if (!(o.mode_update_period >= 0.0) || !std::isfinite(o.mode_update_period)) {
    throw std::invalid_argument(std::string(kWho) +
                                ": mode_update_period must be finite and >= 0, got " +
                                std::to_string(o.mode_update_period));
  }
  if (!o.use_witnesses && o.mode_update_period == 0.0) {
    throw std::invalid_argument(std::string(kWho) +
                                ": with use_witnesses false, mode_update_period must be > 0 "
                                "(else the mode never changes)");
  }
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

CartesianTarget TargetAtTool(const multibody::RobotDynamics& dynamics) {
  CartesianTarget target;  // (x, 0, 0): zero gains leave the tool free (§IV.B)
  target.position = dynamics.tool_position;
  return target;
}

}  // namespace

HandsOnController::HandsOnController(int num_joints, const HandsOnControllerOptions& options)
    : n_(num_joints),
      options_(Validated(num_joints, options)),
      switch_(options.engage_level, options.disengage_level),
      implicit_function_law_(num_joints, options.implicit_function),
      cartesian_law_(num_joints, options.cartesian),
      tangent_law_(num_joints, options.tangent),
      posture_law_(num_joints, options.posture),
      free_solver_(num_joints, {cartesian_law_.dimension(), num_joints}, options.hierarchy),
      constrained_solver_(num_joints, {1, 2, num_joints}, options.hierarchy) {
  if (options_.posture_target.size() == 0) options_.posture_target.setZero(n_);

  dynamics_ = &DeclareAbstractInputPort("dynamics", multibody::RobotDynamics(n_)).port();
  multibody::RobotState state_model;
  state_model.q.setZero(n_);
  state_model.v.setZero(n_);
  robot_state_ = &DeclareAbstractInputPort("robot_state", state_model).port();
  field_ = &DeclareAbstractInputPort("field", MakeEmptyImplicitField()).port();

  Eigen::VectorXd mode_state(kModeStateSize);
  mode_state << ModeValue(options_.initial_mode), 0.0, std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN();
  DeclareDiscreteState(mode_state);
  DeclareAbstractState(options_.initial_frame);

  scratch_ = DeclareScratch(Scratch{.cartesian = cartesian_law_.MakeTaskSpec(),
                                    .tangent = tangent_law_.MakeTaskSpec(),
                                    .posture = posture_law_.MakeTaskSpec(),
                                    .frame = options_.initial_frame,
                                    .free_workspace = free_solver_.MakeWorkspace(),
                                    .constrained_workspace = constrained_solver_.MakeWorkspace()});

  sample_cache_ =
      DeclareCacheEntry("field_at_tool", FieldAtTool{},
                        [this](const Context& context, FieldAtTool* out) {
                          const auto& dynamics = dynamics_->Eval<multibody::RobotDynamics>(context);
                          SampleFieldAt(field_->Eval<constraints::ImplicitField>(context),
                                        dynamics.tool_position, out);
                        },
                        {DependencyTicket::input(0), DependencyTicket::input(2)});
  // The IF task from the field sample and the dynamics (the law writes into the task's buffers).
  implicit_function_cache_ = DeclareCacheEntry(
      "implicit_function",
      ImplicitFunctionTask{.task = implicit_function_law_.MakeTaskSpec(), .state = {}},
      [this](const Context& context, ImplicitFunctionTask* out) {
        const ImplicitFieldSample& sample = EvalCache<FieldAtTool>(context, sample_cache_).sample;
        out->state = implicit_function_law_.Compute(
            sample, dynamics_->Eval<multibody::RobotDynamics>(context), &out->task);
      },
      {DependencyTicket::cache_entry(sample_cache_), DependencyTicket::input(0)});
  // The constrained torque reads "implicit_function" (EvalCache). It is not listed here: what it
  // depends on (the sample, input 0) the torque lists itself, so it is never stale while the
  // torque is valid; and a listed entry is brought up to date before every recomputation, which
  // would run the IF law in free mode too.
  torque_cache_ = DeclareCacheEntry(
      "torque", Eigen::VectorXd(Eigen::VectorXd::Zero(n_)),
      [this](const Context& context, Eigen::VectorXd* out) { CalcTorque(context, out); },
      {DependencyTicket::cache_entry(sample_cache_), DependencyTicket::input(0),
       DependencyTicket::input(1), DependencyTicket::xd(), DependencyTicket::xa()});

  DeclareVectorOutputPort("torque", n_,
                          [this](const Context& context, Eigen::VectorXd* out) {
                            *out = EvalCache<Eigen::VectorXd>(context, torque_cache_);
                          },
                          {DependencyTicket::cache_entry(torque_cache_)});
  DeclareVectorOutputPort("mode", 1,
                          [](const Context& context, Eigen::VectorXd* out) {
                            (*out)(0) = context.get_discrete_state(kModeGroup)(kMode);
                          },
                          {DependencyTicket::xd()});
  DeclareVectorOutputPort(
      "level_set", 1,
      [this](const Context& context, Eigen::VectorXd* out) { (*out)(0) = Level(context); },
      {DependencyTicket::cache_entry(sample_cache_)});
  DeclareVectorOutputPort("last_switch", 3,
                          [](const Context& context, Eigen::VectorXd* out) {
                            *out = context.get_discrete_state(kModeGroup).segment<3>(kSwitchCount);
                          },
                          {DependencyTicket::xd()});

  if (options_.use_witnesses) {
    // Active only while free; a constant +1 while constrained never falls through zero.
    DeclareWitnessFunction(
        "engage", WitnessDirection::kPositiveThenNonPositive,
        [this](const Context& context) {
          if (ModeOf(context.get_discrete_state(kModeGroup)(kMode)) != ConstraintMode::kFree) {
            return 1.0;
          }
          const double f = Level(context);
          return std::isnan(f) ? 1.0 : f - switch_.engage_level();
        },
        UnrestrictedUpdate([this](const Context& context, State* next) {
          RecordSwitch(context, ConstraintMode::kConstrained,
                       &next->get_mutable_discrete_state(kModeGroup));
          ComputeFrame(context, &next->get_mutable_abstract_state<TangentFrame>(kFrameState));
        }));
    // Active only while constrained; a constant −1 while free never rises through zero.
    DeclareWitnessFunction(
        "disengage", WitnessDirection::kNegativeThenNonNegative,
        [this](const Context& context) {
          if (ModeOf(context.get_discrete_state(kModeGroup)(kMode)) !=
              ConstraintMode::kConstrained) {
            return -1.0;
          }
          const double f = Level(context);
          return std::isnan(f) ? -1.0 : f - switch_.disengage_level();
        },
        UnrestrictedUpdate([this](const Context& context, State* next) {
          RecordSwitch(context, ConstraintMode::kFree,
                       &next->get_mutable_discrete_state(kModeGroup));
        }));
  }
  // The mode consistent with the initial level (a witness needs a sign change to fire).
  DeclareInitializationUnrestrictedUpdateEvent([this](const Context& context, State* next) {
    RecordSwitch(context, NextMode(context), &next->get_mutable_discrete_state(kModeGroup));
    ComputeFrame(context, &next->get_mutable_abstract_state<TangentFrame>(kFrameState));
  });
  if (options_.mode_update_period > 0.0) {
    DeclarePeriodicUnrestrictedUpdateEvent(
        options_.mode_update_period, 0.0, [this](const Context& context, State* next) {
          RecordSwitch(context, NextMode(context), &next->get_mutable_discrete_state(kModeGroup));
          ComputeFrame(context, &next->get_mutable_abstract_state<TangentFrame>(kFrameState));
        });
  }
}

double HandsOnController::Level(const Context& context) const {
  return EvalCache<FieldAtTool>(context, sample_cache_).sample.value;
}

void HandsOnController::ComputeFrame(const Context& context, TangentFrame* frame) const {
  *frame = context.get_abstract_state<TangentFrame>(kFrameState);
  CartesianTangentTaskLaw::UpdateFrame(
      EvalCache<FieldAtTool>(context, sample_cache_).sample.gradient,
      options_.tangent.min_gradient_norm, frame);
}

void HandsOnController::RecordSwitch(const Context& context, ConstraintMode mode,
                                     Eigen::VectorXd* next) const {
  const ConstraintMode current = ModeOf(context.get_discrete_state(kModeGroup)(kMode));
  if (mode == current) return;
  (*next)(kMode) = ModeValue(mode);
  (*next)(kSwitchCount) += 1.0;
  (*next)(kLastSwitchTime) = context.get_time();
  (*next)(kLastSwitchLevel) = Level(context);
}

void HandsOnController::CalcTorque(const Context& context, Eigen::VectorXd* torque) const {
  Scratch& s = context.get_mutable_scratch<Scratch>(scratch_);
  const auto& dynamics = dynamics_->Eval<multibody::RobotDynamics>(context);
  const auto& state = robot_state_->Eval<multibody::RobotState>(context);
  const CartesianTarget target = TargetAtTool(dynamics);
  posture_law_.Compute(state, options_.posture_target, &s.posture);
  if (ModeOf(context.get_discrete_state(kModeGroup)(kMode)) == ConstraintMode::kFree) {
    cartesian_law_.Compute(dynamics, target, &s.cartesian);
    const TaskSpec* tasks[2] = {&s.cartesian, &s.posture};
    free_solver_.Solve(dynamics, std::span<const TaskSpec* const>(tasks, 2),
                       &s.free_workspace);  // eq. (21)
    *torque = s.free_workspace.torque;
    return;
  }
  const ImplicitFieldSample& sample = EvalCache<FieldAtTool>(context, sample_cache_).sample;
  const ImplicitFunctionTask& implicit_function =
      EvalCache<ImplicitFunctionTask>(context, implicit_function_cache_);
  s.frame = context.get_abstract_state<TangentFrame>(kFrameState);
  tangent_law_.Compute(sample, dynamics, target, &s.frame, &s.tangent);
  const TaskSpec* tasks[3] = {&implicit_function.task, &s.tangent, &s.posture};
  constrained_solver_.Solve(dynamics, std::span<const TaskSpec* const>(tasks, 3),
                            &s.constrained_workspace);  // eq. (20)
  *torque = s.constrained_workspace.torque;
}

ConstraintMode HandsOnController::GetMode(const Context& context) const {
  internal::CheckOwnContext(*this, context, "HandsOnController::GetMode");
  return ModeOf(context.get_discrete_state(kModeGroup)(kMode));
}

void HandsOnController::SetMode(Context* context, ConstraintMode mode) const {
  internal::CheckOwnContext(*this, *context, "HandsOnController::SetMode");
  context->get_mutable_discrete_state(kModeGroup)(kMode) = ModeValue(mode);
}

int HandsOnController::GetSwitchCount(const Context& context) const {
  internal::CheckOwnContext(*this, context, "HandsOnController::GetSwitchCount");
  return static_cast<int>(context.get_discrete_state(kModeGroup)(kSwitchCount));
}

double HandsOnController::GetLastSwitchTime(const Context& context) const {
  internal::CheckOwnContext(*this, context, "HandsOnController::GetLastSwitchTime");
  return context.get_discrete_state(kModeGroup)(kLastSwitchTime);
}

double HandsOnController::GetLastSwitchLevel(const Context& context) const {
  internal::CheckOwnContext(*this, context, "HandsOnController::GetLastSwitchLevel");
  return context.get_discrete_state(kModeGroup)(kLastSwitchLevel);
}

ConstraintMode HandsOnController::NextMode(const Context& context) const {
  internal::CheckOwnContext(*this, context, "HandsOnController::NextMode");
  return switch_.Next(ModeOf(context.get_discrete_state(kModeGroup)(kMode)), Level(context));
}

void HandsOnController::UpdateModeAt(Context* context) const {
  internal::CheckOwnContext(*this, *context, "HandsOnController::UpdateModeAt");
  // Decide from the current state and inputs first, then write.
  const ConstraintMode now = ModeOf(context->get_discrete_state(kModeGroup)(kMode));
  const double level = Level(*context);
  const ConstraintMode mode = switch_.Next(now, level);
  TangentFrame frame;
  ComputeFrame(*context, &frame);
  if (mode != now) {
    Eigen::VectorXd& stored = context->get_mutable_discrete_state(kModeGroup);
    stored(kMode) = ModeValue(mode);
    stored(kSwitchCount) += 1.0;
    stored(kLastSwitchTime) = context->get_time();
    stored(kLastSwitchLevel) = level;
  }
  context->get_mutable_abstract_state<TangentFrame>(kFrameState) = frame;
}

const FieldAtTool& HandsOnController::EvalFieldAtTool(const Context& context) const {
  internal::CheckOwnContext(*this, context, "HandsOnController::EvalFieldAtTool");
  return EvalCache<FieldAtTool>(context, sample_cache_);
}

const ImplicitFunctionTaskState& HandsOnController::GetImplicitFunctionState(
    const Context& context) const {
  internal::CheckOwnContext(*this, context, "HandsOnController::GetImplicitFunctionState");
  return EvalCache<ImplicitFunctionTask>(context, implicit_function_cache_).state;
}

}  // namespace dac::control
