#include "dac/diagrams/robot_choice.h"

#if DAC_DIAGRAMS_WITH_SIMBODY
#include "dac/systems/multibody/simbody/simbody_plant.h"
#endif

#include <stdexcept>

namespace dac::diagrams {

RobotChoice RobotChoice::SimulatedPlant(multibody::MultibodyPlantOptions options) {
  RobotChoice choice;
  choice.description = "simulated plant (MultibodyPlant)";
  choice.kind = RobotKind::kMultibodyPlant;
  choice.make = [options](const multibody::RobotModel& model,
                          const Eigen::VectorXd& initial_positions) {
    multibody::MultibodyPlantOptions o = options;
    o.initial_positions = initial_positions;
    return std::make_unique<multibody::MultibodyPlant>(model, o);
  };
  return choice;
}

bool RobotChoice::HasSimbody() { return DAC_DIAGRAMS_WITH_SIMBODY != 0; }

RobotChoice RobotChoice::SimbodyPlant(SimbodyDynamicsOutput output) {
#if DAC_DIAGRAMS_WITH_SIMBODY
  RobotChoice choice;
  choice.description = "Simbody plant (SimbodyPlant)";
  choice.kind = RobotKind::kSimbodyPlant;
  choice.make = [output](const multibody::RobotModel& model,
                         const Eigen::VectorXd& initial_positions) {
    simbody::SimbodyPlantOptions o;
    o.initial_positions = initial_positions;
    if (output == SimbodyDynamicsOutput::kModel) o.dynamics_model = model;
    return std::make_unique<simbody::SimbodyPlant>(model, o);
  };
  return choice;
#else
  (void)output;
  throw std::invalid_argument(
      "RobotChoice::SimbodyPlant needs dac::simbody, which this build does not have "
      "(DAC_WITH_SIMBODY=OFF)");
#endif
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
