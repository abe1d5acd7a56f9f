/// The C++ twins of the diagrams the Python tests build (test_primitives_py.py,
/// test_leaf_system_py.py): each is built here in C++, simulated, and its loggers' samples written
/// with VectorLogger::WriteCsv (shortest round-trip decimals), so that a test compares the files of
/// the Python build with these byte for byte.
///
///   dac_python_twin primitives <bdf|adams|rk> <duration> <prefix>   writes <prefix>_x.csv, _h.csv
///   dac_python_twin oscillator <bdf|adams|rk> <duration> <prefix>   writes <prefix>_y.csv, _s.csv
///   dac_python_twin ball <bdf|adams|rk> <duration> <prefix>         writes <prefix>_x.csv, _b.csv

#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "dac/systems/analysis/simulator.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/state.h"
#include "dac/systems/primitives/adder.h"
#include "dac/systems/primitives/constant_vector_source.h"
#include "dac/systems/primitives/gain.h"
#include "dac/systems/primitives/integrator.h"
#include "dac/systems/primitives/sine.h"
#include "dac/systems/primitives/vector_logger.h"
#include "dac/systems/primitives/zero_order_hold.h"

namespace {

using namespace dac::systems;  // NOLINT

SimulatorConfig ConfigNamed(const std::string& name) {
  SimulatorConfig config;
  config.progress_bar = false;
  if (name == "bdf") {
    config.integrator = IntegratorScheme::kCvodeBdf;
  } else if (name == "adams") {
    config.integrator = IntegratorScheme::kCvodeAdams;
  } else if (name == "rk") {
    config.integrator = IntegratorScheme::kArkodeExplicitRk;
    config.explicit_rk_order = 3;
  } else {
    throw std::invalid_argument("unknown integrator '" + name + "' (bdf, adams, rk)");
  }
  return config;
}

void Run(const Diagram& diagram, const SimulatorConfig& config, double duration,
         const VectorLogger& a, const VectorLogger& b, const std::string& a_path,
         const std::string& b_path) {
  Simulator simulator(diagram, nullptr, config);
  simulator.AdvanceTo(duration);
  const Context& root = simulator.get_context();
  a.WriteCsv(a.GetMyContextFromRoot(root), a_path);
  b.WriteCsv(b.GetMyContextFromRoot(root), b_path);
}

/// sine -> gain -> adder (+ bias) -> integrator -> hold; a periodic logger of the integrator, a
/// per-step logger of the hold (test_primitives_py.py builds the same).
void Primitives(const SimulatorConfig& config, double duration, const std::string& prefix) {
  DiagramBuilder b;
  auto* sine = b.AddNamedSystem<Sine>("sine", 1.5, 2.0, 0.3, 2);
  Eigen::MatrixXd K(2, 2);
  K << 1.0, -0.5, 0.25, 2.0;
  auto* gain = b.AddNamedSystem<Gain>("gain", K);
  auto* bias = b.AddNamedSystem<ConstantVectorSource>("bias", Eigen::Vector2d(0.1, -0.2));
  auto* adder = b.AddNamedSystem<Adder>("adder", 2, 2);
  auto* integrator = b.AddNamedSystem<Integrator>("integrator", Eigen::Vector2d(1.0, 0.0));
  auto* hold = b.AddNamedSystem<ZeroOrderHold>("hold", 0.01, 2);
  auto* logger_x = b.AddNamedSystem<VectorLogger>("logger_x", 2, 0.005);
  auto* logger_h = b.AddNamedSystem<VectorLogger>("logger_h", 2);
  b.Connect(sine->get_value_output_port(), gain->get_input_port());
  b.Connect(gain->get_output_port(), adder->get_input_port(0));
  b.Connect(bias->get_output_port(), adder->get_input_port(1));
  b.Connect(adder->get_output_port(), integrator->get_input_port());
  b.Connect(integrator->get_output_port(), hold->get_input_port());
  b.Connect(integrator->get_output_port(), logger_x->get_input_port());
  b.Connect(hold->get_output_port(), logger_h->get_input_port());
  auto diagram = b.Build("primitives");
  Run(*diagram, config, duration, *logger_x, *logger_h, prefix + "_x.csv", prefix + "_h.csv");
}

/// The C++ twin of test_leaf_system_py.py's Oscillator: x = [q, v], q̇ = v,
/// v̇ = −k q − c v + u; output y = q (from the state only); a discrete sum s += q every 10 ms
/// (output s). The arithmetic is written in the same order as the Python block's.
class Oscillator final : public LeafSystem {
 public:
  Oscillator(double k, double c) : k_(k), c_(c) {
    u_ = DeclareVectorInputPort("u", 1).get_index();
    DeclareContinuousState(Eigen::Vector2d(1.0, 0.0));
    DeclareDiscreteState(Eigen::VectorXd::Zero(1));
    Prerequisites xc;
    xc.continuous_state = true;
    DeclareVectorOutputPort(
        "y", 1,
        [](const Context& context, Eigen::VectorXd* y) {
          (*y)[0] = context.get_continuous_state()[0];
        },
        xc);
    Prerequisites xd;
    xd.discrete_state = true;
    DeclareVectorOutputPort(
        "s", 1,
        [](const Context& context, Eigen::VectorXd* s) {
          (*s)[0] = context.get_discrete_state(0)[0];
        },
        xd);
    DeclarePeriodicDiscreteUpdateEvent(
        0.01, 0.0, [](const Context& context, DiscreteValues* values) {
          const double q = context.get_continuous_state()[0];
          values->get_mutable_vector(0)[0] = context.get_discrete_state(0)[0] + q;
        });
  }

 private:
  void DoCalcTimeDerivatives(const Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const override {
    const auto x = context.get_continuous_state();
    const double u = EvalVectorInput(context, u_)[0];
    derivatives[0] = x[1];
    derivatives[1] = -k_ * x[0] - c_ * x[1] + u;
  }

  double k_;
  double c_;
  int u_ = -1;
};

void OscillatorLoop(const SimulatorConfig& config, double duration, const std::string& prefix) {
  DiagramBuilder b;
  auto* sine = b.AddNamedSystem<Sine>("force", 0.5, 3.0, 0.0, 1);
  auto* oscillator = b.AddNamedSystem<Oscillator>("oscillator", 4.0, 0.3);
  auto* logger_y = b.AddNamedSystem<VectorLogger>("logger_y", 1, 0.005);
  auto* logger_s = b.AddNamedSystem<VectorLogger>("logger_s", 1);
  b.Connect(sine->get_value_output_port(), oscillator->get_input_port(0));
  b.Connect(oscillator->get_output_port(0), logger_y->get_input_port());
  b.Connect(oscillator->get_output_port(1), logger_s->get_input_port());
  auto diagram = b.Build("oscillator_loop");
  Run(*diagram, config, duration, *logger_y, *logger_s, prefix + "_y.csv", prefix + "_s.csv");
}

/// The C++ twin of test_leaf_system_py.py's Ball: x = [h, v], ḣ = v, v̇ = −9.81, dropped from
/// 1 m; a witness h (falling through zero) whose unrestricted update bounces it (v → −0.8 v) and
/// records [bounces, time of the last] in its discrete state. Outputs x and that record. The
/// arithmetic is written in the same order as the Python block's.
class Ball final : public LeafSystem {
 public:
  Ball() {
    DeclareContinuousState(Eigen::Vector2d(1.0, 0.0));
    DeclareDiscreteState(Eigen::VectorXd::Zero(2));
    Prerequisites xc;
    xc.continuous_state = true;
    DeclareVectorOutputPort(
        "x", 2,
        [](const Context& context, Eigen::VectorXd* x) { *x = context.get_continuous_state(); },
        xc);
    Prerequisites xd;
    xd.discrete_state = true;
    DeclareVectorOutputPort(
        "bounces", 2,
        [](const Context& context, Eigen::VectorXd* b) { *b = context.get_discrete_state(0); }, xd);
    DeclareWitnessFunction(
        "ground", WitnessDirection::kPositiveThenNonPositive,
        [](const Context& context) { return context.get_continuous_state()[0]; },
        UnrestrictedUpdate([](const Context& context, State* next) {
          const double v = context.get_continuous_state()[1];
          next->get_mutable_continuous_state()[1] = -0.8 * v;
          Eigen::VectorXd& record = next->get_mutable_discrete_state(0);
          record[0] = context.get_discrete_state(0)[0] + 1.0;
          record[1] = context.get_time();
        }));
  }

 private:
  void DoCalcTimeDerivatives(const Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const override {
    const auto x = context.get_continuous_state();
    derivatives[0] = x[1];
    derivatives[1] = -9.81;
  }
};

void BouncingBall(const SimulatorConfig& config, double duration, const std::string& prefix) {
  DiagramBuilder b;
  auto* ball = b.AddNamedSystem<Ball>("ball");
  auto* logger_x = b.AddNamedSystem<VectorLogger>("logger_x", 2);
  auto* logger_b = b.AddNamedSystem<VectorLogger>("logger_b", 2);
  b.Connect(ball->get_output_port(0), logger_x->get_input_port());
  b.Connect(ball->get_output_port(1), logger_b->get_input_port());
  auto diagram = b.Build("bouncing_ball");
  Run(*diagram, config, duration, *logger_x, *logger_b, prefix + "_x.csv", prefix + "_b.csv");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::cerr << "usage: dac_python_twin <primitives|oscillator|ball> <bdf|adams|rk> <duration> "
                 "<prefix>\n";
    return 2;
  }
  try {
    const std::string which = argv[1];
    const SimulatorConfig config = ConfigNamed(argv[2]);
    const double duration = std::stod(argv[3]);
    if (which == "primitives") {
      Primitives(config, duration, argv[4]);
    } else if (which == "oscillator") {
      OscillatorLoop(config, duration, argv[4]);
    } else if (which == "ball") {
      BouncingBall(config, duration, argv[4]);
    } else {
      throw std::invalid_argument("unknown diagram '" + which + "' (primitives, oscillator, ball)");
    }
  } catch (const std::exception& e) {
    std::cerr << "dac_python_twin: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
