#pragma once
// Small blocks used only by the framework and simulator tests.

#include <optional>
#include <stdexcept>
#include <utility>

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems::test {

/// y = k·u, counting how often its output is computed.
///   input u (vector[size]), output y (vector[size]), feedthrough from u.
class CountingGain final : public LeafSystem {
 public:
  explicit CountingGain(int size, double k = 2.0)
      : k_(k),
        u_(DeclareVectorInputPort("u", size)),
        y_(DeclareVectorOutputPort("y", size,
                                   [this](const Context& context, Eigen::VectorXd* y) {
                                     ++calls;
                                     *y = k_ * u_.Eval(context);
                                   },
                                   {DependencyTicket::all_inputs()})) {}
  const InputPortOf<Eigen::VectorXd>& get_u_input_port() const { return u_; }
  const OutputPortOf<Eigen::VectorXd>& get_y_output_port() const { return y_; }
  mutable int calls = 0;

 private:
  double k_;
  InputPortOf<Eigen::VectorXd> u_;
  OutputPortOf<Eigen::VectorXd> y_;
};

/// A constant vector output y.
class Constant final : public LeafSystem {
 public:
  explicit Constant(Eigen::VectorXd value)
      : value_(std::move(value)),
        y_(DeclareVectorOutputPort("y", static_cast<int>(value_.size()),
                                   [this](const Context&, Eigen::VectorXd* y) { *y = value_; },
                                   {DependencyTicket::nothing()})) {}
  const OutputPortOf<Eigen::VectorXd>& get_y_output_port() const { return y_; }

 private:
  Eigen::VectorXd value_;
  OutputPortOf<Eigen::VectorXd> y_;
};

/// ẋ = a x + b u (scalar), output x; without an input u reads as 1.
///   input u (vector[1], only `with_input`), output x (vector[1]), state x (continuous).
class FirstOrder final : public LeafSystem {
 public:
  FirstOrder(double a, double b, double x0, bool with_input)
      : a_(a),
        b_(b),
        u_(with_input ? std::optional(DeclareVectorInputPort("u", 1)) : std::nullopt),
        x_(DeclareVectorOutputPort(
            "x", 1, [](const Context& c, Eigen::VectorXd* y) { *y = c.get_continuous_state(); },
            {DependencyTicket::xc()})) {
    DeclareContinuousState(Eigen::VectorXd::Constant(1, x0));
  }
  /// Only `with_input`; otherwise throws std::logic_error.
  const InputPortOf<Eigen::VectorXd>& get_u_input_port() const {
    if (!u_) throw std::logic_error("FirstOrder '" + get_name() + "' has no input u");
    return *u_;
  }
  const OutputPortOf<Eigen::VectorXd>& get_x_output_port() const { return x_; }
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> d) const override {
    const double u = u_ ? u_->Eval(c)[0] : 1.0;
    d[0] = a_ * c.get_continuous_state()[0] + b_ * u;
  }

 private:
  double a_, b_;
  std::optional<InputPortOf<Eigen::VectorXd>> u_;
  OutputPortOf<Eigen::VectorXd> x_;
};

}  // namespace dac::systems::test
