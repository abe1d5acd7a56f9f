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

/// What a choice's block integrates, for the checks a scenario makes (no cast of the block).
enum class RobotKind {
  kMultibodyPlant,  ///< dac's own recursions (MultibodyPlant)
  kSimbodyPlant,    ///< Simbody's forward dynamics (dac::simbody's SimbodyPlant)
  kOther,           ///< anything else with the robot's ports, e.g. the arm itself (FriRobot)
};

struct RobotChoice {
  /// Shown in messages and the diagram (e.g. "simulated plant").
  std::string description;
  RobotKind kind = RobotKind::kOther;
  /// Makes the robot block. The builder names it "robot".
  std::function<std::unique_ptr<multibody::RobotSystem>(const multibody::RobotModel& model,
                                                        const Eigen::VectorXd& initial_positions)>
      make;

  /// The simulated plant (MultibodyPlant) starting at rest at the scenario's initial positions.
  /// `options.initial_positions` is overwritten by the scenario's.
  static RobotChoice SimulatedPlant(multibody::MultibodyPlantOptions options = {});
  /// What a SimbodyPlant's "dynamics" output reports: Simbody's own numbers, or the recursions
  /// of the model it was made from (RobotModel) at Simbody's state.
  enum class SimbodyDynamicsOutput { kSimbody, kModel };
  /// dac::simbody's SimbodyPlant of the model handed to make(), at rest at the scenario's
  /// initial positions. Throws std::invalid_argument in a build without Simbody
  /// (DAC_WITH_SIMBODY=OFF; HasSimbody()).
  static RobotChoice SimbodyPlant(SimbodyDynamicsOutput output = SimbodyDynamicsOutput::kSimbody);
  /// Whether this build has SimbodyPlant (DAC_WITH_SIMBODY).
  static bool HasSimbody();
};

/// Checks that `robot` drives `num_joints` joints (the scenario's model); throws
/// std::invalid_argument naming the robot's description and both joint counts.
void CheckRobotJoints(const multibody::RobotSystem& robot, int num_joints,
                      const std::string& description);

}  // namespace dac::diagrams
