#include "dac/diagrams/robot_choice.h"

#include <stdexcept>

namespace dac::diagrams {

RobotChoice RobotChoice::SimulatedPlant(multibody::MultibodyPlantOptions options) {
  RobotChoice choice;
  choice.description = "simulated plant (MultibodyPlant)";
  choice.make = [options](const multibody::RobotModel& model,
                          const Eigen::VectorXd& initial_positions) {
    multibody::MultibodyPlantOptions o = options;
    o.initial_positions = initial_positions;
    return std::make_unique<multibody::MultibodyPlant>(model, o);
  };
  return choice;
}

void CheckRobotJoints(const multibody::RobotSystem& robot, int num_joints,
                      const std::string& description) {
  if (robot.num_joints() == num_joints) return;
  throw std::invalid_argument("robot '" + description + "' drives " +
                              std::to_string(robot.num_joints()) + " joints (its 'torque' input " +
                              "has size " + std::to_string(robot.get_torque_input_port().size()) +
                              "), the scenario's model has " + std::to_string(num_joints));
}

}  // namespace dac::diagrams
