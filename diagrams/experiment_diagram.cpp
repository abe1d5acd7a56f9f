#include "dac/diagrams/experiment_diagram.h"

#include <stdexcept>

namespace dac::diagrams {

std::string ModelsDir() { return DAC_DIAGRAMS_MODELS_DIR; }

multibody::RobotModel LoadArm(const ArmConfig& arm, const std::string& scenario) {
  multibody::RobotModelOptions options;
  options.gravity = arm.gravity;
  options.joint_damping = arm.joint_damping;
  options.armature = arm.armature;
  try {
    return multibody::RobotModel::FromUrdfFile(arm.urdf, options);
  } catch (const std::exception& e) {
    throw std::invalid_argument(scenario + ": 'arm.urdf' = '" + arm.urdf +
                                "' cannot be loaded: " + e.what());
  }
}

void CheckSize(const Eigen::VectorXd& v, int n, const std::string& key, bool may_be_empty) {
  if (v.size() == n || (may_be_empty && v.size() == 0)) return;
  throw std::invalid_argument("'" + key + "' has " + std::to_string(v.size()) +
                              " entries, the robot has " + std::to_string(n) + " joints");
}

multibody::RobotSystem* AddRobot(systems::DiagramBuilder* builder, const RobotChoice& choice,
                                 const multibody::RobotModel& model,
                                 const Eigen::VectorXd& initial_positions) {
  if (!choice.make)
    throw std::invalid_argument("RobotChoice '" + choice.description + "' is empty");
  std::unique_ptr<multibody::RobotSystem> robot = choice.make(model, initial_positions);
  if (!robot) {
    throw std::invalid_argument("RobotChoice '" + choice.description + "' made no block");
  }
  CheckRobotJoints(*robot, model.num_joints(), choice.description);
  robot->set_name("robot");
  return builder->AddSystem(std::move(robot));
}

}  // namespace dac::diagrams
