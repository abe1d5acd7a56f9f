#pragma once
/// ConstantVectorSource — a vector that does not change with time.
///
///   inputs:  none
///   output:  y (vector[n])
///   parameter: the value (numeric parameter 0, so each context may hold its own)
///
///   y = value
///
/// Errors: an empty or non-finite value throws std::invalid_argument naming 'value'.

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems {

class ConstantVectorSource final : public LeafSystem {
 public:
  explicit ConstantVectorSource(const Eigen::VectorXd& value);

  const OutputPortOf<Eigen::VectorXd>& get_output_port() const { return y_; }

  int size() const { return size_; }
  /// The value held in `context` (this source's context, or a root context containing it).
  const Eigen::VectorXd& get_source_value(const Context& context) const;
  /// Changes the value held in `context`; the size must stay the same.
  void set_source_value(Context* context, const Eigen::VectorXd& value) const;

 private:
  void CalcOutput(const Context& context, Eigen::VectorXd* y) const;
  int size_;
  OutputPortOf<Eigen::VectorXd> y_;
};

}  // namespace dac::systems
