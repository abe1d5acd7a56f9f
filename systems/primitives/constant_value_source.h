#pragma once
/// ConstantValueSource<T> — a constant abstract value of type T (a point cloud, a TaskSpec …).
///
///   inputs:  none
///   output:  y (T)
///
///   y = value        (computed once per context: depends on nothing)

#include <utility>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

template <class T>
class ConstantValueSource final : public LeafSystem {
 public:
  explicit ConstantValueSource(T value)
      : value_(std::move(value)),
        y_(DeclareAbstractOutputPort<T>("y", value_,
                                        [this](const Context&, T* out) { *out = value_; },
                                        {DependencyTicket::nothing()})) {}

  const OutputPortOf<T>& get_output_port() const { return y_; }
  const T& value() const { return value_; }

 private:
  T value_;
  OutputPortOf<T> y_;
};

}  // namespace dac::systems
