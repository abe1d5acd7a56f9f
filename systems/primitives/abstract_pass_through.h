#pragma once
/// AbstractPassThrough<T> — copies an abstract input of type T to its output.
///
///   input:   u (T)
///   output:  y (T)
///
///   y = u            direct feedthrough (copy-assigned, so y keeps its buffers between calls)

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

template <class T>
class AbstractPassThrough final : public LeafSystem {
 public:
  explicit AbstractPassThrough(const T& model_value = T())
      : u_(DeclareAbstractInputPort<T>("u", model_value)),
        y_(DeclareAbstractOutputPort<T>(
            "y", model_value, [u = u_](const Context& context, T* out) { *out = u.Eval(context); },
            {DependencyTicket::input(u_)})) {}

  const InputPortOf<T>& get_input_port() const { return u_; }
  const OutputPortOf<T>& get_output_port() const { return y_; }

 private:
  InputPortOf<T> u_;
  OutputPortOf<T> y_;
};

}  // namespace dac::systems
