#pragma once
/// RobotChoice — what stands for the robot in an experiment diagram: a multibody::RobotSystem,
/// i.e. the simulated MultibodyPlant or any other block with the robot's ports (the FRI hardware
/// block FriRobot):
///
///   inputs   "torque" vector[n], "tool_force" vector[3]
///   outputs  "state" vector[2n], "q", "v" vector[n], "tool_position" vector[3],
///            "robot_state" (RobotState), "dynamics" (RobotDynamics)
///
/// The diagram builders wire it through RobotSystem's accessors, so a block without these ports
/// does not compile as a choice. The factory gets the loaded model and the initial joint
/// positions of the scenario.

#include <functional>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "dac/systems/multibody/multibody_plant.h"
#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/robot_system.h"

namespace dac::diagrams {

struct RobotChoice {
  /// Shown in messages and the diagram (e.g. "simulated plant").
  std::string description;
  /// Makes the robot block. The builder names it "robot".
  std::function<std::unique_ptr<multibody::RobotSystem>(const multibody::RobotModel& model,
                                                        const Eigen::VectorXd& initial_positions)>
      make;

  /// The simulated plant (MultibodyPlant) starting at rest at the scenario's initial positions.
  /// `options.initial_positions` is overwritten by the scenario's.
  static RobotChoice SimulatedPlant(multibody::MultibodyPlantOptions options = {});
};

/// Checks that `robot` drives `num_joints` joints (the scenario's model); throws
/// std::invalid_argument naming the robot's description and both joint counts.
void CheckRobotJoints(const multibody::RobotSystem& robot, int num_joints,
                      const std::string& description);

}  // namespace dac::diagrams
