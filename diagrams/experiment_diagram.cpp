#include "dac/diagrams/experiment_diagram.h"

#include "dac/diagrams/package_data.h"

#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace dac::diagrams {

namespace {
// The parsed models by (path, gravity, joint damping, armature). A failed load is not cached.
using ArmKey =
    std::tuple<std::string, std::vector<double>, std::vector<double>, std::vector<double>>;
std::vector<double> Entries(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }
}  // namespace

multibody::RobotModel LoadArm(const ArmConfig& arm, const std::string& scenario) {
  static std::mutex mutex;
  static std::map<ArmKey, multibody::RobotModel> cache;
  const ArmKey key{arm.urdf, Entries(arm.gravity), Entries(arm.joint_damping),
                   Entries(arm.armature)};
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  multibody::RobotModelOptions options;
  options.gravity = arm.gravity;
  options.joint_damping = arm.joint_damping;
  options.armature = arm.armature;
  try {
    multibody::RobotModel model = LoadRobotModel(arm.urdf, options);
    const std::lock_guard<std::mutex> lock(mutex);
    return cache.emplace(key, std::move(model)).first->second;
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
