#pragma once
// The LWR 4+ at a nominal configuration, moving a little about it (test support for the 1 kHz
// control-tick benchmarks and tests, not a mock): the model from the repository's URDF, the
// nominal q and MovingState, a source of small sinusoidal joint motions as a function of time.

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_state.h"

namespace dac::test_support::lwr_tick {

namespace sys = dac::systems;
using dac::multibody::RobotState;

constexpr double kTick = 0.001;  ///< s, the control period

inline const dac::multibody::RobotModel& Lwr() {
  static const auto model = dac::multibody::RobotModel::FromUrdfFile(
      std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/lwr4plus.urdf");
  return model;
}

inline Eigen::VectorXd NominalQ() {
  Eigen::VectorXd q(7);
  q << 0.1, 0.5, -0.2, -1.2, 0.3, 0.6, 0.0;
  return q;
}

/// Small motions about the nominal configuration, as a function of time.
class MovingState final : public sys::LeafSystem {
 public:
  MovingState()
      : y_(DeclareAbstractOutputPort<RobotState>(
            "state", RobotState{NominalQ(), Eigen::VectorXd::Zero(7)},
            [](const sys::Context& c, RobotState* s) {
              static const Eigen::VectorXd q0 = NominalQ();
              const double k = c.get_time() / kTick;
              for (int j = 0; j < 7; ++j) {
                s->q(j) = q0(j) + 0.001 * std::sin(0.05 * k + 0.5 * j);
                s->v(j) = 0.1 * std::cos(0.05 * k + 0.5 * j);
              }
            })) {}
  const sys::OutputPortOf<RobotState>& get_output_port() const { return y_; }

 private:
  sys::OutputPortOf<RobotState> y_;
};

}  // namespace dac::test_support::lwr_tick
