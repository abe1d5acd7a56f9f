#pragma once
/// AbstractZeroOrderHold<T> — samples an abstract input of type T periodically and holds it.
///
///   input:   u (T)
///   output:  y (T)
///   state:   x (abstract state 0, a T), initially `initial_value`
///
///   update:  x⁺ = u(t_k)     at t_k = offset + k·period (an unrestricted update)
///   output:  y = x           depends on the state only: no direct feedthrough
///
/// T must be copy-assignable (the hold assigns, so a T with buffers keeps them).
/// Errors: period ≤ 0 or non-finite, offset < 0 throws std::invalid_argument naming it.

#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/state.h"
#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

template <class T>
class AbstractZeroOrderHold final : public LeafSystem {
 public:
  AbstractZeroOrderHold(double period, const T& initial_value, double offset = 0.0)
      : period_(CheckedPeriod(period, offset)),
        offset_(offset),
        u_(DeclareAbstractInputPort<T>("u", initial_value)),
        y_(DeclareAbstractOutputPort<T>(
            "y", initial_value,
            [](const Context& context, T* out) { *out = context.get_abstract_state<T>(0); },
            {DependencyTicket::xa()})) {
    DeclareAbstractState<T>(initial_value);
    DeclarePeriodicUnrestrictedUpdateEvent(
        period, offset, [u = u_](const Context& context, State* next) {
          next->get_mutable_abstract_state<T>(0) = u.Eval(context);
        });
  }

  const InputPortOf<T>& get_input_port() const { return u_; }
  const OutputPortOf<T>& get_output_port() const { return y_; }
  double period() const { return period_; }
  double offset() const { return offset_; }

  /// Sets the held value in `context` (this hold's context, or a root context containing it).
  void set_held_value(Context* context, const T& value) const {
    GetMyMutableContextFromRoot(context).template get_mutable_abstract_state<T>(0) = value;
  }

 private:
  static double CheckedPeriod(double period, double offset) {
    internal::CheckPeriod("AbstractZeroOrderHold", "period", period);
    internal::CheckOffset("AbstractZeroOrderHold", "offset", offset);
    return period;
  }

  double period_;
  double offset_;
  InputPortOf<T> u_;
  OutputPortOf<T> y_;
};

}  // namespace dac::systems
