#include "dac/systems/control/constraint_mode_switch.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "dac/systems/control/internal/block_checks.h"
#include "dac/systems/framework/state.h"

namespace dac::control {

using systems::Context;
using systems::DependencyTicket;
using systems::State;
using systems::WitnessDirection;

namespace {

constexpr const char* kWho = "ConstraintModeSwitch";

double ModeValue(ConstraintMode mode) { return mode == ConstraintMode::kConstrained ? 1.0 : 0.0; }
ConstraintMode ModeOf(double value) {
  return value > 0.5 ? ConstraintMode::kConstrained : ConstraintMode::kFree;
}

int CheckedJoints(int n) {
  if (n < 1) {
    throw std::invalid_argument(std::string(kWho) + ": num_joints must be >= 1, got " +
                                std::to_string(n));
  }
  return n;
}

const ConstraintModeSwitchOptions& Validated(const ConstraintModeSwitchOptions& o) {
  if (!(o.update_period >= 0.0) || !std::isfinite(o.update_period)) {
    throw std::invalid_argument(std::string(kWho) +
                                ": update_period must be finite and >= 0, got " +
                                std::to_string(o.update_period));
  }
  if (!o.use_witnesses && o.update_period == 0.0) {
    throw std::invalid_argument(std::string(kWho) +
                                ": with use_witnesses false, update_period must be > 0 "
                                "(else the mode never changes)");
  }
  return o;
}

Eigen::VectorXd InitialModeState(ConstraintMode mode) {
  Eigen::VectorXd state(ConstraintModeSwitch::kModeStateSize);
  state << ModeValue(mode), 0.0, std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN();
  return state;
}

}  // namespace

ConstraintModeSwitch::ConstraintModeSwitch(int num_joints,
                                           const ConstraintModeSwitchOptions& options)
    : n_(CheckedJoints(num_joints)),
      options_(Validated(options)),
      switch_(options.engage_level, options.disengage_level),
      level_(DeclareVectorInputPort("level", 1)),
      free_torque_(DeclareVectorInputPort("free_torque", num_joints)),
      constrained_torque_(DeclareVectorInputPort("constrained_torque", num_joints)),
      mode_group_(DeclareDiscreteState(InitialModeState(options.initial_mode))),
      torque_(DeclareVectorOutputPort(
          "torque", num_joints,
          [this](const Context& context, Eigen::VectorXd* out) {
            // eq. (21) when free, eq. (20) when constrained: only that input is evaluated.
            *out = ModeOf(context.get_discrete_state(mode_group_)(kMode)) ==
                           ConstraintMode::kConstrained
                       ? constrained_torque_.Eval(context)
                       : free_torque_.Eval(context);
          },
          {DependencyTicket::input_on_demand(free_torque_),
           DependencyTicket::input_on_demand(constrained_torque_), DependencyTicket::xd()})),
      mode_(DeclareVectorOutputPort("mode", 1,
                                    [this](const Context& context, Eigen::VectorXd* out) {
                                      (*out)(0) = context.get_discrete_state(mode_group_)(kMode);
                                    },
                                    {DependencyTicket::xd()})),
      last_switch_(DeclareVectorOutputPort(
          "last_switch", 3,
          [this](const Context& context, Eigen::VectorXd* out) {
            *out = context.get_discrete_state(mode_group_).segment<3>(kSwitchCount);
          },
          {DependencyTicket::xd()})) {
  if (options_.use_witnesses) {
    // Active only while free; a constant +1 while constrained never falls through zero.
    DeclareWitnessFunction(
        "engage", WitnessDirection::kPositiveThenNonPositive,
        [this](const Context& context) {
          if (ModeOf(context.get_discrete_state(mode_group_)(kMode)) != ConstraintMode::kFree) {
            return 1.0;
          }
          const double f = Level(context);
          return std::isnan(f) ? 1.0 : f - switch_.engage_level();
        },
        UnrestrictedUpdate([this](const Context& context, State* next) {
          RecordSwitch(context, ConstraintMode::kConstrained,
                       &next->get_mutable_discrete_state(mode_group_));
        }));
    // Active only while constrained; a constant −1 while free never rises through zero.
    DeclareWitnessFunction(
        "disengage", WitnessDirection::kNegativeThenNonNegative,
        [this](const Context& context) {
          if (ModeOf(context.get_discrete_state(mode_group_)(kMode)) !=
              ConstraintMode::kConstrained) {
            return -1.0;
          }
          const double f = Level(context);
          return std::isnan(f) ? -1.0 : f - switch_.disengage_level();
        },
        UnrestrictedUpdate([this](const Context& context, State* next) {
          RecordSwitch(context, ConstraintMode::kFree,
                       &next->get_mutable_discrete_state(mode_group_));
        }));
  }
  auto update = [this](const Context& context, State* next) {
    RecordSwitch(context, NextMode(context), &next->get_mutable_discrete_state(mode_group_));
  };
  // The mode consistent with the initial level (a witness needs a sign change to fire).
  DeclareInitializationUnrestrictedUpdateEvent(update);
  if (options_.update_period > 0.0) {
    DeclarePeriodicUnrestrictedUpdateEvent(options_.update_period, 0.0, update);
  }
}

void ConstraintModeSwitch::RecordSwitch(const Context& context, ConstraintMode mode,
                                        Eigen::VectorXd* next) const {
  const ConstraintMode current = ModeOf(context.get_discrete_state(mode_group_)(kMode));
  if (mode == current) return;
  (*next)(kMode) = ModeValue(mode);
  (*next)(kSwitchCount) += 1.0;
  (*next)(kLastSwitchTime) = context.get_time();
  (*next)(kLastSwitchLevel) = Level(context);
}

ConstraintMode ConstraintModeSwitch::GetMode(const Context& context) const {
  internal::CheckOwnContext(*this, context, "ConstraintModeSwitch::GetMode");
  return ModeOf(context.get_discrete_state(mode_group_)(kMode));
}

void ConstraintModeSwitch::SetMode(Context* context, ConstraintMode mode) const {
  internal::CheckOwnContext(*this, *context, "ConstraintModeSwitch::SetMode");
  context->get_mutable_discrete_state(mode_group_)(kMode) = ModeValue(mode);
}

int ConstraintModeSwitch::GetSwitchCount(const Context& context) const {
  internal::CheckOwnContext(*this, context, "ConstraintModeSwitch::GetSwitchCount");
  return static_cast<int>(context.get_discrete_state(mode_group_)(kSwitchCount));
}

double ConstraintModeSwitch::GetLastSwitchTime(const Context& context) const {
  internal::CheckOwnContext(*this, context, "ConstraintModeSwitch::GetLastSwitchTime");
  return context.get_discrete_state(mode_group_)(kLastSwitchTime);
}

double ConstraintModeSwitch::GetLastSwitchLevel(const Context& context) const {
  internal::CheckOwnContext(*this, context, "ConstraintModeSwitch::GetLastSwitchLevel");
  return context.get_discrete_state(mode_group_)(kLastSwitchLevel);
}

ConstraintMode ConstraintModeSwitch::NextMode(const Context& context) const {
  internal::CheckOwnContext(*this, context, "ConstraintModeSwitch::NextMode");
  return switch_.Next(ModeOf(context.get_discrete_state(mode_group_)(kMode)), Level(context));
}

void ConstraintModeSwitch::UpdateModeAt(Context* context) const {
  internal::CheckOwnContext(*this, *context, "ConstraintModeSwitch::UpdateModeAt");
  // Decide from the current state and input first, then record the switch in place.
  const ConstraintMode mode = NextMode(*context);
  RecordSwitch(*context, mode, &context->get_mutable_discrete_state(mode_group_));
}

}  // namespace dac::control
