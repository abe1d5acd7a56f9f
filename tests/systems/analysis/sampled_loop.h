#pragma once
// A continuous plant under a sampled controller: the smallest mixed discrete/continuous loop.

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"

namespace dac::systems::test {

// Plant ẋ = −x + u with a 1 kHz sampled controller u_k = −K x(t_k), held between samples.
//   Plant:             input u (vector[1]), output x (vector[1]), state x (continuous)
//   SampledController: input x (vector[1]), output u (vector[1]), state u (discrete)
class Plant final : public LeafSystem {
 public:
  Plant()
      : u_(DeclareVectorInputPort("u", 1)),
        x_(DeclareVectorOutputPort(
            "x", 1, [](const Context& c, Eigen::VectorXd* y) { *y = c.get_continuous_state(); },
            {DependencyTicket::xc()})) {
    DeclareContinuousState(Eigen::VectorXd::Ones(1));
  }
  const InputPortOf<Eigen::VectorXd>& get_u_input_port() const { return u_; }
  const OutputPortOf<Eigen::VectorXd>& get_x_output_port() const { return x_; }
  void DoCalcTimeDerivatives(const Context& c, Eigen::Ref<Eigen::VectorXd> d) const override {
    d[0] = -c.get_continuous_state()[0] + u_.Eval(c)[0];
  }

 private:
  InputPortOf<Eigen::VectorXd> u_;
  OutputPortOf<Eigen::VectorXd> x_;
};

class SampledController final : public LeafSystem {
 public:
  SampledController(double gain, double period)
      : x_(DeclareVectorInputPort("x", 1)),
        u_(DeclareVectorOutputPort(
            "u", 1, [](const Context& c, Eigen::VectorXd* y) { *y = c.get_discrete_state(0); },
            {DependencyTicket::xd()})) {
    DeclareDiscreteState(1);
    DeclarePeriodicDiscreteUpdateEvent(period, 0.0,
                                       [x = x_, gain](const Context& c, DiscreteValues* next) {
                                         next->get_mutable_vector(0)[0] = -gain * x.Eval(c)[0];
                                       });
  }
  const InputPortOf<Eigen::VectorXd>& get_x_input_port() const { return x_; }
  const OutputPortOf<Eigen::VectorXd>& get_u_output_port() const { return u_; }

 private:
  InputPortOf<Eigen::VectorXd> x_;
  OutputPortOf<Eigen::VectorXd> u_;
};

}  // namespace dac::systems::test
